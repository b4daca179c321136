//! The generic baseline renderer: what one would write without quadray.
//!
//! One hand-written, scene-independent WGSL compute shader
//! ([`GENERIC_WGSL`], `src/generic/generic.wgsl`) reads the scene from
//! buffers and loops over its objects at run time, walking the Whitted ray
//! tree with a fixed-size stack of weighted rays instead of unrolled depth
//! levels. It computes the same picture as the compiled shader (same
//! intersection math, shading, offsets, camera, tracing frame and output
//! ABI), so the two can be compared for accuracy and speed;
//! `tests/generic.rs` and `examples/generic_vs_compiled.rs` do. Its math is
//! that of the compiled shader without the specialisation passes
//! (`--no-specialize`): every quadric in the general form.
//!
//! On lavapipe (llvmpipe), every loop iteration of an invocation counts
//! against one shared limit of 65535, after which the driver ends the loops.
//! The generic shader iterates for every object, quadric, candidate root and
//! light of every ray, about 100–200 iterations per ray, so pixels whose ray
//! tree has more than a few hundred rays (nested glass at 12 or more
//! bounces) come out too dark there. Hardware GPUs have no such limit. (The
//! compiled shader meets it too, much later: its per-level branch loops
//! nest, so glass at about 20 bounces.)
//!
//! This module packs the IR into the shader's buffer layouts: `#[repr(C)]`
//! [`bytemuck::Pod`] structs with explicit padding, whose offsets a unit
//! test checks against the layouts naga computes for the WGSL structs.
//! The wgpu side is [`crate::gpu::GenericPipeline`].

use crate::codegen::Frame;
use crate::gpu::{GenericPipeline, GenericScene, GpuError, RenderSettings};
use crate::image_io::FloatImage;
use crate::ir::{self, Light, Surface};
use crate::terms;
use crate::validate::{ValidateError, Validated};
use bytemuck::{Pod, Zeroable};
use std::sync::{LazyLock, OnceLock};

/// The generic shader's source: `generic.wgsl`, where each `// library: NAME`
/// line stands for that definition of the WGSL library the compiled shaders
/// share ([`crate::codegen::library_definition`]), and the material-term
/// marks for the fields of the one list.
pub static GENERIC_WGSL: LazyLock<String> = LazyLock::new(|| {
    const MARK: &str = "// library: ";
    include_str!("generic.wgsl")
        .lines()
        .map(|line| {
            let (indent, text) = line.split_at(line.len() - line.trim_start().len());
            let terms = text.strip_prefix("// ").and_then(|mark| term_lines(mark, indent));
            match line.strip_prefix(MARK) {
                Some(name) => crate::codegen::library_definition(name)
                    .unwrap_or_else(|| panic!("generic.wgsl includes {name}, which the library lacks"))
                    .to_string(),
                None => terms.unwrap_or_else(|| line.to_string()),
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n"
});

/// Entries of the shader's stack of pending rays (`STACK_SIZE` in the WGSL).
/// A ray with two children continues with the reflected one and pushes the
/// refracted one (the compiled shader's order, which the adaptive key
/// follows), so the stack holds at most one ray per depth
/// 1..=max_bounces: this is enough for [`crate::lower::MAX_BOUNCES`]. Were
/// it exceeded, the refracted child of a dielectric hit would be dropped.
pub const STACK_SIZE: u32 = 32;

/// The uniform header (WGSL `Header`, group 0 binding 2). 272 bytes.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Header {
    /// offset 0
    pub eye: [f32; 3],
    /// offset 12
    pub width: u32,
    /// offset 16
    pub ambient: [f32; 3],
    /// offset 28
    pub height: u32,
    /// offset 32
    pub background: [f32; 3],
    /// offset 44: samples per pixel (§3).
    pub samples: u32,
    /// offset 48: where the tracing frame's origin (the eye) lies in world
    /// space; textures are evaluated at p + origin.
    pub origin: [f32; 3],
    /// offset 60
    pub max_bounces: u32,
    /// offset 64
    pub object_count: u32,
    /// offset 68
    pub light_count: u32,
    /// offset 72: each sample's ray-cone spread, 0 for point-sampled
    /// textures (§5).
    pub spread: f32,
    /// offset 76: 1/samples.
    pub inv_samples: f32,
    /// offset 80: secondary-ray origin offset relative to max(|p|∞, |o|∞).
    pub offset_scale: f32,
    /// offset 84: the scene's min_weight.
    pub min_weight: f32,
    /// offset 88: the crossings of glass casters (§4.4) one invocation's
    /// shadow rays may make, all together, within lavapipe's loop limit
    /// ([`crate::passes::generic_crossing_budget`], at least 1); past them
    /// the pixel is marked cut. 0 where no dielectric casts shadows, whose
    /// shadow rays stop at any caster.
    pub crossings: u32,
    /// offset 92: padding to the arrays' 16-byte alignment.
    pub _pad: f32,
    /// offset 96: the primary direction's components about their zero
    /// lines ([`crate::passes::PrimaryRay`]), per component (α, β, value, 0).
    pub slope: [[f32; 4]; 3],
    /// offset 144: per component (X₀ whole, X₀ fraction, Y₀ whole, Y₀ fraction).
    pub zero: [[f32; 4]; 3],
    /// offset 192: the camera's unit right axis (§3.2).
    pub right: [f32; 3],
    /// offset 204: half the view's width (at unit distance, or in world
    /// units when orthographic).
    pub half_width: f32,
    /// offset 208: the camera's unit up axis.
    pub up: [f32; 3],
    /// offset 220: half the view's height.
    pub half_height: f32,
    /// offset 224: the camera's unit forward axis.
    pub forward: [f32; 3],
    /// offset 236: 1 for an orthographic camera.
    pub orthographic: u32,
    /// offset 240: the lens's radius; 0 unless the rays start on the lens
    /// ([`crate::passes::Rays::Lens`]).
    pub lens_radius: f32,
    /// offset 244: distance along forward to the plane in focus.
    pub focal_distance: f32,
    /// offset 248: each primary ray cone's width at its start (§5).
    pub cone_start: f32,
    /// offset 252: 2 / width.
    pub x_scale: f32,
    /// offset 256: an adaptive picture's first pass (§3.1): its one
    /// sample's ray-cone spread (`spread` is its refined samples').
    pub spread_one: f32,
    /// offset 260: the first pass's cone width at its start.
    pub cone_start_one: f32,
    /// offset 264: padding to the 16-byte stride.
    pub tail: [u32; 2],
}

/// A quadric as the rows of its symmetric matrix A = [[Q, l], [lᵀ, c]]
/// (WGSL `Quadric`, storage binding 3). 64 bytes.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuQuadric {
    /// offset 0: (xx, xy/2, xz/2, x/2)
    pub r0: [f32; 4],
    /// offset 16: (xy/2, yy, yz/2, y/2)
    pub r1: [f32; 4],
    /// offset 32: (xz/2, yz/2, zz, z/2)
    pub r2: [f32; 4],
    /// offset 48: (x/2, y/2, z/2, c)
    pub r3: [f32; 4],
}

/// An object (WGSL `Object`, storage binding 4). 80 bytes.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuObject {
    /// offset 0: index of its first quadric.
    pub first: u32,
    /// offset 4: number of quadrics (at least 1).
    pub count: u32,
    /// offset 8: index into the materials.
    pub material: u32,
    /// offset 12: 1 when it blocks shadow rays.
    pub shadows: u32,
    /// offset 16: world space to the space its texture lies in (§5), by
    /// rows (the linear part's row, the offset): the identity for a texture
    /// in world space or an object without a transform.
    pub frame: [[f32; 4]; 3],
    /// offset 64: index of its solid's first part in the solids (§2.3).
    pub solid: u32,
    /// offset 68: its solid's parts; 0 for an intersection of its quadrics.
    pub parts: u32,
    /// offset 72: padding to the 16-byte stride.
    pub pad: [u32; 2],
}

