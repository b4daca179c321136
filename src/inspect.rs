//! What a compilation produced, for people (`quadray inspect`) and scripts
//! (`--json`): objects and their routines, materials and their features,
//! what was left out and why, and the shader's size.

use crate::Compiled;
use crate::ir::{self, Light, Surface};
use serde::Serialize;

/// What `quadray inspect` prints (`Display`) or writes as JSON (`Serialize`).
#[derive(Debug, Serialize)]
pub struct Report {
    /// The scene's name, as given to [`report`].
    pub scene: String,
    /// [width, height, samples per pixel].
    pub image: [u32; 3],
    /// How pixels and textures are sampled (docs/semantics.md §3, §3.1,
    /// §5.1), in words: the refined pixels' count is known only after a
    /// render, whose summary line gives it.
    pub sampler: String,
    /// How the linear picture is shown in 8 bits (docs/semantics.md §9.1),
    /// in words.
    pub display: String,
    /// The camera's projection and lens (docs/semantics.md §3.2), in words.
    pub camera: String,
    /// The scene's `max_bounces`, after any override.
    pub max_bounces: u32,
    /// The objects, in scene order.
    pub objects: Vec<ObjectReport>,
    /// The materials some object uses, in file order.
    pub materials: Vec<MaterialReport>,
    /// One description per light, e.g. `point at (1, 2, 3)`.
    pub lights: Vec<String>,
    /// Depth levels emitted (trace_0 ..).
    pub trace_levels: u32,
    /// The features the scene uses, by name.
    pub features_used: Vec<String>,
    /// (feature, why it was left out).
    pub features_left_out: Vec<(String, String)>,
    /// What each specialisation pass decided.
    pub passes: Vec<crate::passes::PassEntry>,
    /// The kernel form, the cost model's estimates and why it was chosen.
    pub kernel: crate::passes::Kernel,
    /// Size of the shader that was compiled.
    pub shader: ShaderSize,
    /// The same scene with the passes off (`--no-specialize`).
    pub unspecialized: Option<ShaderSize>,
    /// The cold pipeline creation measured on an adapter (`inspect
    /// --measure`), seconds, beside the cost model's prediction.
    pub measured_pipeline_s: Option<f64>,
}

/// One object of the report.
#[derive(Debug, Serialize)]
pub struct ObjectReport {
    /// The object's name in the scene.
    pub name: String,
    /// The name of its material.
    pub material: String,
    /// Whether it blocks shadow rays.
    pub casts_shadows: bool,
    /// Its quadrics, one per shape, in order.
    pub quadrics: Vec<QuadricReport>,
    /// Its solid in words, for a difference, union or merge (§2.3).
    pub solid: Option<String>,
}

/// One quadric of an object.
#[derive(Debug, Serialize)]
pub struct QuadricReport {
    /// The generated function prefix, e.g. `q3`.
    pub function: String,
    /// The scene shape it came from (`Sphere`, `Slab`, ...).
    pub kind: &'static str,
    /// The routine the passes chose, as its WGSL comment words it.
    pub routine: &'static str,
    /// xx, yy, zz, xy, xz, yz, x, y, z, c in world space.
    pub coefficients: [f64; 10],
}

/// One material of the report.
#[derive(Debug, Serialize)]
pub struct MaterialReport {
    /// Its name in the scene.
    pub name: String,
    /// Its colour or texture, then each term it uses, in words
    /// (e.g. `mirror 0.5`).
    pub features: Vec<String>,
}

/// How big a compiled shader is, by several measures.
#[derive(Debug, Serialize)]
pub struct ShaderSize {
    /// Lines of WGSL text.
    pub wgsl_lines: usize,
    /// Functions, entry points included.
    pub functions: usize,
    /// Expressions in naga's IR: in functions, entry points and globals.
    pub naga_expressions: usize,
    /// Words of the SPIR-V naga writes for it; 0 when naga cannot write it.
    pub spirv_words: usize,
    /// What a driver compiles after inlining every call into the entry
    /// point: naga expressions and the deepest control-flow nesting.
    pub inlined: crate::validate::Inlined,
}

