//! The one float formatter: every number baked into a shader passes here.

/// A WGSL f32 literal that parses back to exactly `x as f32`.
///
/// Rust's `Debug` for f32 prints the shortest digits that round-trip; the
/// `f` suffix makes WGSL parse them as f32 directly, with no detour through
/// an abstract (f64) value that could round twice.
///
/// ```
/// use quadray::codegen::literal::f32_literal;
/// assert_eq!(f32_literal(2.0), "2.0f");
/// assert_eq!(f32_literal(0.1), "0.1f");
/// assert_eq!(f32_literal(-0.0), "0.0f");
/// ```
pub fn f32_literal(x: f64) -> String {
    let v = x as f32;
    let v = if v == 0.0 { 0.0 } else { v }; // no "-0.0"
    let mut text = format!("{v:?}");
    if !text.contains(['.', 'e', 'E']) {
        text.push_str(".0");
    }
    text.push('f');
    text
}

/// A WGSL u32 literal.
pub fn u32_literal(x: u32) -> String {
    format!("{x}u")
}

/// `vec3f(x, y, z)` of three literals.
pub fn vec3_literal(v: glam::DVec3) -> String {
    format!("vec3f({}, {}, {})", f32_literal(v.x), f32_literal(v.y), f32_literal(v.z))
}

/// A sum of `coefficient · factor` terms, zero terms left out and unit
/// coefficients written without a multiply. An empty factor is a constant.
///
/// ```
/// use quadray::codegen::literal::linear_combination;
/// assert_eq!(linear_combination(&[(1.0, "p.x"), (-2.0, "p.y"), (0.0, "p.z"), (0.5, "")]), "p.x - 2.0f * p.y + 0.5f");
/// assert_eq!(linear_combination(&[]), "0.0f");
/// ```
pub fn linear_combination(terms: &[(f64, &str)]) -> String {
    let mut out = String::new();
    for &(coefficient, factor) in terms {
        let c = coefficient as f32;
        if c == 0.0 {
            continue;
        }
        let magnitude = c.abs() as f64;
        let body = match (factor.is_empty(), magnitude == 1.0) {
            (true, _) => f32_literal(magnitude),
            (false, true) => factor.to_string(),
            (false, false) => format!("{} * {factor}", f32_literal(magnitude)),
        };
        match (out.is_empty(), c < 0.0) {
            (true, false) => out.push_str(&body),
            (true, true) => {
                out.push('-');
                out.push_str(&body);
            }
            (false, false) => {
                out.push_str(" + ");
                out.push_str(&body);
            }
            (false, true) => {
                out.push_str(" - ");
                out.push_str(&body);
            }
        }
    }
    if out.is_empty() { "0.0f".to_string() } else { out }
}

/// Text safe to place after `//` in WGSL: printable ASCII only, so no
/// newline, Unicode line break or template syntax from a scene name can
/// change the shader.
pub fn comment_text(name: &str) -> String {
    let cleaned: String = name
        .chars()
        .map(|c| if c.is_ascii_graphic() || c == ' ' { c } else { '?' })
        .map(|c| if matches!(c, '`' | '{' | '}' | '%' | '#' | '\\' | '*') { '?' } else { c })
        .take(64)
        .collect();
    cleaned
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literals_have_a_suffix_and_a_point() {
        assert_eq!(f32_literal(1.0), "1.0f");
        assert_eq!(f32_literal(-0.0), "0.0f");
        assert_eq!(f32_literal(0.1), "0.1f");
        assert_eq!(f32_literal(1e-7), "1e-7f");
    }

    #[test]
    fn combinations_fold_signs_and_units() {
        assert_eq!(
            linear_combination(&[(1.0, "p.x"), (-2.0, "p.y"), (0.0, "p.z"), (0.5, "")]),
            "p.x - 2.0f * p.y + 0.5f"
        );
        assert_eq!(linear_combination(&[(-1.0, "d.x")]), "-d.x");
        assert_eq!(linear_combination(&[]), "0.0f");
    }

    /// Every literal must parse, through naga, back to the very same f32.
    #[test]
    fn literals_round_trip_through_naga() {
        let mut values: Vec<f32> = vec![0.0, 1.0, -1.0, 0.1, 1.0 / 3.0, f32::MAX, f32::MIN_POSITIVE, 1e-38, 3.0e38];
        // A deterministic spread over the exponent range and mantissas.
        let mut bits: u32 = 0x1234_5678;
        for _ in 0..2000 {
            bits ^= bits << 13;
            bits ^= bits >> 17;
            bits ^= bits << 5;
            let v = f32::from_bits(bits);
            if v.is_finite() && (v == 0.0 || v.abs() >= f32::MIN_POSITIVE) {
                values.push(v);
            }
        }
        let source: String = values
            .iter()
            .enumerate()
            .map(|(i, v)| format!("const c{i}: f32 = {};\n", f32_literal(*v as f64)))
            .collect();
        let module = naga::front::wgsl::parse_str(&source).expect("literals parse");
        for (i, v) in values.iter().enumerate() {
            let name = format!("c{i}");
            let (_, constant) = module.constants.iter().find(|(_, c)| c.name.as_deref() == Some(&name)).unwrap();
            let parsed = match module.global_expressions[constant.init] {
                naga::Expression::Literal(naga::Literal::F32(x)) => x,
                ref other => panic!("{name} is {other:?}"),
            };
            assert_eq!(
                parsed.to_bits(),
                if *v == 0.0 { 0 } else { v.to_bits() },
                "{v:?} -> {}",
                f32_literal(*v as f64)
            );
        }
    }

    #[test]
    fn comments_cannot_escape() {
        let text = comment_text("a*/b\nc`d{{e}}{%f\u{2028}g é");
        assert!(!text.contains(['\n', '`', '{', '%', '*', '\u{2028}']));
    }
}