/// An entry of a solid (WGSL `vec4u`, storage binding 7), §2.3. A part is
/// (its body's quadrics, the quadrics it keeps, the index of its first
/// cut, its cuts), each set of quadrics a mask of the object's; a cut is
/// (its quadrics' mask, 0, 0, 0). An object's parts come first, then the
/// cuts they name.
pub type GpuSolid = [u32; 4];

/// `GpuMaterial::pattern`: a solid colour.
pub const PATTERN_SOLID: u32 = 0;
/// `GpuMaterial::pattern`: `Checker`.
pub const PATTERN_CHECKER: u32 = 1;
/// `GpuMaterial::pattern`: `Stripes`.
pub const PATTERN_STRIPES: u32 = 2;

/// A material (WGSL `Material`, storage binding 5): its colour or pattern,
/// then the terms of the one list ([`crate::terms::FIELDS`]) in WGSL's
/// layout ([`term_offsets`]). 64 bytes.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuMaterial {
    /// offset 0: the colour, or colour a of the pattern.
    pub color_a: [f32; 3],
    /// offset 12: PATTERN_*.
    pub pattern: u32,
    /// offset 16: colour b of the pattern.
    pub color_b: [f32; 3],
    /// offset 28: checker size or stripe width.
    pub scale: f32,
    /// offset 32: scale · TEXTURE_INSET, how far inside the pattern is evaluated.
    pub epsilon: f32,
    /// offset 36: stripes axis, 0 x, 1 y, 2 z.
    pub axis: u32,
    /// offset 40 ([`TERMS_AT`]): the terms' fields, each at its offset in
    /// [`term_offsets`], then the padding to the struct's 16-byte alignment.
    pub terms: [f32; TERM_WORDS],
}

/// Byte offset of the terms in [`GpuMaterial`].
pub const TERMS_AT: usize = 40;

/// The byte offset in the WGSL `Material` of each field of
/// [`crate::terms::FIELDS`], and the struct's size, by WGSL's layout rules:
/// an f32 aligns to 4 bytes, a vec3f to 16 and takes 12, and the struct
/// rounds up to its 16-byte alignment.
pub const fn term_offsets() -> ([usize; terms::FIELDS.len()], usize) {
    let mut offsets = [0; terms::FIELDS.len()];
    let mut at = TERMS_AT;
    let mut i = 0;
    while i < terms::FIELDS.len() {
        let (align, size) = match terms::FIELDS[i].kind {
            terms::Kind::Colour => (16, 12),
            terms::Kind::Scalar | terms::Kind::Optional => (4, 4),
        };
        at = at.next_multiple_of(align);
        offsets[i] = at;
        at += size;
        i += 1;
    }
    (offsets, at.next_multiple_of(16))
}

/// Words of [`GpuMaterial::terms`].
pub const TERM_WORDS: usize = (term_offsets().1 - TERMS_AT) / 4;

/// The WGSL the generic shader's `// material terms`, `// surface terms`
/// and `// copy the terms` lines stand for: the fields of the one list.
fn term_lines(mark: &str, indent: &str) -> Option<String> {
    let line = |f: &terms::Field| match mark {
        "material terms" | "surface terms" => format!("{indent}{}: {},", f.name, f.kind.wgsl()),
        _ => format!("{indent}s.{0} = m.{0};", f.name),
    };
    ["material terms", "surface terms", "copy the terms"]
        .contains(&mark)
        .then(|| terms::FIELDS.iter().map(line).collect::<Vec<_>>().join("\n"))
}