impl ShaderSize {
    /// Measures a compiled shader.
    pub fn of(compiled: &Compiled) -> Self {
        Self::of_module(&compiled.validated, &compiled.shader.wgsl, &compiled.abi.entry_point)
    }

    /// Measures a validated shader: its text, module and entry point.
    pub fn of_module(validated: &crate::validate::Validated, wgsl: &str, entry: &str) -> Self {
        let module = &validated.module;
        let expressions = module.functions.iter().map(|(_, f)| f.expressions.len()).sum::<usize>()
            + module.entry_points.iter().map(|e| e.function.expressions.len()).sum::<usize>()
            + module.global_expressions.len();
        let spirv = crate::translate::translate(validated, crate::translate::Language::Spv);
        Self {
            wgsl_lines: wgsl.lines().count(),
            functions: module.functions.len() + module.entry_points.len(),
            naga_expressions: expressions,
            spirv_words: spirv.map_or(0, |bytes| bytes.len() / 4),
            inlined: crate::validate::inlined(module, entry).unwrap_or_default(),
        }
    }
}

/// Builds the report of a compiled scene; `unspecialized` is the same scene
/// compiled with the passes off, for the size comparison.
pub fn report(compiled: &Compiled, unspecialized: Option<&Compiled>, scene: &str) -> Report {
    let ir = &compiled.ir;
    let features = crate::passes::features_used(ir);
    let spec = &compiled.spec;
    let objects = (ir.objects.iter().zip(spec.forms.iter().zip(&spec.principal)).zip(ir.quadric_ids()))
        .map(|((o, (forms, principal)), ids)| ObjectReport {
            name: o.name.clone(),
            material: ir.materials[o.material].name.clone(),
            casts_shadows: o.shadows,
            solid: o.solid.as_ref().map(|s| crate::passes::solid::describe(s, o.quadrics.len(), ids.start)),
            quadrics: o
                .quadrics
                .iter()
                .zip(forms.iter().zip(principal))
                .zip(ids)
                .map(|((q, (form, principal)), id)| QuadricReport {
                    function: format!("q{id}"),
                    kind: q.source,
                    routine: form.routine(principal.as_ref()),
                    coefficients: q.coeffs.to_array(),
                })
                .collect(),
        })
        .collect();
    let materials =
        ir.materials.iter().map(|m| MaterialReport { name: m.name.clone(), features: material_features(m) }).collect();
    // An area light's cells are consecutive: one line for the light.
    let mut firsts = Vec::new();
    let mut i = 0;
    while let Some(light) = ir.lights.get(i) {
        firsts.push((i, light));
        i += if let Light::Cell { cells, .. } = light { (*cells as usize).max(1) } else { 1 };
    }
    let lights = firsts
        .into_iter()
        .map(|(i, l)| match l {
            Light::Cell { corner, edges, cells, .. } => {
                let last = ir.lights.get(i + *cells as usize - 1);
                let far = last.and_then(|l| l.position((1.0, 1.0))).unwrap_or(*corner);
                let (u, v) = (edges[0].length(), edges[1].length());
                format!(
                    "area from ({}, {}, {}) to ({}, {}, {}), {cells} cell(s) of {u:.3} × {v:.3}",
                    corner.x, corner.y, corner.z, far.x, far.y, far.z
                )
            }
            Light::Point { position, .. } => format!("point at ({}, {}, {})", position.x, position.y, position.z),
            Light::Directional { to_light, .. } => {
                format!("directional from ({:.3}, {:.3}, {:.3})", to_light.x, to_light.y, to_light.z)
            }
            Light::Spot { position, axis, cos_cone, cos_hotspot, .. } => format!(
                "spot at ({}, {}, {}) toward ({:.3}, {:.3}, {:.3}), cone {:.2}°, hotspot {:.2}°",
                position.x,
                position.y,
                position.z,
                axis.x,
                axis.y,
                axis.z,
                cos_cone.acos().to_degrees(),
                cos_hotspot.acos().to_degrees()
            ),
        })
        .collect();
    let (used, left_out) = feature_lists(ir, &features);
    Report {
        scene: scene.to_string(),
        image: [ir.image.width, ir.image.height, ir.image.samples],
        sampler: sampler(&ir.image, ir.has_textures()),
        display: display(&ir.image.display),
        camera: camera(&ir.camera, &ir.image),
        max_bounces: ir.max_bounces,
        objects,
        materials,
        lights,
        trace_levels: features.trace_levels,
        features_used: used,
        features_left_out: left_out,
        passes: compiled.spec.log.clone(),
        kernel: compiled.spec.kernel.clone(),
        shader: ShaderSize::of(compiled),
        unspecialized: unspecialized.map(ShaderSize::of),
        measured_pipeline_s: None,
    }
}

