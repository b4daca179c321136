//! The interface every quadray shader exposes, read from a naga module
//! (never by searching the text), so hand-edited shaders render too.
//!
//! The renderer relies on the constants and bindings named here, and on
//! exactly one compute entry point.

use naga::{Expression, Literal, Module, ShaderStage};

/// A per-pixel quantity of the primary ray through the pixel centre,
/// rendered instead of colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Aov {
    /// 0 at a miss, k + 1 where the ray hits object k (scene order).
    Id,
    /// Distance along the primary ray; 0 at a miss.
    Depth,
    /// World-space outward unit normal of the hit; 0 at a miss.
    Normal,
    /// Share of lights that reach the hit (in front of the facing normal,
    /// not blocked); 0 at a miss, 1 on a hit in a scene without lights.
    Shadow,
}

impl Aov {
    /// The value of the shader's `QR_AOV` constant (0 is colour).
    pub fn code(self) -> u32 {
        match self {
            Aov::Id => 1,
            Aov::Depth => 2,
            Aov::Normal => 3,
            Aov::Shadow => 4,
        }
    }

    /// The AOV a `QR_AOV` value names; None for colour (0) or unknown codes.
    pub fn from_code(code: u32) -> Option<Self> {
        [Aov::Id, Aov::Depth, Aov::Normal, Aov::Shadow].into_iter().find(|a| a.code() == code)
    }

    /// The name used by `--aov` and in shader comments.
    pub fn name(self) -> &'static str {
        match self {
            Aov::Id => "id",
            Aov::Depth => "depth",
            Aov::Normal => "normal",
            Aov::Shadow => "shadow",
        }
    }
}

/// Name of the `u32` constant holding the image width in pixels (1..=16384).
pub const WIDTH: &str = "QR_WIDTH";
/// Name of the `u32` constant holding the image height in pixels (1..=16384).
pub const HEIGHT: &str = "QR_HEIGHT";
/// Name of the `u32` constant holding the samples per pixel.
pub const SAMPLES: &str = "QR_SAMPLES";
/// Optional: what the output holds (0 or absent: colour; see [`Aov::code`]).
pub const AOV: &str = "QR_AOV";
/// Optional: the `f32` colour threshold of an adaptive shader
/// (docs/semantics.md §3.1), which binds [`REFINE_BINDING`] and runs in
/// passes. First with qr_refine = [0, 0, 0]: each pixel of the tile traces
/// its centre and writes its colour with alpha 1 + its 24-bit key (0 if
/// cut). Then, for each later pass, with qr_refine = [n, first, count]
/// followed by the image indices (y·width + x) of n pixels
/// ([`crate::adaptive::Batch::words`]): invocation j = y·REFINE_ROW + x of a
/// REFINE_ROW-wide grid traces sample first + j mod count of listed pixel
/// j / count and writes its radiance at its place in that grid, alpha
/// 1 + its key (0 if cut); the renderer sums a pixel's samples in order in
/// f32 and multiplies by 1/n for the n it took, as the fixed-sample shader
/// does ([`crate::adaptive::Plan::picture`]).
pub const ADAPTIVE: &str = "QR_ADAPTIVE";
/// Optional, with [`ADAPTIVE`]: `true` where the first pass writes two
/// values a pixel, at 2i and 2i + 1 of its tile: its colour with alpha as
/// above, then its flat picture (the colour with its primary hit's filtered
/// texture at its mean, docs/semantics.md §3.1), which the colour test reads. Later
/// passes write one value a sample as above.
pub const FLAT: &str = "QR_FLAT";
/// Optional: the `f32` exposure in stops the renderer shows the picture
/// with (docs/semantics.md §9.1); absent means 0.
pub const EXPOSURE: &str = "QR_EXPOSURE";
/// Optional: the `u32` tone map the renderer shows the picture with
/// ([`crate::display::ToneMap::code`]); absent means none.
pub const TONE_MAP: &str = "QR_TONE_MAP";
/// (group, binding) of an adaptive shader's refine list (`qr_refine`, a
/// read-only storage `array<u32>`; see [`ADAPTIVE`]).
pub const REFINE_BINDING: (u32, u32) = (0, 4);
/// Width of the grid an adaptive shader's later passes run over.
pub const REFINE_ROW: u32 = 256;
/// (group, binding) of the tile uniform: the tile's origin and size in
/// pixels, as two `vec2u` (`qr_tile`).
pub const TILE_BINDING: (u32, u32) = (0, 0);
/// (group, binding) of the storage buffer the shader writes (`qr_output`,
/// `array<vec4f>`): one linear RGBA value per pixel of the tile, row-major,
/// the pixel (x, y) of the tile at index y · tile width + x. A buffer, not a
/// storage texture: on lavapipe a texel store costs 8 ns a pixel, as much
/// as the whole shading of a simple scene.
pub const OUTPUT_BINDING: (u32, u32) = (0, 1);
/// Optional: the `array<vec4f, N>` constant whose rows the renderer copies
/// into `qr_table` ([`TABLE_BINDING`]) before dispatch.
pub const TABLE: &str = "QR_TABLE";
/// (group, binding) of `qr_table`, present exactly when [`TABLE`] is, in
/// the [`TableMemory`] its row count asks for. The shader reads `qr_table`,
/// not the constant: naga's SPIR-V back end copies a constant array indexed
/// at run time into every invocation.
pub const TABLE_BINDING: (u32, u32) = (0, 2);
/// The constant `array<vec4f, N>` of the live values' rows
/// (docs/semantics.md §10), which the renderer uploads to `qr_values`.
pub const VALUES: &str = "QR_VALUES";
/// (group, binding) of `var<uniform> qr_values: array<vec4f, N>`, present
/// exactly when [`VALUES`] is.
pub const VALUES_BINDING: (u32, u32) = (0, 3);
pub use crate::limits::UNIFORM_BINDING_BYTES;
/// Rows a table may have in a uniform buffer.
pub const TABLE_UNIFORM_ROWS: usize = UNIFORM_BINDING_BYTES / 16;
/// Texels per row of a table in a texture; row r of the table is the
/// texel (r mod width, r / width).
pub const TABLE_TEXTURE_WIDTH: u32 = 4096;