/// `GpuLight::kind`: a point light.
pub const LIGHT_POINT: u32 = 0;
/// `GpuLight::kind`: a directional light.
pub const LIGHT_DIRECTIONAL: u32 = 1;
/// `GpuLight::kind`: a spot light.
pub const LIGHT_SPOT: u32 = 2;
/// `GpuLight::kind`: a cell of an area light (§4.5).
pub const LIGHT_CELL: u32 = 3;

/// A light (WGSL `Light`, storage binding 6). 64 bytes.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuLight {
    /// offset 0: point: position; directional: unit vector toward the light.
    pub position: [f32; 3],
    /// offset 12: LIGHT_*.
    pub kind: u32,
    /// offset 16
    pub color: [f32; 3],
    /// offset 28: a spot's cos of its cone's half-angle (§4.1).
    pub cos_cone: f32,
    /// offset 32: a spot's unit axis.
    pub axis: [f32; 3],
    /// offset 44: a spot's cos of its hotspot's half-angle.
    pub cos_hotspot: f32,
    /// offset 48: a cell's second side (its first is `axis`, its corner
    /// `position`).
    pub edge: [f32; 3],
    /// offset 60: padding to the struct's 16-byte alignment.
    pub _pad: f32,
}

const _: () = {
    assert!(STACK_SIZE >= crate::lower::MAX_BOUNCES);
    assert!(size_of::<Header>() == 272);
    assert!(size_of::<GpuQuadric>() == 64);
    assert!(size_of::<GpuObject>() == 80);
    assert!(size_of::<GpuMaterial>() == term_offsets().1);
    assert!(size_of::<GpuLight>() == 64);
};

/// A scene packed for the generic shader. The arrays are never empty: an
/// empty one holds a single zeroed entry (a binding must not be empty),
/// which the counts in the header keep the shader from reading.
#[derive(Debug, Clone, PartialEq)]
pub struct Packed {
    /// The uniform header, binding 2.
    pub header: Header,
    /// Every object's quadrics, in scene order, binding 3.
    pub quadrics: Vec<GpuQuadric>,
    /// Binding 4.
    pub objects: Vec<GpuObject>,
    /// Binding 5.
    pub materials: Vec<GpuMaterial>,
    /// Binding 6.
    pub lights: Vec<GpuLight>,
    /// The solids' parts and cuts, binding 7.
    pub solids: Vec<GpuSolid>,
}

impl Packed {
    /// The buffers' bytes, as the dispatch takes them.
    pub fn scene(&self) -> GenericScene<'_> {
        GenericScene {
            width: self.header.width,
            height: self.header.height,
            header: bytemuck::bytes_of(&self.header),
            quadrics: bytemuck::cast_slice(&self.quadrics),
            objects: bytemuck::cast_slice(&self.objects),
            materials: bytemuck::cast_slice(&self.materials),
            lights: bytemuck::cast_slice(&self.lights),
            solids: bytemuck::cast_slice(&self.solids),
        }
    }
}

fn v3(v: glam::DVec3) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

fn non_empty<T: Zeroable>(mut v: Vec<T>) -> Vec<T> {
    if v.is_empty() {
        v.push(T::zeroed());
    }
    v
}

/// Packs a lowered (world-space) scene with the compiled shader's default
/// numerics: see [`pack_in_frame`].
pub fn pack(world: &ir::Module) -> Packed {
    pack_in_frame(world, Frame::default())
}

