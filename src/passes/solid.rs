//! Solid: the tests an object's routine makes where it is a difference,
//! union or merge (docs/semantics.md §2.3), as conditions on the insides
//! of its quadrics, simplified here so codegen only writes them out.
//!
//! A root of quadric i is on the surface where i's body holds the point on
//! one side of i and not on the other: B(i = in) ∧ ¬B(i = out). Both are
//! formed with i replaced by a constant and simplified, so a difference of
//! single quadrics tests what an intersection does (the others' insides),
//! and a merge adds only "outside the other parts".

use super::PassEntry;
use crate::ir;

/// A condition on the insides of an object's quadrics at one point.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub enum Cond {
    /// Always.
    True,
    /// Never.
    False,
    /// The point is inside quadric j of the object (f_j <= 0).
    Inside(usize),
    /// The condition does not hold.
    Not(Box<Cond>),
    /// Every one holds (at least two).
    All(Vec<Cond>),
    /// One at least holds (at least two).
    Any(Vec<Cond>),
}

impl Cond {
    fn all(items: Vec<Cond>) -> Cond {
        let mut out = Vec::new();
        for item in items {
            match item {
                Cond::True => {}
                Cond::False => return Cond::False,
                Cond::All(inner) => out.extend(inner),
                other => out.push(other),
            }
        }
        // X ∧ (X ∨ Y ∨ …): the ∨ holds. X ∧ ¬Y ∧ (Y ∨ Z): Y drops out.
        let negated: Vec<Cond> =
            out.iter().filter_map(|c| if let Cond::Not(inner) = c { Some((**inner).clone()) } else { None }).collect();
        let plain = out.clone();
        let out: Vec<Cond> = out
            .into_iter()
            .filter_map(|c| match c {
                Cond::Any(terms) if terms.iter().any(|t| plain.contains(t)) => None,
                Cond::Any(terms) => Some(Cond::any(terms.into_iter().filter(|t| !negated.contains(t)).collect())),
                other => Some(other),
            })
            .collect();
        let mut unique: Vec<Cond> = Vec::new();
        for c in out {
            if c == Cond::False {
                return Cond::False;
            }
            if c != Cond::True && !unique.contains(&c) {
                unique.push(c);
            }
        }
        match unique.len() {
            0 => Cond::True,
            1 => unique.pop().unwrap(),
            _ => Cond::All(unique),
        }
    }

    fn any(items: Vec<Cond>) -> Cond {
        let mut out: Vec<Cond> = Vec::new();
        for item in items {
            match item {
                Cond::False => {}
                Cond::True => return Cond::True,
                Cond::Any(inner) => out.extend(inner),
                other if out.contains(&other) => {}
                other => out.push(other),
            }
        }
        match out.len() {
            0 => Cond::False,
            1 => out.pop().unwrap(),
            _ => Cond::Any(out),
        }
    }

    fn not(c: Cond) -> Cond {
        match c {
            Cond::True => Cond::False,
            Cond::False => Cond::True,
            Cond::Not(inner) => *inner,
            other => Cond::Not(Box::new(other)),
        }
    }

    /// Whether it holds where `inside(j)` gives the insides.
    pub fn holds(&self, inside: &impl Fn(usize) -> bool) -> bool {
        match self {
            Cond::True => true,
            Cond::False => false,
            Cond::Inside(j) => inside(*j),
            Cond::Not(c) => !c.holds(inside),
            Cond::All(cs) => cs.iter().all(|c| c.holds(inside)),
            Cond::Any(cs) => cs.iter().any(|c| c.holds(inside)),
        }
    }

    /// The condition written with `literal(j)` for "inside quadric j" and
    /// the given operators ("&", "|" or "&&", "||"); compound parts are
    /// parenthesised, as WGSL requires where operators mix.
    pub fn write(&self, literal: &impl Fn(usize) -> String, and: &str, or: &str) -> String {
        match self {
            Cond::True => "true".into(),
            Cond::False => "false".into(),
            Cond::Inside(j) => literal(*j),
            Cond::Not(c) => format!("!{}", c.atom(literal, and, or)),
            Cond::All(cs) => cs.iter().map(|c| c.atom(literal, and, or)).collect::<Vec<_>>().join(&format!(" {and} ")),
            Cond::Any(cs) => cs.iter().map(|c| c.atom(literal, and, or)).collect::<Vec<_>>().join(&format!(" {or} ")),
        }
    }

    /// [`Self::write`], in parentheses where it is compound.
    pub fn atom(&self, literal: &impl Fn(usize) -> String, and: &str, or: &str) -> String {
        match self {
            Cond::All(_) | Cond::Any(_) => format!("({})", self.write(literal, and, or)),
            _ => self.write(literal, and, or),
        }
    }

    /// Its conjuncts: the parts an `&` joins at the top (none for True).
    pub fn conjuncts(&self) -> Vec<Cond> {
        match self {
            Cond::True => Vec::new(),
            Cond::All(cs) => cs.clone(),
            other => vec![other.clone()],
        }
    }
}

/// What an object with a solid tests.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SolidTests {
    /// Per quadric: where one of its roots is on the surface, by the
    /// insides of the others there. False: never (no body keeps it).
    pub crossings: Vec<Cond>,
    /// Where a point is in the interior (the inside test).
    pub inside: Cond,
}