/// How inspect names a texture's space: nothing for the default.
fn space_words(space: ir::TextureSpace) -> &'static str {
    match space {
        ir::TextureSpace::Object => "",
        ir::TextureSpace::World => ", in world space",
    }
}

fn material_features(m: &ir::Material) -> Vec<String> {
    let mut out = vec![match m.surface {
        Surface::Solid(c) => format!("colour ({}, {}, {})", c.x, c.y, c.z),
        Surface::Checker { size, space, .. } => format!("checker texture, size {size}{}", space_words(space)),
        Surface::Stripes { width, axis, space, .. } => {
            format!("stripes along {}, width {width}{}", ["x", "y", "z"][axis], space_words(space))
        }
    }];
    let used = crate::terms::Term::ALL.iter().filter(|&&t| m.terms.uses(t));
    out.extend(used.map(|&t| m.terms.show(t)));
    out
}

fn feature_lists(ir: &ir::Module, f: &crate::passes::Features) -> (Vec<String>, Vec<(String, String)>) {
    let notes = crate::passes::feature_notes(ir, f);
    let used = notes.iter().filter(|n| n.left_out.is_none()).map(|n| n.feature.to_string()).collect();
    let left = notes.into_iter().filter_map(|n| Some((n.feature.to_string(), n.left_out?))).collect();
    (used, left)
}

/// The sampler in words.
fn sampler(image: &crate::ir::Image, textured: bool) -> String {
    let n = image.samples;
    let pixels = match (image.adaptive, n) {
        (Some(t), _) => {
            let run = crate::adaptive::first_run(n);
            let rest = if run < n {
                format!(", and all {n} where those {run} disagree (their keys, or their colours by as much)")
            } else {
                String::new()
            };
            // The colour test's picture (§3.1): filtered textures at their means.
            let flat = if textured && image.texture_filter == crate::ir::TextureFilter::Box {
                " (its primary hit's texture at its mean)"
            } else {
                ""
            };
            format!(
                "adaptive: each pixel's centre, then {run} samples where its key (objects hit, lights blocked) differs \
                 from a neighbour's or its 8-bit colour{flat} bends by more than {:.1} levels along its row or \
                 column{rest}",
                t * 255.0
            )
        }
        (None, 1) => "the pixel centre".to_string(),
        (None, _) => format!("{n} samples of the R2 sequence a pixel"),
    };
    let textures = match (textured, image.texture_filter) {
        (false, _) => return pixels,
        (true, crate::ir::TextureFilter::Box) => "textures box-filtered over each sample's ray cone",
        (true, crate::ir::TextureFilter::Point) => "textures point sampled",
    };
    format!("{pixels}; {textures}")
}

/// The camera in words.
fn camera(c: &crate::ir::Camera, image: &crate::ir::Image) -> String {
    let aspect = f64::from(image.width) / f64::from(image.height);
    let view = match c.projection {
        crate::ir::Projection::Perspective => {
            format!("perspective, {:.1}° vertical field of view", 2.0 * c.half_height.atan().to_degrees())
        }
        crate::ir::Projection::Orthographic => format!(
            "orthographic, parallel rays over a view {:.4} × {:.4} world units",
            2.0 * c.half_height * aspect,
            2.0 * c.half_height
        ),
    };
    match c.lens {
        None => view,
        Some(lens) if image.samples > 1 => format!(
            "{view}; thin lens of radius {} in focus at {} along the view, one lens point per sample",
            lens.radius, lens.focal_distance
        ),
        Some(lens) => format!(
            "{view}; thin lens of radius {} in focus at {}, unseen at one sample a pixel (the lens's centre)",
            lens.radius, lens.focal_distance
        ),
    }
}