/// Packs a lowered (world-space) scene to be traced in `frame`, as the
/// compiled shader of that [`Frame`] traces it: [`Frame::Camera`] moves the
/// quadrics and point lights (in f64, by [`ir::Module::centred_on_eye`])
/// so the eye is the origin, and textures are looked up at p + the frame's
/// origin. Secondary rays start [`crate::passes::SCALED_OFFSET`]·max(|p|∞,
/// |o|∞) off the surface, in the frame traced, and roots are solved in the
/// stable form (the compiled shader's default offsets and roots). Every
/// number is rounded from f64 to f32 once, from the same f64 value the code
/// generator formats as a literal.
pub fn pack_in_frame(world: &ir::Module, frame: Frame) -> Packed {
    let traced = match frame {
        Frame::Camera => world.centred_on_eye(),
        Frame::World => world.clone(),
    };
    let origin = traced.origin;
    let module = &traced;
    let cam = &module.camera;
    let samples = module.image.samples;
    let primary = crate::passes::primary_ray(module);
    let header = Header {
        eye: v3(cam.eye),
        width: module.image.width,
        ambient: v3(module.ambient),
        height: module.image.height,
        background: v3(module.background),
        samples,
        origin: v3(origin),
        max_bounces: module.max_bounces,
        object_count: module.objects.len() as u32,
        light_count: module.lights.len() as u32,
        spread: module.image.cone_spread(cam, samples) as f32,
        inv_samples: (1.0 / f64::from(samples)) as f32,
        offset_scale: crate::passes::SCALED_OFFSET as f32,
        min_weight: module.min_weight as f32,
        crossings: if module.lights.is_empty() || !module.casts_through_glass() {
            0
        } else {
            let features = crate::passes::features_used(module);
            let rays = crate::passes::ray_bound(module, &features) * f64::from(samples);
            crate::passes::generic_crossing_budget(module, rays).max(1)
        },
        _pad: 0.0,
        slope: primary.components.map(|c| [c.alpha as f32, c.beta as f32, c.value as f32, 0.0]),
        zero: primary.components.map(|c| [c.x0.0 as f32, c.x0.1 as f32, c.y0.0 as f32, c.y0.1 as f32]),
        right: v3(cam.right),
        half_width: (cam.half_height * f64::from(module.image.width) / f64::from(module.image.height)) as f32,
        up: v3(cam.up),
        half_height: cam.half_height as f32,
        forward: v3(cam.forward),
        orthographic: u32::from(cam.projection == ir::Projection::Orthographic),
        lens_radius: match crate::passes::rays(module, None) {
            crate::passes::Rays::Lens => cam.lens.map_or(0.0, |l| l.radius as f32),
            _ => 0.0,
        },
        focal_distance: cam.lens.map_or(1.0, |l| l.focal_distance as f32),
        cone_start: module.image.cone_start(cam, samples) as f32,
        x_scale: (2.0 / f64::from(module.image.width)) as f32,
        spread_one: module.image.cone_spread(cam, 1) as f32,
        cone_start_one: module.image.cone_start(cam, 1) as f32,
        tail: [0; 2],
    };

    let mut quadrics = Vec::new();
    let mut solids = Vec::new();
    let mut objects = Vec::with_capacity(module.objects.len());
    for object in &module.objects {
        let (solid, parts) = pack_solid(object.solid.as_ref(), &mut solids);
        objects.push(GpuObject {
            solid,
            parts,
            pad: [0; 2],
            first: quadrics.len() as u32,
            count: object.quadrics.len() as u32,
            material: object.material as u32,
            shadows: u32::from(object.shadows),
            frame: match module.materials.get(object.material).and_then(|m| object.texture_frame(m)) {
                Some(f) => {
                    let row = |i: usize| {
                        let r = f.linear.row(i);
                        [r.x as f32, r.y as f32, r.z as f32, f.offset[i] as f32]
                    };
                    [row(0), row(1), row(2)]
                }
                None => [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]],
            },
        });
        quadrics.extend(object.quadrics.iter().map(|q| pack_quadric(&q.coeffs)));
    }
    let materials = module.materials.iter().map(pack_material).collect();
    let lights = module
        .lights
        .iter()
        .map(|light| match *light {
            Light::Point { position, color } => {
                GpuLight { position: v3(position), kind: LIGHT_POINT, color: v3(color), ..GpuLight::zeroed() }
            }
            Light::Directional { to_light, color } => {
                GpuLight { position: v3(to_light), kind: LIGHT_DIRECTIONAL, color: v3(color), ..GpuLight::zeroed() }
            }
            Light::Spot { position, axis, cos_cone, cos_hotspot, color } => GpuLight {
                position: v3(position),
                kind: LIGHT_SPOT,
                color: v3(color),
                cos_cone: cos_cone as f32,
                axis: v3(axis),
                cos_hotspot: cos_hotspot as f32,
                ..GpuLight::zeroed()
            },
            Light::Cell { corner, edges, color, .. } => GpuLight {
                position: v3(corner),
                kind: LIGHT_CELL,
                color: v3(color),
                axis: v3(edges[0]),
                edge: v3(edges[1]),
                ..GpuLight::zeroed()
            },
        })
        .collect();
    Packed {
        header,
        quadrics: non_empty(quadrics),
        objects: non_empty(objects),
        materials: non_empty(materials),
        lights: non_empty(lights),
        solids: non_empty(solids),
    }
}

/// Appends a solid's parts and cuts (see [`GpuSolid`]); returns where its
/// parts start and how many there are, (0, 0) for none.
fn pack_solid(solid: Option<&ir::Solid>, solids: &mut Vec<GpuSolid>) -> (u32, u32) {
    let Some(solid) = solid else { return (0, 0) };
    let mask = |quadrics: &mut dyn Iterator<Item = usize>| quadrics.fold(0u32, |m, j| m | 1 << j);
    let first = solids.len();
    let parts: usize = solid.bodies.iter().map(|b| b.parts.len()).sum();
    let mut cut = first + parts;
    for body in &solid.bodies {
        let body_mask = mask(&mut body.parts.iter().flat_map(ir::Part::quadrics));
        for part in &body.parts {
            solids.push([body_mask, mask(&mut part.keep.iter().copied()), cut as u32, part.cuts.len() as u32]);
            cut += part.cuts.len();
        }
    }
    for part in solid.bodies.iter().flat_map(|b| &b.parts) {
        solids.extend(part.cuts.iter().map(|c| [mask(&mut c.iter().copied()), 0, 0, 0]));
    }
    (first as u32, parts as u32)
}

fn pack_quadric(q: &ir::Coeffs) -> GpuQuadric {
    let m = q.to_matrix();
    // Symmetric, so rows and columns agree; the halves are taken in f64 as
    // the code generator does.
    let row = |i: usize| {
        let c = m.row(i);
        [c.x as f32, c.y as f32, c.z as f32, c.w as f32]
    };
    GpuQuadric { r0: row(0), r1: row(1), r2: row(2), r3: row(3) }
}