/// Where a shader's table lives, fixed by its row count.
///
/// Not a storage buffer: lavapipe reads a storage buffer at lane-varying
/// indices one lane and one component at a time, in a loop with a bounds
/// test per element, while uniform and texel loads are vector gathers. The
/// anchors' 30 spheres, one frame at 640×480: 124 ms from a storage buffer,
/// 69 ms from a texture, 42 ms from a uniform buffer (docs/performance.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TableMemory {
    /// `var<uniform> qr_table: array<vec4f, N>`, N the rows.
    Uniform,
    /// `var qr_table: texture_2d<f32>`, rgba32float, [`TABLE_TEXTURE_WIDTH`]
    /// texels wide and as many rows high as the table needs.
    Texture,
}

impl TableMemory {
    /// The memory of a table of `rows` rows: a uniform buffer while it
    /// fits one, else a texture.
    pub fn for_rows(rows: usize) -> TableMemory {
        if rows <= TABLE_UNIFORM_ROWS { TableMemory::Uniform } else { TableMemory::Texture }
    }

    /// The texture's height in texel rows for a table of `rows` rows.
    pub fn texture_height(rows: usize) -> u32 {
        rows.div_ceil(TABLE_TEXTURE_WIDTH as usize).max(1) as u32
    }
}

/// What a shader says about the image it renders.
#[derive(Debug, Clone, PartialEq)]
pub struct Abi {
    /// Image width in pixels, from [`WIDTH`].
    pub width: u32,
    /// Image height in pixels, from [`HEIGHT`].
    pub height: u32,
    /// Samples per pixel, from [`SAMPLES`].
    pub samples: u32,
    /// Name of the one compute entry point.
    pub entry_point: String,
    /// Its `@workgroup_size`; x and y set how many workgroups cover a tile.
    pub workgroup: [u32; 3],
    /// None: the output is colour.
    pub aov: Option<Aov>,
    /// The rows of [`TABLE`] as f32 bits, four a row; None without a table.
    pub table: Option<Vec<u32>>,
    /// The rows of [`VALUES`] as f32 bits, four a row: the live values the
    /// renderer binds at [`VALUES_BINDING`]; None when every value is baked.
    pub values: Option<Vec<u32>>,
    /// The threshold of an adaptive shader, from [`ADAPTIVE`].
    pub adaptive: Option<f32>,
    /// Its first pass writes the flat picture too, from [`FLAT`].
    pub flat: bool,
    /// How the picture is shown in 8 bits, from [`EXPOSURE`] and [`TONE_MAP`].
    pub display: crate::display::Display,
}