/// The display in words.
fn display(d: &crate::ir::Display) -> String {
    let curve = match d.tone_map {
        crate::ir::ToneMap::None => "clamped to [0, 1]",
        crate::ir::ToneMap::Reinhard => "Reinhard tone map x/(1+x)",
        crate::ir::ToneMap::Aces => "ACES-fitted tone map",
    };
    let exposure = if d.exposure == 0.0 {
        String::new()
    } else {
        format!("exposure {:+} stops (×{}), then ", d.exposure, d.scale())
    };
    format!("linear radiance, {exposure}{curve}, sRGB 8-bit (OpenEXR stays linear)")
}

impl std::fmt::Display for Report {
    fn fmt(&self, out: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let [w, h, s] = self.image;
        writeln!(out, "{}: {w}×{h}, {s} sample(s), max_bounces {}", self.scene, self.max_bounces)?;
        writeln!(out, "sampler: {}", self.sampler)?;
        writeln!(out, "camera: {}", self.camera)?;
        writeln!(out, "display: {}", self.display)?;
        writeln!(out, "\nobjects (coefficients in world space)")?;
        for o in &self.objects {
            let shadows = if o.casts_shadows { "" } else { ", casts no shadow" };
            writeln!(out, "  \"{}\" (material \"{}\"{shadows})", o.name, o.material)?;
            if let Some(solid) = &o.solid {
                writeln!(out, "    {solid}")?;
            }
            for q in &o.quadrics {
                writeln!(out, "    {:<4} {:<12} {}", q.function, q.kind, q.routine)?;
                writeln!(out, "         {}", polynomial(&q.coefficients))?;
            }
        }
        writeln!(out, "\nmaterials")?;
        for m in &self.materials {
            writeln!(out, "  \"{}\": {}", m.name, m.features.join(", "))?;
        }
        writeln!(out, "\nlights (world space)")?;
        if self.lights.is_empty() {
            writeln!(out, "  none")?;
        }
        for l in &self.lights {
            writeln!(out, "  {l}")?;
        }
        let k = &self.kernel;
        let levels = match k.form {
            crate::passes::KernelForm::Looped => format!("one loop, {} pending-ray slot(s)", k.stack),
            _ if self.trace_levels == 1 => "trace_0".to_string(),
            _ => format!("trace_0 .. trace_{}", self.trace_levels - 1),
        };
        writeln!(out, "\ntrace levels: {} ({levels})", self.trace_levels)?;
        writeln!(out, "kernel: {} ({})", k.form.name(), k.reason)?;
        for (name, e) in [("unrolled", &k.unrolled), ("looped", &k.looped)] {
            writeln!(
                out,
                "  {name:<9} estimated {} inlined expressions, nesting {}, cold pipeline {:.2} s",
                e.size, e.nesting, e.pipeline_s
            )?;
        }
        writeln!(
            out,
            "  measured  {} inlined expressions, nesting {} (the form emitted)",
            self.shader.inlined.expressions, self.shader.inlined.nesting
        )?;
        let predicted = k.emitted().pipeline_s;
        match self.measured_pipeline_s {
            Some(s) => writeln!(
                out,
                "  pipeline  predicted {predicted:.2} s cold, measured {s:.2} s (an empty shader cache; {:.2}× the prediction)",
                s / predicted
            )?,
            None => writeln!(out, "  pipeline  predicted {predicted:.2} s cold (`--measure` times it)")?,
        }
        writeln!(
            out,
            "features used: {}",
            if self.features_used.is_empty() { "none".into() } else { self.features_used.join(", ") }
        )?;
        writeln!(out, "left out:")?;
        for (feature, why) in &self.features_left_out {
            writeln!(out, "  {feature}: {why}")?;
        }
        writeln!(out, "\npasses")?;
        if self.passes.is_empty() {
            writeln!(out, "  none (--no-specialize)")?;
        }
        for entry in &self.passes {
            writeln!(out, "  {:<9} {:<28} {}", entry.pass, entry.subject, entry.decision)?;
        }
        let line = |size: &ShaderSize| {
            format!(
                "{} lines of WGSL, {} functions, {} naga expressions, {} SPIR-V words",
                size.wgsl_lines, size.functions, size.naga_expressions, size.spirv_words
            )
        };
        writeln!(out, "\nshader:        {}", line(&self.shader))?;
        match &self.unspecialized {
            Some(general) => writeln!(out, "unspecialised: {}", line(general)),
            None => Ok(()),
        }
    }
}