fn pack_material(m: &ir::Material) -> GpuMaterial {
    let (color_a, pattern, color_b, scale, axis) = match m.surface {
        Surface::Solid(c) => (c, PATTERN_SOLID, glam::DVec3::ZERO, 0.0, 0),
        Surface::Checker { a, b, size, .. } => (a, PATTERN_CHECKER, b, size, 0),
        Surface::Stripes { a, b, width, axis, .. } => (a, PATTERN_STRIPES, b, width, axis as u32),
    };
    let mut terms = [0.0f32; TERM_WORDS];
    let values = terms::Term::ALL.iter().flat_map(|&t| m.terms.values(t));
    for (value, at) in values.zip(term_offsets().0) {
        let word = (at - TERMS_AT) / 4;
        match value {
            terms::Value::Scalar(x) => terms[word] = x as f32,
            terms::Value::Colour(c) => terms[word..word + 3].copy_from_slice(&v3(c)),
        }
    }
    GpuMaterial {
        color_a: v3(color_a),
        pattern,
        color_b: v3(color_b),
        scale: scale as f32,
        epsilon: (scale * crate::ir::TEXTURE_INSET) as f32,
        axis,
        terms,
    }
}

/// Parses and validates [`GENERIC_WGSL`] with naga.
pub fn validate_generic() -> Result<Validated, ValidateError> {
    crate::validate::validate(&GENERIC_WGSL, "src/generic/generic.wgsl")
}

/// The validated generic module for `module`, parsed once per process for
/// each of 64 variants, each a constant of the source that lavapipe
/// folds away:
/// - scenes without an absorbing dielectric look up no medium at a hit;
/// - scenes without a dielectric never have two children for a ray and get
///   a one-entry stack (a function-local array costs lavapipe even when
///   unused: on the lens scene the 32-entry stack took the frame from 570
///   to 977 ms);
/// - scenes of one sample per pixel get no sample loop, scenes where no ray
///   has children no trace loop, scenes of one light no light loop
///   (lavapipe runs the code inside a loop with a run-time trip count at
///   about half speed: 600 → 300, 300 → 270 and 270 → 240 ms).
/// - scenes whose arrays fit uniform buffers ([`fits_uniform`]) get them
///   there instead of in storage buffers: lavapipe reads storage one lane
///   and one component at a time (the lens scene: 1,361 → 497 ms).
pub fn generic_module(module: &ir::Module) -> Result<&'static naga::Module, ValidateError> {
    static MODULES: [OnceLock<Result<naga::Module, ValidateError>>; 512] = [const { OnceLock::new() }; 512];
    let tree = module.max_bounces > 0 && module.materials.iter().any(|m| m.terms.ior.is_some());
    let many = module.image.samples > 1;
    let bounces = module.max_bounces > 0 && module.materials.iter().any(ir::Material::reflects);
    let one_light = module.lights.len() == 1;
    let uniform = fits_uniform(module);
    let absorbs = module.materials.iter().any(|m| m.terms.uses(crate::terms::Term::Absorption));
    let solids = module.objects.iter().any(|o| o.solid.is_some());
    let adaptive = module.image.adaptive.is_some();
    let flat = module.tests_flat_colour();
    let key = usize::from(tree)
        | usize::from(flat) << 8
        | usize::from(solids) << 6
        | usize::from(adaptive) << 7
        | usize::from(absorbs) << 5
        | usize::from(many) << 1
        | usize::from(bounces) << 2
        | usize::from(one_light) << 3
        | usize::from(uniform) << 4;
    let parsed = MODULES[key].get_or_init(|| {
        let mut source = GENERIC_WGSL.to_string();
        if !tree {
            source = source.replace(&stack_line(STACK_SIZE), &stack_line(1));
        }
        if !solids {
            source = without(&source, "solids");
        }
        if !adaptive {
            source = without(&source, "adaptive");
        }
        if !flat {
            source = without(&source, "flat");
        }
        for (name, on) in FLAGS.iter().zip([many, bounces, one_light, absorbs]) {
            source = source.replace(&flag_line(name, !on), &flag_line(name, on));
        }
        if uniform {
            for (name, ty, size) in SCENE_ARRAYS {
                source = source.replace(&storage_line(name, ty), &uniform_line(name, ty, size));
            }
        }
        crate::validate::validate(&source, "src/generic/generic.wgsl").map(|v| v.module)
    });
    parsed.as_ref().map_err(Clone::clone)
}

/// The scene arrays of [`GENERIC_WGSL`] at bindings 3..=6: name, WGSL type
/// and the size of one entry in bytes.
const SCENE_ARRAYS: [(&str, &str, usize); 5] = [
    ("quadrics", "Quadric", size_of::<GpuQuadric>()),
    ("objects", "Object", size_of::<GpuObject>()),
    ("materials", "Material", size_of::<GpuMaterial>()),
    ("lights", "Light", size_of::<GpuLight>()),
    ("solids", "vec4u", size_of::<GpuSolid>()),
];

/// Whether every scene array of `module` fits one uniform buffer binding
/// ([`crate::abi::UNIFORM_BINDING_BYTES`]).
pub fn fits_uniform(module: &ir::Module) -> bool {
    let quadrics: usize = module.objects.iter().map(|o| o.quadrics.len()).sum();
    let solids: usize = (module.objects.iter().flat_map(|o| &o.solid).flat_map(|s| &s.bodies).flat_map(|b| &b.parts))
        .map(|p| 1 + p.cuts.len())
        .sum();
    let counts = [quadrics, module.objects.len(), module.materials.len(), module.lights.len(), solids];
    counts.iter().zip(SCENE_ARRAYS).all(|(&n, (_, _, size))| n * size <= crate::abi::UNIFORM_BINDING_BYTES)
}

/// The line of [`GENERIC_WGSL`] that declares scene array `name` in storage.
fn storage_line(name: &str, ty: &str) -> String {
    format!("var<storage, read> {name}: array<{ty}>;")
}