/// Why a module is not a shader the renderer can run.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum AbiError {
    /// A required constant is absent.
    #[error("the shader lacks the constant `{0}: u32` that the renderer reads")]
    MissingConstant(&'static str),
    /// A constant is not a literal of its type in the accepted range.
    #[error(
        "the constant `{0}` has a value the renderer does not accept (sizes: u32 1..=16384; QR_AOV: u32 0..=4; \
         QR_ADAPTIVE: f32 0..=1; QR_FLAT: bool, with QR_ADAPTIVE; QR_EXPOSURE: f32 within ±32; QR_TONE_MAP: u32 0..=2)"
    )]
    BadConstant(&'static str),
    /// The module has no compute entry point.
    #[error("the shader has no compute entry point")]
    NoEntryPoint,
    /// The module has this many compute entry points, more than one.
    #[error("the shader has {0} compute entry points; the renderer needs exactly one")]
    SeveralEntryPoints(usize),
    /// No global is bound at a required binding: (what, group, binding).
    #[error("the shader lacks the {0} binding at group {1}, binding {2}")]
    MissingBinding(&'static str, u32, u32),
    /// The output binding is not a read-write storage buffer (earlier
    /// quadray shaders wrote a storage texture there).
    #[error(
        "qr_output (group 0, binding 1) must be `var<storage, read_write> qr_output: array<vec4f>`; \
         a shader written with a storage texture there is from an older quadray: compile its scene again"
    )]
    OutputNotBuffer,
    /// QR_TABLE is not an array of vec4f built from f32 constants, or it
    /// and the qr_table binding do not come together in the memory its
    /// rows ask for.
    #[error(
        "`QR_TABLE` must be a constant `array<vec4f, N>` of numbers, and the shader must declare it exactly when it \
         binds qr_table at group 0, binding 2: `var<uniform> qr_table: array<vec4f, N>` for N up to {TABLE_UNIFORM_ROWS} rows, \
         `var qr_table: texture_2d<f32>` beyond (a shader with a storage buffer there is from an older quadray: \
         compile its scene again)"
    )]
    BadTable,
    /// QR_VALUES is not an array of vec4f built from f32 constants, or it
    /// and the qr_values binding do not come together.
    #[error(
        "`QR_VALUES` must be a constant `array<vec4f, N>` of numbers, N up to {TABLE_UNIFORM_ROWS}, and the shader must \
         declare it exactly when it binds `var<uniform> qr_values: array<vec4f, N>` at group 0, binding 3"
    )]
    BadValues,
}

/// Reads the ABI of a validated module.
///
/// ```
/// let wgsl = "
///     const QR_WIDTH: u32 = 4u;
///     const QR_HEIGHT: u32 = 2u;
///     const QR_SAMPLES: u32 = 1u;
///     struct QrTile { origin: vec2u, size: vec2u }
///     @group(0) @binding(0) var<uniform> qr_tile: QrTile;
///     @group(0) @binding(1) var<storage, read_write> qr_output: array<vec4f>;
///     @compute @workgroup_size(8, 8, 1)
///     fn qr_main(@builtin(global_invocation_id) gid: vec3u) {
///         if gid.x >= qr_tile.size.x || gid.y >= qr_tile.size.y {
///             return;
///         }
///         qr_output[gid.y * qr_tile.size.x + gid.x] = vec4f(1.0);
///     }
/// ";
/// let validated = quadray::validate::validate(wgsl, "tiny.wgsl").unwrap();
/// let abi = quadray::abi::read(&validated.module).unwrap();
/// assert_eq!((abi.width, abi.height, abi.samples), (4, 2, 1));
/// assert_eq!((abi.entry_point.as_str(), abi.workgroup), ("qr_main", [8, 8, 1]));
/// assert_eq!(abi.aov, None); // no QR_AOV: colour
/// ```
pub fn read(module: &Module) -> Result<Abi, AbiError> {
    read_rows_from(module, None)
}

/// Reads the ABI of a module validated without its QR_TABLE and QR_VALUES
/// rows, which the caller has already (f32 bits, four a row; empty: the
/// shader has none).
pub fn read_with_rows(module: &Module, table: Vec<u32>, values: Vec<u32>) -> Result<Abi, AbiError> {
    read_rows_from(module, Some([table, values]))
}

/// The rows of the constant `name`, an `array<vec4f, N>` of numbers, as
/// f32 bits; None where the module has no such constant.
fn const_rows(module: &Module, name: &str) -> Result<Option<Vec<u32>>, ()> {
    let Some((_, c)) = module.constants.iter().find(|(_, c)| c.name.as_deref() == Some(name)) else {
        return Ok(None);
    };
    let mut values = Vec::new();
    flatten(module, c.init, &mut values).ok_or(())?;
    let rows = match module.types[c.ty].inner {
        naga::TypeInner::Array { base, size: naga::ArraySize::Constant(n), .. }
            if module.types[base].inner
                == (naga::TypeInner::Vector { size: naga::VectorSize::Quad, scalar: naga::Scalar::F32 }) =>
        {
            n.get() as usize
        }
        _ => return Err(()),
    };
    if values.len() != 4 * rows {
        return Err(());
    }
    Ok(Some(values.into_iter().map(f32::to_bits).collect()))
}