/// The condition that a point is in `body`, with quadric `fixed` (if any)
/// replaced by `value`.
fn body_cond(body: &ir::Body, fixed: Option<(usize, bool)>) -> Cond {
    let literal = |j: usize| match fixed {
        Some((i, value)) if i == j => {
            if value {
                Cond::True
            } else {
                Cond::False
            }
        }
        _ => Cond::Inside(j),
    };
    Cond::any(
        body.parts
            .iter()
            .map(|part| {
                let keep = part.keep.iter().map(|&j| literal(j));
                let cuts = part.cuts.iter().map(|cut| Cond::any(cut.iter().map(|&j| literal(j)).collect()));
                Cond::all(keep.chain(cuts).collect())
            })
            .collect(),
    )
}

/// The tests of `solid`, for an object of `quadrics` quadrics.
pub fn tests(solid: &ir::Solid, quadrics: usize) -> SolidTests {
    let crossings = (0..quadrics)
        .map(|i| {
            Cond::any(
                (solid.bodies.iter().filter(|b| b.names(i)))
                    .map(|body| {
                        Cond::all(vec![body_cond(body, Some((i, true))), Cond::not(body_cond(body, Some((i, false))))])
                    })
                    .collect(),
            )
        })
        .collect();
    let inside = Cond::any(solid.bodies.iter().map(|b| body_cond(b, None)).collect());
    SolidTests { crossings, inside }
}

/// The solid in words, its quadrics numbered from `first` across the
/// scene: what kind it is, where its interior is and which quadrics are
/// complements (§2.3), for `inspect` and the pass log.
pub fn describe(solid: &ir::Solid, quadrics: usize, first: usize) -> String {
    let name = |j: usize| format!("q{}", first + j);
    let kind = match (solid.bodies.len(), solid.bodies[0].parts.len()) {
        (1, 1) => "a difference",
        (1, _) => "a merge",
        _ => "a union",
    };
    let inside = tests(solid, quadrics).inside.write(&name, "and", "or");
    let cuts: Vec<String> =
        solid.bodies.iter().flat_map(|b| &b.parts).flat_map(|p| p.cuts.iter().flatten()).map(|&j| name(j)).collect();
    match cuts.len() {
        0 => format!("{kind}: inside where {inside}"),
        1 => format!("{kind}: inside where {inside}; {} is the complement of its shape", cuts[0]),
        _ => format!("{kind}: inside where {inside}; {} are the complements of their shapes", cuts.join(", ")),
    }
}

pub(super) fn decide(module: &ir::Module, log: &mut Vec<PassEntry>) -> Vec<Option<SolidTests>> {
    (module.objects.iter().zip(module.quadric_ids()))
        .map(|(object, ids)| {
            let solid = object.solid.as_ref()?;
            log.push(PassEntry {
                pass: "solid",
                subject: format!("object \"{}\"", object.name),
                decision: describe(solid, object.quadrics.len(), ids.start),
            });
            Some(tests(solid, object.quadrics.len()))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn part(keep: &[usize], cuts: &[&[usize]]) -> ir::Part {
        ir::Part { keep: keep.to_vec(), cuts: cuts.iter().map(|c| c.to_vec()).collect() }
    }

    /// Every assignment of insides: the simplified crossing conditions say
    /// what the definition (`ir::Solid::crosses`) does.
    fn agrees(solid: &ir::Solid, n: usize) {
        let t = tests(solid, n);
        for bits in 0u32..1 << n {
            let inside = |j: usize| bits & (1 << j) != 0;
            assert_eq!(t.inside.holds(&inside), solid.contains(&inside), "inside at {bits:b}");
            for i in 0..n {
                assert_eq!(t.crossings[i].holds(&inside), solid.crosses(i, &inside), "quadric {i} at {bits:b}");
            }
        }
    }

    #[test]
    fn a_difference_of_single_quadrics_tests_what_an_intersection_does() {
        let solid = ir::Solid { bodies: vec![ir::Body { parts: vec![part(&[0, 1], &[&[2], &[3]])] }] };
        let t = tests(&solid, 4);
        assert_eq!(t.crossings[0], Cond::All(vec![Cond::Inside(1), Cond::Inside(2), Cond::Inside(3)]));
        assert_eq!(t.crossings[2], Cond::All(vec![Cond::Inside(0), Cond::Inside(1), Cond::Inside(3)]));
        agrees(&solid, 4);
    }

    #[test]
    fn a_merge_adds_outside_the_other_parts() {
        let solid = ir::Solid { bodies: vec![ir::Body { parts: vec![part(&[0, 1], &[]), part(&[2], &[])] }] };
        let t = tests(&solid, 3);
        assert_eq!(t.crossings[0], Cond::All(vec![Cond::Inside(1), Cond::Not(Box::new(Cond::Inside(2)))]));
        agrees(&solid, 3);
    }

    #[test]
    fn simplified_conditions_agree_with_the_definition() {
        let bodies = vec![
            ir::Body { parts: vec![part(&[0], &[&[1, 2]]), part(&[3], &[&[4]])] },
            ir::Body { parts: vec![part(&[5, 6], &[&[7, 8], &[9]])] },
        ];
        agrees(&ir::Solid { bodies }, 10);
    }
}
