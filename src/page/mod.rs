//! The browser page: one self-contained HTML file that renders a compiled
//! shader with WebGPU, offline from `file://` or served by `quadray watch`.
//!
//! Rust computes everything the page shows ([`PageData`]); `page.html`
//! lays it out and `host.js` drives WebGPU through the same ABI as the
//! renderer (tile uniform, output buffer, table buffer; see [`crate::abi`]).
//! Scene text reaches the page only inside a JSON block that is never
//! executed, with `<`, `>` and `&` escaped, and is put into the document
//! as text, never as markup; a Content-Security-Policy lets only the host
//! script run.

use crate::Compiled;
use serde::Serialize;

/// Why a page could not be laid out.
#[derive(Debug, thiserror::Error)]
pub enum PageError {
    /// The page template failed (a bug: it is built in).
    #[error("laying out the page: {0}")]
    Template(#[from] minijinja::Error),
    /// The data did not serialise (a bug).
    #[error("serialising the page data: {0}")]
    Data(#[from] serde_json::Error),
}

/// One shader as the page runs it.
#[derive(Debug, Clone, Serialize)]
pub struct PageShader {
    /// The compiled WGSL, exactly as `compile` writes it (what the page shows).
    pub wgsl: String,
    /// Its code, the text without the rows of QR_TABLE and QR_VALUES (which
    /// come as `table` and `values`): what the page builds a pipeline from,
    /// and keys it by, so that frames and edits of live values reuse it.
    pub code: String,
    /// The compute entry point.
    pub entry: String,
    /// Its workgroup size.
    pub workgroup: [u32; 3],
    /// The table's rows as little-endian f32 bytes in base64; None
    /// without a table.
    pub table: Option<String>,
    /// Where the shader reads the table (see [`crate::abi::TableMemory`]).
    pub table_memory: Option<crate::abi::TableMemory>,
    /// Texels per row of a table in a texture.
    pub table_width: u32,
    /// The `qr_values` uniform's rows, the same way; None when the shader
    /// bakes every value.
    pub values: Option<String>,
    /// An adaptive shader's threshold ([`crate::abi::ADAPTIVE`]): the page
    /// runs its two passes and refines as `render` does.
    pub adaptive: Option<f32>,
    /// The adaptive first pass writes the flat picture after each colour
    /// ([`crate::abi::FLAT`]), which the colour test reads.
    pub flat: bool,
    /// How the page shows the picture (docs/semantics.md §9.1); None: as
    /// it is.
    pub display: Option<PageDisplay>,
}

/// An exposure and tone map as the page applies them, in f64 as
/// [`crate::ir::Display::map`] does.
#[derive(Debug, Clone, Serialize)]
pub struct PageDisplay {
    /// 2^exposure, [`crate::ir::Display::scale`].
    pub scale: f64,
    /// The tone map.
    pub tone_map: crate::ir::ToneMap,
}

impl PageShader {
    /// The page's view of a compiled shader.
    pub fn new(compiled: &Compiled) -> Self {
        use base64::Engine;
        let encode = |floats: &mut dyn Iterator<Item = u32>| {
            let bytes: Vec<u8> = floats.flat_map(u32::to_le_bytes).collect();
            base64::engine::general_purpose::STANDARD.encode(bytes)
        };
        let values = &compiled.shader.values;
        Self {
            wgsl: compiled.shader.wgsl.clone(),
            code: compiled.code().into_owned(),
            entry: compiled.abi.entry_point.clone(),
            workgroup: compiled.abi.workgroup,
            table: compiled.abi.table.as_ref().map(|rows| encode(&mut rows.iter().copied())),
            table_memory: compiled.abi.table.as_ref().map(|rows| crate::abi::TableMemory::for_rows(rows.len() / 4)),
            table_width: crate::abi::TABLE_TEXTURE_WIDTH,
            values: (!values.is_empty()).then(|| encode(&mut values.iter().flatten().map(|x| x.to_bits()))),
            adaptive: compiled.abi.adaptive,
            flat: compiled.abi.flat,
            display: {
                let d = compiled.abi.display;
                (!d.is_identity()).then(|| PageDisplay { scale: d.scale(), tone_map: d.tone_map })
            },
        }
    }
}

/// Everything the page shows and runs.
#[derive(Debug, Clone, Serialize)]
pub struct PageData {
    /// The scene's file name.
    pub scene: String,
    /// Image size in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Samples per pixel.
    pub samples: u32,
    /// The colour shader.
    pub colour: PageShader,
    /// The id-AOV shader of the same scene: clicking a pixel names the
    /// object there.
    pub id: PageShader,
    /// `quadray watch`'s draft: the colour shader with its often-edited
    /// values in a uniform. An edit that changes only those values keeps
    /// its text, so the page draws it at once with the pipeline it has, then
    /// swaps in the fully baked one.
    pub draft: Option<PageShader>,
    /// Object names in scene order (id k + 1 is `names[k]`).
    pub names: Vec<String>,
    /// [`crate::image_io::srgb8_thresholds`], as f64 (exactly the f32
    /// values, which JSON's shortest f64 form carries without rounding).
    pub srgb: Vec<f64>,
    /// Which compile of a watched scene this is (1, 2, ...); 0 for a
    /// `compile` page.
    pub version: u64,
    /// True when served by `quadray watch`: the page listens for new
    /// shaders at `/events`.
    pub watch: bool,
    /// [`crate::abi::REFINE_ROW`]: the width of an adaptive shader's
    /// later passes' grid.
    pub refine_row: u32,
    /// [`crate::adaptive::first_run`] of `samples`: the samples an
    /// adaptive picture's second pass gives a refined pixel.
    pub first_run: u32,
}

impl PageData {
    /// The data of a scene compiled twice: for colour and for the id AOV.
    pub fn new(scene: &str, colour: &Compiled, id: &Compiled) -> Self {
        Self {
            scene: scene.to_owned(),
            width: colour.abi.width,
            height: colour.abi.height,
            samples: colour.abi.samples,
            colour: PageShader::new(colour),
            id: PageShader::new(id),
            draft: None,
            names: colour.ir.objects.iter().map(|o| o.name.clone()).collect(),
            srgb: crate::image_io::srgb8_thresholds().iter().map(|&t| f64::from(t)).collect(),
            version: 0,
            watch: false,
            refine_row: crate::abi::REFINE_ROW,
            first_run: crate::adaptive::first_run(colour.abi.samples),
        }
    }
}

/// The host script, run by the page; its hash is in the page's
/// Content-Security-Policy, so no other script runs.
const HOST_JS: &str = include_str!("host.js");
const PAGE_HTML: &str = include_str!("page.html");

/// What `quadray watch` serves while its scene has not compiled yet: the
/// diagnostic and no picture. The page shows the text and draws the first
/// save that compiles.
#[derive(Debug, Clone, Serialize)]
pub struct PageDiagnostic {
    /// The scene's file name.
    pub scene: String,
    /// Which compile of the watched scene failed (1, 2, ...).
    pub version: u64,
    /// The text `quadray check` prints for it.
    pub text: String,
    /// Always true: only `quadray watch` serves this page.
    pub watch: bool,
}

/// The page: HTML with the data and the host script inline.
pub fn build(data: &PageData) -> Result<String, PageError> {
    lay_out(&data.scene, &script_json(data)?, data.watch)
}

/// The page of a scene that does not compile: its diagnostic, as text.
pub fn build_diagnostic(diagnostic: &PageDiagnostic) -> Result<String, PageError> {
    lay_out(&diagnostic.scene, &script_json(diagnostic)?, diagnostic.watch)
}

/// `page.html` around the host script and `json` (from [`script_json`]);
/// `watch` lets the page connect back to its server.
fn lay_out(scene: &str, json: &str, watch: bool) -> Result<String, PageError> {
    let mut env = minijinja::Environment::new();
    env.add_template("page.html", PAGE_HTML)?;
    let template = env.get_template("page.html")?;
    let html = template.render(minijinja::context! {
        title => format!("quadray: {scene}"),
        data => minijinja::Value::from_safe_string(json.to_owned()),
        host => minijinja::Value::from_safe_string(HOST_JS.to_owned()),
        script_hash => script_hash(HOST_JS),
        connect => if watch { "'self'" } else { "'none'" },
    })?;
    Ok(html)
}

/// A value as JSON that may stand inside a `<script>` element: no `<`,
/// `>` or `&` (so no `</script>` or `<!--`), and no U+2028/U+2029.
pub fn script_json<T: Serialize>(value: &T) -> Result<String, serde_json::Error> {
    let json = serde_json::to_string(value)?;
    let mut out = String::with_capacity(json.len());
    for c in json.chars() {
        match c {
            '<' => out.push_str("\\u003c"),
            '>' => out.push_str("\\u003e"),
            '&' => out.push_str("\\u0026"),
            '\u{2028}' => out.push_str("\\u2028"),
            '\u{2029}' => out.push_str("\\u2029"),
            c => out.push(c),
        }
    }
    Ok(out)
}

/// The CSP source of an inline script: `'sha256-…'` of its exact text.
fn script_hash(script: &str) -> String {
    use base64::Engine;
    use sha2::Digest;
    let digest = sha2::Sha256::digest(script.as_bytes());
    format!("'sha256-{}'", base64::engine::general_purpose::STANDARD.encode(digest))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn script_json_has_nothing_that_ends_a_script() {
        let name = "</script><script>alert(1)</script><!-- & \u{2028}";
        let json = script_json(&name).unwrap();
        for bad in ["<", ">", "&", "\u{2028}"] {
            assert!(!json.contains(bad), "{json}");
        }
        // Still the same string to a JSON reader.
        assert_eq!(serde_json::from_str::<String>(&json).unwrap(), name);
    }

    #[test]
    fn script_hash_is_the_sha256_of_the_text() {
        // sha256 of the empty input (e3b0c442…b855, the SHA-2 test vector) in base64.
        assert_eq!(script_hash(""), "'sha256-47DEQpj8HBSa+/TImW+5JCeuQeRkm5NMpJWZG3hSuFU='");
    }
}