/// The global bound at (group, binding), if any.
fn bound_at(module: &Module, at: (u32, u32)) -> Option<&naga::GlobalVariable> {
    (module.global_variables.iter())
        .find(|(_, g)| g.binding.as_ref().is_some_and(|b| (b.group, b.binding) == at))
        .map(|(_, g)| g)
}

/// `given`: QR_TABLE's and QR_VALUES's rows as the caller has them (empty:
/// none), or None to read them from the module.
fn read_rows_from(module: &Module, given: Option<[Vec<u32>; 2]>) -> Result<Abi, AbiError> {
    let find = |name: &'static str| module.constants.iter().find(|(_, c)| c.name.as_deref() == Some(name));
    let constant = |name: &'static str| -> Result<u32, AbiError> {
        let (_, c) = find(name).ok_or(AbiError::MissingConstant(name))?;
        match module.global_expressions[c.init] {
            Expression::Literal(Literal::U32(v)) if (1..=16384 * 16384).contains(&v) => Ok(v),
            _ => Err(AbiError::BadConstant(name)),
        }
    };
    let aov = match find(AOV).map(|(_, c)| &module.global_expressions[c.init]) {
        None | Some(Expression::Literal(Literal::U32(0))) => None,
        Some(Expression::Literal(Literal::U32(code))) => Some(Aov::from_code(*code).ok_or(AbiError::BadConstant(AOV))?),
        Some(_) => return Err(AbiError::BadConstant(AOV)),
    };
    let adaptive = match find(ADAPTIVE).map(|(_, c)| &module.global_expressions[c.init]) {
        None => None,
        Some(Expression::Literal(Literal::F32(v))) if (0.0..=1.0).contains(v) => Some(*v),
        Some(_) => return Err(AbiError::BadConstant(ADAPTIVE)),
    };
    let flat = match find(FLAT).map(|(_, c)| &module.global_expressions[c.init]) {
        None => false,
        Some(Expression::Literal(Literal::Bool(v))) if adaptive.is_some() => *v,
        Some(_) => return Err(AbiError::BadConstant(FLAT)),
    };
    let exposure = match find(EXPOSURE).map(|(_, c)| &module.global_expressions[c.init]) {
        None => 0.0,
        Some(Expression::Literal(Literal::F32(v))) if v.abs() <= crate::display::Display::MAX_STOPS => *v,
        Some(_) => return Err(AbiError::BadConstant(EXPOSURE)),
    };
    let tone_map = match find(TONE_MAP).map(|(_, c)| &module.global_expressions[c.init]) {
        None => crate::display::ToneMap::None,
        Some(Expression::Literal(Literal::U32(code))) => {
            crate::display::ToneMap::from_code(*code).ok_or(AbiError::BadConstant(TONE_MAP))?
        }
        Some(_) => return Err(AbiError::BadConstant(TONE_MAP)),
    };
    let display = crate::display::Display { exposure, tone_map };
    let width = constant(WIDTH)?;
    let height = constant(HEIGHT)?;
    let samples = constant(SAMPLES)?;
    if width > 16384 {
        return Err(AbiError::BadConstant(WIDTH));
    }
    if height > 16384 {
        return Err(AbiError::BadConstant(HEIGHT));
    }
    let computes: Vec<_> = module.entry_points.iter().filter(|e| e.stage == ShaderStage::Compute).collect();
    let entry = match computes.as_slice() {
        [] => return Err(AbiError::NoEntryPoint),
        [one] => *one,
        many => return Err(AbiError::SeveralEntryPoints(many.len())),
    };
    let mut required = vec![("tile uniform", TILE_BINDING), ("output buffer", OUTPUT_BINDING)];
    if adaptive.is_some() {
        required.push(("refine list (QR_ADAPTIVE)", REFINE_BINDING));
    }
    for (what, (group, binding)) in required {
        let found = module
            .global_variables
            .iter()
            .any(|(_, g)| g.binding.as_ref().is_some_and(|b| b.group == group && b.binding == binding));
        if !found {
            return Err(AbiError::MissingBinding(what, group, binding));
        }
    }
    let output = module
        .global_variables
        .iter()
        .find(|(_, g)| g.binding.as_ref().is_some_and(|b| (b.group, b.binding) == OUTPUT_BINDING));
    if let Some((_, g)) = output {
        if !matches!(g.space, naga::AddressSpace::Storage { access } if access.contains(naga::StorageAccess::STORE)) {
            return Err(AbiError::OutputNotBuffer);
        }
    }
    let [table, values] = given.map_or([None, None], |rows| rows.map(Some));
    let rows = |given: Option<Vec<u32>>, name: &str| match given {
        Some(rows) => Ok((!rows.is_empty()).then_some(rows)),
        None => const_rows(module, name),
    };
    let table = rows(table, TABLE).map_err(|()| AbiError::BadTable)?;
    match (bound_at(module, TABLE_BINDING), &table) {
        (None, None) => {}
        (Some(g), Some(rows)) if declares(module, g, TableMemory::for_rows(rows.len() / 4), rows.len() / 4) => {}
        _ => return Err(AbiError::BadTable),
    }
    let values = rows(values, VALUES).map_err(|()| AbiError::BadValues)?;
    match (bound_at(module, VALUES_BINDING), &values) {
        (None, None) => {}
        (Some(g), Some(rows))
            if rows.len() / 4 <= TABLE_UNIFORM_ROWS && declares(module, g, TableMemory::Uniform, rows.len() / 4) => {}
        _ => return Err(AbiError::BadValues),
    }
    Ok(Abi {
        width,
        height,
        samples,
        entry_point: entry.name.clone(),
        workgroup: entry.workgroup_size,
        aov,
        table,
        values,
        adaptive,
        flat,
        display,
    })
}