/// The world-space f(p) as a person would write it.
fn polynomial(c: &[f64; 10]) -> String {
    const TERMS: [&str; 10] = ["x²", "y²", "z²", "xy", "xz", "yz", "x", "y", "z", ""];
    let mut out = String::new();
    for (value, term) in c.iter().zip(TERMS) {
        if *value == 0.0 {
            continue;
        }
        // A unit coefficient (after rounding to six decimals) is left out.
        let magnitude = round(value.abs());
        let number = if magnitude == 1.0 && !term.is_empty() { String::new() } else { format!("{magnitude}") };
        let sign = if *value < 0.0 { "−" } else { "+" };
        if out.is_empty() {
            if *value < 0.0 {
                out.push('−');
            }
        } else {
            out.push_str(&format!(" {sign} "));
        }
        out.push_str(&number);
        out.push_str(term);
    }
    format!("f = {}", if out.is_empty() { "0".into() } else { out })
}

fn round(v: f64) -> f64 {
    (v * 1e6).round() / 1e6
}

/// What `inspect SHADER.wgsl` prints: what the shader's ABI says and its size.
#[derive(Debug, Serialize)]
pub struct ShaderReport {
    /// The file, as given.
    pub shader: String,
    /// [width, height, samples per pixel], from its QR_* constants.
    pub image: [u32; 3],
    /// `colour`, or the AOV it writes.
    pub output: String,
    /// The compute entry point and its workgroup size.
    pub entry_point: String,
    /// `@workgroup_size`.
    pub workgroup: [u32; 3],
    /// Rows of its QR_TABLE, 0 without a table.
    pub table_rows: usize,
    /// Its size, as for a compiled scene.
    pub size: ShaderSize,
}

impl ShaderReport {
    /// The report of a shader file that validated.
    pub fn new(path: &str, wgsl: &str, validated: &crate::validate::Validated, abi: &crate::abi::Abi) -> Self {
        Self {
            shader: path.to_string(),
            image: [abi.width, abi.height, abi.samples],
            output: abi.aov.map_or("colour".to_string(), |a| format!("--aov {}", a.name())),
            entry_point: abi.entry_point.clone(),
            workgroup: abi.workgroup,
            table_rows: abi.table.as_ref().map_or(0, |t| t.len() / 4),
            size: ShaderSize::of_module(validated, wgsl, &abi.entry_point),
        }
    }
}

impl std::fmt::Display for ShaderReport {
    fn fmt(&self, out: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let [w, h, n] = self.image;
        writeln!(out, "shader {}: a quadray shader (its ABI, read through naga)", self.shader)?;
        writeln!(out, "image: {w}×{h}, {n} sample(s) per pixel, output {}", self.output)?;
        let [x, y, z] = self.workgroup;
        writeln!(out, "entry point: {} (@workgroup_size({x}, {y}, {z}))", self.entry_point)?;
        match self.table_rows {
            0 => writeln!(out, "table: none")?,
            rows => writeln!(out, "table: QR_TABLE of {rows} rows")?,
        }
        let s = &self.size;
        writeln!(
            out,
            "size: {} lines of WGSL, {} functions, {} naga expressions, {} SPIR-V words; {} inlined expressions, nesting {}",
            s.wgsl_lines, s.functions, s.naga_expressions, s.spirv_words, s.inlined.expressions, s.inlined.nesting
        )
    }
}