/// The same array in a uniform buffer, as many entries as one binding holds.
fn uniform_line(name: &str, ty: &str, size: usize) -> String {
    format!("var<uniform> {name}: array<{ty}, {}>;", crate::abi::UNIFORM_BINDING_BYTES / size)
}

/// The boolean constants of [`GENERIC_WGSL`] a variant sets: the sample
/// grid, rays with children, exactly one light.
const FLAGS: [&str; 4] = ["SAMPLES", "BOUNCES", "ONE_LIGHT", "ABSORBS"];

/// `source` without the lines of `part` (from each `// {part}: begin` to
/// its `// {part}: end`): the solids' code and binding 7 for a scene
/// without a difference, union or merge, the adaptive passes' and binding 8
/// for a fixed-sample picture. So a scene without them gets the module it
/// had before they existed, but for the header's and Object's added words
/// (its frame within noise of that one's: `generic_vs_compiled` at
/// 320×240, showcase 167–253 against 258–278 ms, glass 555–590 against
/// 560–607 ms, without solids against the build before them).
fn without(source: &str, part: &str) -> String {
    let (begin, end) = (format!("// {part}: begin"), format!("// {part}: end"));
    let mut out = String::with_capacity(source.len());
    let mut skipping = false;
    for line in source.split_inclusive('\n') {
        match line.trim_end() {
            l if l == begin => skipping = true,
            l if l == end => skipping = false,
            _ if !skipping => out.push_str(line),
            _ => {}
        }
    }
    out
}

/// The line of [`GENERIC_WGSL`] that declares flag `name` with `value`.
fn flag_line(name: &str, value: bool) -> String {
    format!("const {name}: bool = {value};")
}

/// The line of [`GENERIC_WGSL`] that sizes its stack.
fn stack_line(size: u32) -> String {
    format!("const STACK_SIZE: u32 = {size}u;")
}

/// Renders a lowered scene with the generic shader: the same picture as
/// [`crate::render`] of the compiled scene, up to f32 rounding (an
/// adaptive one in its two passes, §3.1). Creates
/// the pipeline on every call; to render repeatedly, create a
/// [`GenericPipeline`] once.
pub fn render_generic(
    gpu: &crate::gpu::Gpu,
    module: &ir::Module,
    settings: RenderSettings,
) -> Result<FloatImage, crate::Error> {
    Ok(render_generic_counted(gpu, module, settings)?.image)
}

/// [`render_generic`], and for an adaptive picture how many pixels it refined.
pub fn render_generic_counted(
    gpu: &crate::gpu::Gpu,
    module: &ir::Module,
    settings: RenderSettings,
) -> Result<crate::Rendered, crate::Error> {
    let naga_module = generic_module(module).map_err(invalid)?;
    let pipeline = GenericPipeline::new(gpu, naga_module)?;
    let packed = pack(module);
    let (width, height) = (module.image.width, module.image.height);
    let Some(plan) = crate::adaptive::Plan::of(&module.image) else {
        let pixels = pipeline.render(gpu, &packed.scene(), settings)?;
        crate::pipeline::refuse_cut_trees(&pixels)?;
        return Ok(crate::Rendered { image: FloatImage { width, height, pixels }, refined: None });
    };
    let mut next = |first: &[f32], traced: &[crate::adaptive::Traced]| plan.next(first, traced);
    let passes = pipeline.render_adaptive(gpu, &packed.scene(), settings, &mut next)?;
    crate::pipeline::adaptive_rendered(&plan, passes)
}