/// Whether `qr_table` is declared as the table's memory asks.
fn declares(module: &Module, global: &naga::GlobalVariable, memory: TableMemory, rows: usize) -> bool {
    let vec4f = naga::TypeInner::Vector { size: naga::VectorSize::Quad, scalar: naga::Scalar::F32 };
    match (memory, global.space, &module.types[global.ty].inner) {
        (TableMemory::Uniform, naga::AddressSpace::Uniform, naga::TypeInner::Array { base, size, .. }) => {
            module.types[*base].inner == vec4f
                && matches!(size, naga::ArraySize::Constant(n) if n.get() as usize == rows)
        }
        (TableMemory::Texture, naga::AddressSpace::Handle, naga::TypeInner::Image { dim, arrayed, class }) => {
            *dim == naga::ImageDimension::D2
                && !arrayed
                && matches!(class, naga::ImageClass::Sampled { kind: naga::ScalarKind::Float, multi: false })
        }
        _ => false,
    }
}

/// The f32 values of a constant expression made of vectors and arrays of
/// numbers, in order; None for anything else.
fn flatten(module: &Module, expr: naga::Handle<Expression>, out: &mut Vec<f32>) -> Option<()> {
    match &module.global_expressions[expr] {
        Expression::Literal(Literal::F32(v)) => out.push(*v),
        Expression::Literal(Literal::AbstractFloat(v)) => out.push(*v as f32),
        Expression::Compose { components, .. } => {
            for c in components {
                flatten(module, *c, out)?;
            }
        }
        Expression::Splat { size, value } => {
            let mut one = Vec::new();
            flatten(module, *value, &mut one)?;
            for _ in 0..*size as usize {
                out.extend_from_slice(&one);
            }
        }
        Expression::ZeroValue(ty) => {
            let n = match module.types[*ty].inner {
                naga::TypeInner::Vector { size, .. } => size as usize,
                naga::TypeInner::Scalar(_) => 1,
                _ => return None,
            };
            out.extend(std::iter::repeat_n(0.0, n));
        }
        _ => return None,
    }
    Some(())
}

#[cfg(test)]
mod tests {
    /// A shader from before the output became a buffer is refused with a
    /// message saying what to do, not a driver's binding error.
    #[test]
    fn a_texture_output_is_refused() {
        let wgsl = "
            const QR_WIDTH: u32 = 4u;
            const QR_HEIGHT: u32 = 2u;
            const QR_SAMPLES: u32 = 1u;
            struct QrTile { origin: vec2u, size: vec2u }
            @group(0) @binding(0) var<uniform> qr_tile: QrTile;
            @group(0) @binding(1) var qr_output: texture_storage_2d<rgba32float, write>;
            @compute @workgroup_size(8, 8, 1)
            fn qr_main(@builtin(global_invocation_id) gid: vec3u) {
                textureStore(qr_output, gid.xy, vec4f(f32(qr_tile.size.x)));
            }
        ";
        let validated = crate::validate::validate(wgsl, "old.wgsl").unwrap();
        let error = super::read(&validated.module).unwrap_err();
        assert!(matches!(error, super::AbiError::OutputNotBuffer), "{error}");
        assert!(error.to_string().contains("compile its scene again"));
    }
}
