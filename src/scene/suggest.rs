//! "Did you mean ...?": the closest of the names the format expects.

/// The candidate nearest to `found`, if it is near enough to be a typo.
///
/// Near means an edit distance (insert, delete, substitute, swap two
/// neighbours; case ignored) of at most a third of the name, at least one,
/// and less than the name's length, so `W` does not become `X`.
pub fn closest<'a>(found: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let length = found.chars().count();
    let limit = (length / 3).max(1);
    candidates
        .into_iter()
        .map(|c| (distance(found, c), c))
        .filter(|&(d, c)| d <= limit && d < length.min(c.chars().count()))
        .min_by_key(|&(d, _)| d)
        .map(|(_, c)| c)
}

/// Optimal string alignment distance, case-insensitive.
pub fn distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().flat_map(char::to_lowercase).collect();
    let b: Vec<char> = b.chars().flat_map(char::to_lowercase).collect();
    // rows[i][j]: distance between a[..i] and b[..j]; three rows suffice.
    let mut before: Vec<usize> = Vec::new();
    let mut previous: Vec<usize> = (0..=b.len()).collect();
    for i in 1..=a.len() {
        let mut row = vec![i; b.len() + 1];
        for j in 1..=b.len() {
            let substitute = previous[j - 1] + usize::from(a[i - 1] != b[j - 1]);
            row[j] = substitute.min(previous[j] + 1).min(row[j - 1] + 1);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                row[j] = row[j].min(before[j - 2] + 1);
            }
        }
        before = std::mem::replace(&mut previous, row);
    }
    previous[b.len()]
}

/// "`a`, `b`, `c`" for a note.
pub fn quoted_list<'a>(names: impl IntoIterator<Item = &'a str>) -> String {
    names.into_iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn typos_are_near_and_other_names_are_not() {
        assert_eq!(distance("radus", "radius"), 1);
        assert_eq!(distance("raduis", "radius"), 1);
        assert_eq!(distance("COLOR", "color"), 0);
        assert_eq!(closest("colour", ["color", "texture"]), Some("color"));
        assert_eq!(closest("Spher", ["Sphere", "Slab"]), Some("Sphere"));
        assert_eq!(closest("W", ["X", "Y", "Z"]), None);
        assert_eq!(closest("banana", ["center", "radius"]), None);
    }
}