fn invalid(e: ValidateError) -> GpuError {
    GpuError::Pipeline(format!("the built-in generic shader is invalid: {}", e.rendered))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::offset_of;

    #[test]
    fn the_generic_shader_validates() {
        let validated = validate_generic().unwrap_or_else(|e| panic!("{}", e.rendered));
        let entry = &validated.module.entry_points;
        assert_eq!(entry.len(), 1);
        assert_eq!(entry[0].name, "qr_main");
    }

    /// Without its solids the module has no trace of them (no binding 7,
    /// no solid routine) and still validates; with them it reads binding 7.
    #[test]
    fn a_module_without_solids_leaves_their_code_out() {
        let bare = without(&GENERIC_WGSL, "solids");
        for trace in ["solids[", "solid_hit", "part_holds", "@binding(7)"] {
            assert!(!bare.contains(trace), "{trace} left in");
        }
        let module = crate::validate::validate(&bare, "generic without solids").unwrap().module;
        let binds_7 = |m: &naga::Module| {
            m.global_variables.iter().any(|(_, g)| g.binding.as_ref().is_some_and(|b| b.binding == 7))
        };
        assert!(!binds_7(&module));
        assert!(binds_7(&validate_generic().unwrap().module));
    }

    /// Every library definition is in the generic shader once, word for
    /// word, and in the compiled showcase at 4 samples (spans, roots,
    /// Fresnel, the filtered checker, the light sample, the hit, the
    /// samples) as well; the point-sampled textures, which the generic
    /// shader takes as a footprint of width 0, in the showcase with
    /// `texture_filter: Point`; the lens's points only with a lens, and
    /// the conductor's Fresnel, the channel maximum and the spot's cone only
    /// with a metal and a spot light.
    #[test]
    fn the_library_is_shared_word_for_word() {
        assert!(!GENERIC_WGSL.contains("// library:"));
        let source = include_str!("../../scenes/showcase.ron");
        let options = crate::CompileOptions { samples: Some(4), ..Default::default() };
        let showcase = crate::compile_source(source, "showcase.ron", &options).unwrap().shader.wgsl;
        let point = source.replace("image: (", "image: (texture_filter: Point, ");
        let point = crate::compile_source(&point, "showcase.ron", &options).unwrap().shader.wgsl;
        let lens = source.replace("fov_y: 40.0)", "fov_y: 40.0, aperture: 0.2)");
        let lens = crate::compile_source(&lens, "showcase.ron", &options).unwrap().shader.wgsl;
        let tinted = source
            .replace("mirror: 0.9", "metal: (0.95, 0.64, 0.54)")
            .replace("offset: 0.0)]),", "offset: 0.0)], transform: (rotate: (0.0, 10.0, 0.0))),")
            .replace(
                "lights: [",
                "lights: [Spot(position: (0.0, 5.0, 2.0), direction: (0.0, -1.0, -0.3), cone: 30.0, hotspot: 20.0), \
             Area(corner: (-1.0, 6.0, 0.0), edges: ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0))),",
            );
        let tinted = crate::compile_source(&tinted, "showcase.ron", &options).unwrap().shader.wgsl;
        for (name, text) in crate::codegen::library_definitions() {
            let point_only = ["checker", "stripes"].contains(name);
            let lens_only = ["lens_seed", "lens_offset", "concentric_disk"].contains(name);
            let metal_only =
                ["schlick", "largest", "spot_factor", "light_seed", "light_jitter", "footprint_in"].contains(name);
            let in_generic = if point_only { 0 } else { 1 };
            assert_eq!(GENERIC_WGSL.matches(text.as_str()).count(), in_generic, "{name} in the generic shader");
            let compiled = if point_only {
                &point
            } else if lens_only {
                assert_eq!(showcase.matches(text.as_str()).count(), 0, "{name} without a lens");
                &lens
            } else if metal_only {
                assert_eq!(showcase.matches(text.as_str()).count(), 0, "{name} without a metal");
                &tinted
            } else {
                &showcase
            };
            if !name.starts_with("stripes") {
                assert_eq!(compiled.matches(text.as_str()).count(), 1, "{name} in the compiled showcase");
            }
        }
        // The tap limit the shaders write is the one the passes budget for.
        let footprint = crate::codegen::library_definition("footprint").unwrap();
        assert!(footprint.contains(&format!("{}.0", crate::ir::MAX_TEXTURE_TAPS)));
        // The stable roots, not the textbook ones.
        assert!(crate::codegen::library_definition("span_quadratic").unwrap().contains("span_roots"));
    }

    #[test]
    fn the_stack_size_matches_the_shader_and_the_bounce_limit() {
        assert!(GENERIC_WGSL.contains(&stack_line(STACK_SIZE)));
        for (name, default) in FLAGS.iter().zip([true, true, false, true]) {
            assert!(GENERIC_WGSL.contains(&flag_line(name, default)), "{name}");
        }
    }

    /// The Rust layouts match what naga computes for the WGSL structs.
    #[test]
    fn rust_layouts_match_the_wgsl_structs() {
        let module = validate_generic().unwrap().module;
        let layout = |name: &str| -> (Vec<(String, u32)>, u32) {
            let ty = module.types.iter().find(|(_, t)| t.name.as_deref() == Some(name)).unwrap().1;
            match &ty.inner {
                naga::TypeInner::Struct { members, span } => {
                    (members.iter().map(|m| (m.name.clone().unwrap(), m.offset)).collect(), *span)
                }
                other => panic!("{name} is {other:?}"),
            }
        };
        let check = |name: &str, size: usize, offsets: &[(&str, usize)]| {
            let (members, span) = layout(name);
            assert_eq!(span as usize, size, "size of {name}");
            assert_eq!(members.len(), offsets.len(), "members of {name}");
            for ((wgsl_name, wgsl_offset), (rust_name, rust_offset)) in members.iter().zip(offsets) {
                assert_eq!(wgsl_name, rust_name, "{name}");
                assert_eq!(*wgsl_offset as usize, *rust_offset, "{name}.{wgsl_name}");
            }
        };
        check(
            "Header",
            size_of::<Header>(),
            &[
                ("eye", offset_of!(Header, eye)),
                ("width", offset_of!(Header, width)),
                ("ambient", offset_of!(Header, ambient)),
                ("height", offset_of!(Header, height)),
                ("background", offset_of!(Header, background)),
                ("samples", offset_of!(Header, samples)),
                ("origin", offset_of!(Header, origin)),
                ("max_bounces", offset_of!(Header, max_bounces)),
                ("object_count", offset_of!(Header, object_count)),
                ("light_count", offset_of!(Header, light_count)),
                ("spread", offset_of!(Header, spread)),
                ("inv_samples", offset_of!(Header, inv_samples)),
                ("offset_scale", offset_of!(Header, offset_scale)),
                ("min_weight", offset_of!(Header, min_weight)),
                ("crossings", offset_of!(Header, crossings)),
                ("slope", offset_of!(Header, slope)),
                ("zero", offset_of!(Header, zero)),
                ("right", offset_of!(Header, right)),
                ("half_width", offset_of!(Header, half_width)),
                ("up", offset_of!(Header, up)),
                ("half_height", offset_of!(Header, half_height)),
                ("forward", offset_of!(Header, forward)),
                ("orthographic", offset_of!(Header, orthographic)),
                ("lens_radius", offset_of!(Header, lens_radius)),
                ("focal_distance", offset_of!(Header, focal_distance)),
                ("cone_start", offset_of!(Header, cone_start)),
                ("x_scale", offset_of!(Header, x_scale)),
                ("spread_one", offset_of!(Header, spread_one)),
                ("cone_start_one", offset_of!(Header, cone_start_one)),
                ("tail", offset_of!(Header, tail)),
            ],
        );
        check(
            "Quadric",
            size_of::<GpuQuadric>(),
            &[
                ("r0", offset_of!(GpuQuadric, r0)),
                ("r1", offset_of!(GpuQuadric, r1)),
                ("r2", offset_of!(GpuQuadric, r2)),
                ("r3", offset_of!(GpuQuadric, r3)),
            ],
        );
        check(
            "Object",
            size_of::<GpuObject>(),
            &[
                ("first", offset_of!(GpuObject, first)),
                ("count", offset_of!(GpuObject, count)),
                ("material", offset_of!(GpuObject, material)),
                ("shadows", offset_of!(GpuObject, shadows)),
                ("frame", offset_of!(GpuObject, frame)),
                ("solid", offset_of!(GpuObject, solid)),
                ("parts", offset_of!(GpuObject, parts)),
                ("pad", offset_of!(GpuObject, pad)),
            ],
        );
        // The colour and pattern, then the terms' fields from the one list
        // where the packing puts them.
        let mut material = vec![
            ("color_a", offset_of!(GpuMaterial, color_a)),
            ("pattern", offset_of!(GpuMaterial, pattern)),
            ("color_b", offset_of!(GpuMaterial, color_b)),
            ("scale", offset_of!(GpuMaterial, scale)),
            ("epsilon", offset_of!(GpuMaterial, epsilon)),
            ("axis", offset_of!(GpuMaterial, axis)),
        ];
        material.extend(terms::FIELDS.iter().map(|f| f.name).zip(term_offsets().0));
        check("Material", size_of::<GpuMaterial>(), &material);
        assert_eq!(offset_of!(GpuMaterial, terms), TERMS_AT);
        check(
            "Light",
            size_of::<GpuLight>(),
            &[
                ("position", offset_of!(GpuLight, position)),
                ("kind", offset_of!(GpuLight, kind)),
                ("color", offset_of!(GpuLight, color)),
                ("cos_cone", offset_of!(GpuLight, cos_cone)),
                ("axis", offset_of!(GpuLight, axis)),
                ("cos_hotspot", offset_of!(GpuLight, cos_hotspot)),
                ("edge", offset_of!(GpuLight, edge)),
            ],
        );
    }

    #[test]
    fn constants_match_the_shader() {
        for (name, value) in [
            ("PATTERN_SOLID", PATTERN_SOLID),
            ("PATTERN_CHECKER", PATTERN_CHECKER),
            ("PATTERN_STRIPES", PATTERN_STRIPES),
            ("LIGHT_POINT", LIGHT_POINT),
            ("LIGHT_DIRECTIONAL", LIGHT_DIRECTIONAL),
            ("LIGHT_SPOT", LIGHT_SPOT),
            ("LIGHT_CELL", LIGHT_CELL),
        ] {
            assert!(GENERIC_WGSL.contains(&format!("const {name}: u32 = {value}u;")), "{name}");
        }
    }

    #[test]
    fn packing_keeps_order_counts_and_coefficients() {
        let source = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/showcase.ron")).unwrap();
        let compiled = crate::compile_source(&source, "showcase.ron", &Default::default()).unwrap();
        let packed = pack(&compiled.ir);
        // Traced with the eye at the origin.
        let traced = compiled.ir.centred_on_eye();
        let eye = traced.origin;
        assert_eq!(packed.header.eye, [0.0; 3]);
        assert_eq!(packed.header.origin, v3(eye));
        let ir = &traced;
        assert_eq!(packed.header.object_count as usize, ir.objects.len());
        assert_eq!(packed.header.light_count as usize, ir.lights.len());
        assert_eq!(packed.objects.len(), ir.objects.len());
        assert_eq!(packed.quadrics.len(), ir.objects.iter().map(|o| o.quadrics.len()).sum::<usize>());
        // The hourglass's cone: y² coefficient -tan²(25°), y linear term 2·tan²(25°)·1.
        let cone = &packed.quadrics[packed.objects[3].first as usize];
        let c = ir.objects[3].quadrics[0].coeffs;
        assert_eq!(cone.r1[1], c.yy as f32);
        assert_eq!(cone.r1[3], (c.y / 2.0) as f32);
        assert_eq!(cone.r3[1], (c.y / 2.0) as f32);
        assert_eq!(cone.r3[3], c.c as f32);
        // Symmetric.
        assert_eq!(cone.r0[2], cone.r2[0]);
        let floor = &packed.materials[packed.objects[0].material as usize];
        assert_eq!(floor.pattern, PATTERN_CHECKER);
        assert_eq!(floor.epsilon, 1e-3f32);
        // ior's word, where the layout test has WGSL read it.
        let ior = terms::FIELDS.iter().position(|f| f.name == "ior").unwrap();
        let ior = (term_offsets().0[ior] - TERMS_AT) / 4;
        let glass = packed.materials.iter().find(|m| m.terms[ior] > 0.0).unwrap();
        assert_eq!(glass.terms[ior], 1.5);
    }

    #[test]
    fn empty_scenes_pack_one_zeroed_entry_per_array() {
        let source = "Scene(camera: (eye: (0.0, 0.0, 5.0), look_at: (0.0, 0.0, 0.0)))";
        let ir = crate::lower::lower(&crate::scene::parse(source, "empty.ron").unwrap()).unwrap();
        let packed = pack(&ir);
        assert_eq!(packed.header.object_count, 0);
        assert_eq!(packed.header.light_count, 0);
        assert_eq!(packed.quadrics, vec![GpuQuadric::zeroed()]);
        assert_eq!(packed.lights, vec![GpuLight::zeroed()]);
    }
}
