//! Kernel: the shape of the trace, chosen from an estimate of what the
//! driver compiles.
//!
//! Drivers inline every call (Mesa's NIR always does), so the size a driver
//! compiles is the size after inlining. The unrolled form emits one
//! function per depth, each with its own nearest-hit search and shadow
//! test: its size is levels × one level. The looped form walks the ray
//! tree in one loop over a ray stack sized from the scene: one call site of
//! each, whatever max_bounces is. Everything else (literals, routines,
//! features) is specialised the same way in both.
//!
//! The estimate counts naga expressions after inlining, per routine form,
//! and turns it into pipeline seconds by the curve fitted to lavapipe's
//! cold pipeline creation ([`super::cost`]; docs/performance.md, "The
//! compile-cost model"). The unrolled form is
//! kept while its estimated compile fits [`UNROLLED_BUDGET_S`] and its ray
//! trees are sure to stay within [`ray_budget`].

use super::cost::{
    COMPILED_FIXED_S, DIELECTRIC, GENERIC_PIPELINE_S, GLASS_CROSSING, LOOP_OVERHEAD, SHADE_BASE, SHADE_PER_CASE,
    SHADE_PER_LIGHT, Shape, TABLE_RECORD, TABLE_WALK, generic_iterations, generic_picture_seconds, object_size,
    outside_ior_size, pipeline_seconds,
};
use super::shading::Shading;
use super::table::Table;
use super::{Aabb, Form, PassEntry, Principal};
use crate::ir;
use crate::limits::{LANES, LOOP_ITERATIONS, UNROLLED_NESTING};
use crate::terms::Term;

/// Which kernel form to emit (`--kernel`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum KernelChoice {
    /// The cost model decides.
    #[default]
    Auto,
    /// One function per depth, whatever it costs to compile (refused where
    /// a pixel may pass [`ray_budget`]).
    Unrolled,
    /// One loop over a ray stack.
    Looped,
}

/// The form emitted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum KernelForm {
    /// `trace_0` .. `trace_{levels-1}`, each with its own search and shadow test.
    Unrolled,
    /// One `trace` loop with `stack` pending-ray slots.
    Looped,
}

impl KernelForm {
    /// Its name, as `--kernel` spells it.
    pub fn name(self) -> &'static str {
        match self {
            KernelForm::Unrolled => "unrolled",
            KernelForm::Looped => "looped",
        }
    }
}

/// What the model predicts for one form.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Estimate {
    /// naga expressions after inlining every call into the entry point.
    pub size: usize,
    /// Deepest nesting of loops and ifs after inlining.
    pub nesting: u32,
    /// Predicted cold pipeline creation on lavapipe, seconds.
    pub pipeline_s: f64,
}

/// The kernel decision.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Kernel {
    /// The form emitted.
    pub form: KernelForm,
    /// What was asked for.
    pub choice: KernelChoice,
    /// Trace levels: 1 + max_bounces when rays bounce, else 1.
    pub levels: u32,
    /// Pending-ray slots of the looped form: 0 for a chain (no dielectric:
    /// every ray has at most one child), max_bounces for a tree.
    pub stack: u32,
    /// The unrolled form's estimate.
    pub unrolled: Estimate,
    /// The looped form's estimate.
    pub looped: Estimate,
    /// [`ray_bound`] times the samples: at most this many rays per pixel.
    pub rays: f64,
    /// [`ray_budget`]: the looped form stops a pixel past this many rays
    /// (a shadow ray's crossing of glass counting as one).
    pub ray_budget: u32,
    /// [`ray_budget`] with the unrolled form's crossing loops counted: the
    /// most rays its trees may need, since it cannot report a cut.
    pub unrolled_ray_budget: u32,
    /// With shadows through glass (§4.4), the most crossings one shadow ray
    /// can make ([`ir::Module::glass_crossings`]), the bound of its loop;
    /// 0 without.
    pub crossings: u32,
    /// Why this form, in words.
    pub reason: String,
    /// Looped form: shadow rays are passes of the trace loop, through the
    /// path rays' search, instead of a shadow test with a call site of its
    /// own. Saves inlining the casters' routines twice, and costs frame
    /// time (a pass runs both kinds' code), so it is chosen only where the
    /// compile saved passes [`SHADOW_PASS_SAVING_S`].
    pub shadow_passes: bool,
    /// With a table: the nodes and records one invocation's walks of the
    /// hierarchy may visit, all rays together (see [`table_steps`]); 0
    /// without one.
    pub table_steps: u32,
    /// The first picture, this shader's against the generic one's.
    pub first_picture: FirstPicture,
    /// The emitted shader casts shadow rays as passes of its loop: the
    /// looped colour kernel with [`Kernel::shadow_passes`] (an AOV traces
    /// no loop).
    pub casts: bool,
    /// The shader may run out of loop budget and marks the pixel cut
    /// (alpha 0): a looped colour kernel counts its rays, a walk of the
    /// table its steps.
    pub marks_cuts: bool,
    /// The shader shades hits (`surface_hit`): some object exists, and the
    /// output is the colour or the shadow AOV, whose hits need a facing
    /// normal; id, depth and normal read the hit alone.
    pub shades_hits: bool,
    /// The looped colour kernel's RAY_BUDGET: [`Kernel::ray_budget`], in
    /// passes of the loop when it casts (a ray and one pass per light), in
    /// loop iterations where it counts them ([`Kernel::ray_cost`]).
    pub loop_budget: u32,
    /// Where the looped colour kernel counts loop iterations instead of
    /// rays (shadow rays crossing glass in a test of their own, each
    /// crossing one iteration): what a ray costs.
    pub ray_cost: Option<u32>,
    /// The colour shader refines adaptively (§3.1) past this threshold:
    /// one entry for both passes, keying each primary ray's tree.
    pub adaptive: Option<f64>,
    /// The adaptive first pass also writes each pixel's flat picture,
    /// which the colour test reads ([`ir::Module::tests_flat_colour`]).
    pub flat: bool,
}

/// Time to the first picture, predicted: the compiled shader with its
/// pipeline cold (every edit is a new shader) against the generic one,
/// whose one pipeline serves every scene and so is cached
/// ([`super::cost::generic_picture_seconds`]). The compiled frame is left
/// out (a twentieth to a fifth of the generic's growing part where
/// measured), so the generic shader is taken only where the compiled
/// shader's pipeline alone is predicted slower than the generic's whole
/// picture with its pipeline cold too ([`super::cost::GENERIC_PIPELINE_S`]:
/// whether a user's cache holds it is not known), and where it can render
/// the scene right.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FirstPicture {
    /// The compiled shader's, seconds, before its frame: its pipeline, cold.
    pub compiled_s: f64,
    /// The generic shader's, seconds, its pipeline cached.
    pub generic_s: f64,
    /// The generic shader's loop iterations for one pixel, at most
    /// ([`super::cost::generic_iterations`]).
    pub generic_iterations: f64,
    /// Render with the generic shader: predicted faster, within lavapipe's
    /// loop limit, and no kernel form asked for.
    pub generic: bool,
}

impl Kernel {
    /// The estimate of the form emitted.
    pub fn emitted(&self) -> Estimate {
        match self.form {
            KernelForm::Unrolled => self.unrolled,
            KernelForm::Looped => self.looped,
        }
    }

    /// Why the chosen form cannot render the scene right, if it cannot: a
    /// tree that may pass the ray budget in the unrolled form, which has no
    /// way to report it.
    pub fn refusal(&self) -> Option<String> {
        if self.form != KernelForm::Unrolled || self.levels == 1 {
            return None;
        }
        if self.rays > f64::from(self.unrolled_ray_budget) {
            return Some(format!(
                "a pixel of this scene may need more than {} rays (min_weight too small for max_bounces), more \
                 than lavapipe runs in one invocation's loops; the unrolled kernel cannot report such a cut: raise \
                 min_weight or use --kernel looped",
                self.unrolled_ray_budget
            ));
        }
        None
    }
}

/// The unrolled form is chosen while its estimated cold pipeline creation
/// stays under this. Set from measurement: below it the unrolled form's
/// compile is short next to process start-up. On lavapipe the looped form
/// measured no slower per frame anywhere (docs/performance.md); the budget
/// keeps the unrolled form, the design asked for, where it costs little.
pub const UNROLLED_BUDGET_S: f64 = 0.2;

/// The looped form casts shadow rays as passes of its loop when that saves
/// at least this much estimated compile. Measured both ways (cold pipeline,
/// 640×480 frame): spheres_30 0.61 → 0.30 s and 40–51 → 29–33 ms, a gain on
/// both counts; showcase 0.24 → 0.20 s but 42 → 52 ms, glass 0.21 → 0.19 s
/// but 50 → 94 ms, where the frame loses more than the compile gains.
/// The compile curve's square term puts showcase's saving at 0.14 s and
/// mirrors' at 0.12 s, so the line sits above them; the scenes of 100 to
/// 1000 distinct objects save 0.15–0.21 s, and mixed_400's frame measured
/// the same both ways (527 and 540 ms, 5 rounds).
pub const SHADOW_PASS_SAVING_S: f64 = 0.15;

/// Rays one invocation (one pixel, every sample) may trace within its share
/// of [`LOOP_ITERATIONS`]: each ray runs one iteration of the trace loop,
/// one of the light loop per light and, where textures are filtered, up to
/// MAX_TEXTURE_TAPS of a texture's tap loop; the sample loop runs once per
/// sample. Without a table the rays have every iteration; with one, a
/// quarter, the walks of the hierarchy the rest ([`table_steps`]).
/// Through glass (§4.4) a shadow test runs `crossing_iterations` more per
/// light: its crossing loop's, the crossings and the search that ends it
/// (the unrolled form's bound), or only that last search where each
/// crossing counts as a ray at run time (the looped form); 0 without.
pub fn ray_budget(module: &ir::Module, table: bool, crossing_iterations: u32) -> u32 {
    (loop_share(module, table) / ray_iterations(module, crossing_iterations)).max(1)
}

/// The loop iterations one ray runs at most, its crossings of glass apart:
/// see [`ray_budget`].
fn ray_iterations(module: &ir::Module, crossing_iterations: u32) -> u32 {
    let per_light = 1 + crossing_iterations;
    1 + module.lights.len() as u32 * per_light + tap_iterations(module)
}

/// The loop iterations an invocation's rays share: [`LOOP_ITERATIONS`]
/// (a quarter with a table) less the sample loop's.
fn loop_share(module: &ir::Module, table: bool) -> u32 {
    let share = if table { LOOP_ITERATIONS / 4 } else { LOOP_ITERATIONS };
    share.saturating_sub(super::cost::sample_loop_iterations(module.image.samples))
}

/// The most iterations a hit's texture runs in its tap loop (§5.1).
fn tap_iterations(module: &ir::Module) -> u32 {
    if module.filters_textures() { ir::MAX_TEXTURE_TAPS } else { 0 }
}

/// Steps (a node or a record visited) the walks of the hierarchy of one
/// invocation may take, all rays together: three quarters of
/// [`LOOP_ITERATIONS`], shared by the lanes of a vector. A walk visits each
/// node and each record at most once, so a ray never needs more steps than
/// the nodes and objects together; past
/// the budget the pixel is marked cut, like a ray tree past [`ray_budget`].
pub fn table_steps() -> u32 {
    (LOOP_ITERATIONS - LOOP_ITERATIONS / 4) / LANES
}

/// An upper bound on the rays one primary ray traces: level d holds at most
/// 2^d rays, and at most (growth^d) / min_weight of them, with growth the
/// largest total child weight one hit can give (mirror, plus 1 for the
/// Fresnel pair of a dielectric, or 1 for a metal, whose Schlick weight is
/// at most 1 in each channel), since every traced child weighs at least
/// min_weight in its largest channel (absorption only lowers weights).
pub fn ray_bound(module: &ir::Module, features: &super::Features) -> f64 {
    let growth = module
        .materials
        .iter()
        .map(|m| {
            let fresnel = m.terms.ior.is_some() && features.has(Term::Dielectric);
            let metal = m.terms.uses(Term::Metal) && features.has(Term::Metal);
            m.terms.mirror.max(0.0) + if fresnel || metal { 1.0 } else { 0.0 }
        })
        .fold(0.0f64, f64::max);
    let depth = features.trace_levels.saturating_sub(1);
    let branches = features.has(Term::Dielectric);
    let mut total = 1.0;
    for d in 1..=depth {
        let by_count = if branches { 2f64.powi(d as i32) } else { 1.0 };
        let by_weight = if module.min_weight > 0.0 { growth.powi(d as i32) / module.min_weight } else { f64::INFINITY };
        total += by_count.min(by_weight);
    }
    total
}

pub(super) fn decide(
    module: &ir::Module,
    forms: &[Vec<Form>],
    principal: &[Vec<Option<Principal>>],
    bounds: &[Option<Aabb>],
    table: Option<&Table>,
    shading: &Shading,
    features: &super::Features,
    choice: KernelChoice,
    aov: Option<crate::abi::Aov>,
    log: &mut Vec<PassEntry>,
) -> Kernel {
    let routine = |oi: usize| object_size(&forms[oi], &principal[oi], bounds[oi].is_some());
    // A tabulated object costs nothing of its own: its group's routine and
    // the walk of the hierarchy are counted once, at the first member.
    let walk = |oi: usize| -> usize {
        let Some(table) = table else { return 0 };
        let firsts = table.groups.iter().filter(|g| g.members.first() == Some(&oi));
        let groups: usize = firsts.map(|g| routine(g.members[0]) + TABLE_RECORD).sum();
        groups + if table.groups[0].members[0] == oi { TABLE_WALK } else { 0 }
    };
    let object_size = |oi: usize| -> usize {
        match table {
            Some(t) if t.holds(oi) => walk(oi),
            _ => routine(oi),
        }
    };
    let search: usize = (0..module.objects.len()).map(object_size).sum();
    let shadow: usize = if features.shadows {
        (0..module.objects.len()).filter(|&oi| module.objects[oi].shadows).map(object_size).sum()
    } else {
        0
    };
    let cases = shading.cases.len().max(1);
    let mut level = search + shadow + SHADE_BASE + SHADE_PER_LIGHT * module.lights.len() + SHADE_PER_CASE * cases;
    let outside = || outside_ior_size(shading.nested.iter().map(|&oi| module.objects[oi].quadrics.len()));
    if features.has(Term::Dielectric) {
        level += DIELECTRIC + outside();
    }
    if features.glass_shadows {
        level += GLASS_CROSSING + outside();
    }
    let levels = features.trace_levels.max(1);
    let stack = if features.has(Term::Dielectric) { module.max_bounces } else { 0 };
    let seconds = |size: usize| pipeline_seconds(size, Shape { table: table.is_some(), stack: false });
    let looped_seconds = |size: usize| pipeline_seconds(size, Shape { table: table.is_some(), stack: stack > 0 });
    // Each unrolled level nests its child inside a loop and an if (a
    // dielectric's two branches) or one if (a mirror); the search and the
    // shading add a few levels of their own.
    // The walk of a table nests its loop and the leaf's tests 3 deeper.
    let per_level = if features.has(Term::Dielectric) { 2 } else { 1 };
    let walk_nesting = if table.is_some() { 3 } else { 0 };
    let unrolled_size = level * levels as usize;
    let unrolled = Estimate {
        size: unrolled_size,
        nesting: 4 + per_level * (levels - 1) + walk_nesting,
        pipeline_s: seconds(unrolled_size),
    };
    // Shadow rays as passes of the loop go through the path rays' search,
    // so the casters' routines are not inlined a second time.
    let shadow_saving_s = seconds(level) - seconds(level - shadow);
    let shadow_passes = features.shadows && shadow_saving_s >= SHADOW_PASS_SAVING_S;
    let looped_size = if shadow_passes { level - shadow } else { level } + LOOP_OVERHEAD;
    let looped = Estimate { size: looped_size, nesting: 6 + walk_nesting, pipeline_s: looped_seconds(looped_size) };
    let rays = ray_bound(module, features) * f64::from(module.image.samples);
    let crossings = if features.glass_shadows { module.glass_crossings() } else { 0 };
    let glass = u32::from(features.glass_shadows);
    let budget = ray_budget(module, table.is_some(), glass);
    let unrolled_budget = ray_budget(module, table.is_some(), glass * (crossings + 1));
    let over_budget = rays > f64::from(unrolled_budget);

    let (form, reason) = match choice {
        KernelChoice::Unrolled => (KernelForm::Unrolled, "asked for (--kernel unrolled)".to_string()),
        KernelChoice::Looped => (KernelForm::Looped, "asked for (--kernel looped)".to_string()),
        KernelChoice::Auto if levels == 1 => {
            (KernelForm::Unrolled, "one trace level: both forms are the same size".to_string())
        }
        KernelChoice::Auto if unrolled.nesting > UNROLLED_NESTING => (
            KernelForm::Looped,
            format!(
                "the unrolled form nests about {} levels, past the {UNROLLED_NESTING} kept clear of lavapipe's 80",
                unrolled.nesting
            ),
        ),
        KernelChoice::Auto if over_budget => (
            KernelForm::Looped,
            format!("a pixel may need more than {unrolled_budget} rays, a cut only the looped form can report"),
        ),
        KernelChoice::Auto if unrolled.pipeline_s <= UNROLLED_BUDGET_S => (
            KernelForm::Unrolled,
            format!(
                "unrolled compile estimated at {:.2} s, within the {UNROLLED_BUDGET_S} s budget",
                unrolled.pipeline_s
            ),
        ),
        KernelChoice::Auto => (
            KernelForm::Looped,
            format!(
                "unrolled compile estimated at {:.2} s, over the {UNROLLED_BUDGET_S} s budget (looped: {:.2} s)",
                unrolled.pipeline_s, looped.pipeline_s
            ),
        ),
    };
    log.push(PassEntry {
        pass: "kernel",
        subject: format!("{levels} trace level{}", if levels == 1 { "" } else { "s" }),
        decision: format!("{}: {reason}", form.name()),
    });
    if form == KernelForm::Looped && features.shadows {
        let saving = shadow_saving_s;
        log.push(PassEntry {
            pass: "kernel",
            subject: "shadow rays".into(),
            decision: if shadow_passes {
                format!("passes of the trace loop, through its one search: saves about {saving:.2} s of compile")
            } else {
                format!(
                    "a shadow test of their own: the loop would save only {saving:.2} s of compile and slow the frame"
                )
            },
        });
    }
    let table_steps = if table.is_some() { table_steps() } else { 0 };
    let emitted_s = match form {
        KernelForm::Unrolled => unrolled.pipeline_s,
        KernelForm::Looped => looped.pipeline_s,
    };
    let first_picture = first_picture(module, features, rays, emitted_s, choice, log);
    let looped_colour = form == KernelForm::Looped && aov.is_none();
    let casts = looped_colour && shadow_passes;
    // Through glass the looped form's shadow tests count iterations, not
    // rays: a ray its [`ray_iterations`], a crossing one.
    let counts_iterations = looped_colour && !casts && features.glass_shadows;
    let ray_cost = counts_iterations.then(|| ray_iterations(module, 1));
    let loop_budget = if casts {
        budget.saturating_mul(1 + module.lights.len() as u32)
    } else if counts_iterations {
        loop_share(module, table.is_some())
    } else {
        budget
    };
    Kernel {
        form,
        choice,
        levels,
        stack,
        unrolled,
        looped,
        rays,
        ray_budget: budget,
        unrolled_ray_budget: unrolled_budget,
        crossings,
        reason,
        shadow_passes,
        table_steps,
        first_picture,
        casts,
        marks_cuts: looped_colour || table_steps > 0,
        shades_hits: !module.objects.is_empty() && aov.is_none_or(|a| a == crate::abi::Aov::Shadow),
        loop_budget,
        ray_cost,
        adaptive: module.image.adaptive.filter(|_| aov.is_none()),
        flat: module.tests_flat_colour() && aov.is_none(),
    }
}

/// The crossings of glass casters (§4.4) the generic shader's shadow rays
/// may make in one invocation, all together: what lavapipe's loop limit
/// leaves once the rest of a pixel's iterations are counted at their most
/// ([`generic_iterations`] without crossings), and at least half the limit
/// (that count is a bound far above what trees run, and a scene past it
/// is the generic shader's only when asked for), over a crossing's own
/// iterations (a search of every object, an outside-index search as long,
/// one of its loop's). Past it the generic shader marks the pixel cut.
/// `rays` is [`ray_bound`] times the samples.
pub fn generic_crossing_budget(module: &ir::Module, rays: f64) -> u32 {
    let per_pass = super::cost::generic_pass_iterations(&module.objects);
    let rest =
        generic_iterations(&module.objects, module.lights.len(), 0, tap_iterations(module), rays, module.image.samples);
    let left = (f64::from(LOOP_ITERATIONS) - rest).max(f64::from(LOOP_ITERATIONS / 2));
    (left / (2 * per_pass + 1) as f64) as u32
}

/// The generic shader is taken only for scenes within this distance of the
/// world origin and, in the tracing frame, of the eye: it traces every
/// quadric in the general form, checked against the compiled shader on the
/// catalogue (tests/generic.rs), whose scenes lie within it, and not on the
/// far scenes of the stress suite.
pub const GENERIC_NEAR: f64 = 100.0;

fn first_picture(
    module: &ir::Module,
    features: &super::Features,
    rays: f64,
    pipeline_s: f64,
    choice: KernelChoice,
    log: &mut Vec<PassEntry>,
) -> FirstPicture {
    let counts: Vec<usize> = module.objects.iter().map(|o| o.quadrics.len()).collect();
    let lights = if features.shadows { module.lights.len() } else { 0 };
    let pixel_samples =
        u64::from(module.image.width) * u64::from(module.image.height) * u64::from(module.image.samples);
    let samples = f64::from(module.image.samples);
    let generic_s = generic_picture_seconds(pixel_samples, lights, counts.iter().sum(), rays / samples);
    let compiled_s = COMPILED_FIXED_S + pipeline_s;
    // Through glass the generic shader counts its crossings and marks a
    // pixel past its budget cut: it is taken where two crossings (one glass
    // object) per shadow ray stay within lavapipe's limit.
    let taps = tap_iterations(module);
    let crossings = if features.glass_shadows { 2 } else { 0 };
    let generic_iterations = generic_iterations(&module.objects, lights, crossings, taps, rays, module.image.samples);
    let within = generic_iterations <= f64::from(LOOP_ITERATIONS);
    let inside = |b: Aabb| b.min.iter().chain(&b.max).all(|x| x.abs() <= GENERIC_NEAR);
    let near = module.origin.length() <= GENERIC_NEAR
        && module.objects.iter().all(|o| super::bounds::object_box(o).is_none_or(inside));
    let faster = generic_s + GENERIC_PIPELINE_S < compiled_s;
    // The cost model does not time the generic shader's two adaptive
    // passes: an adaptive image is this shader's unless `--generic` asks.
    let adaptive = module.image.adaptive.is_some();
    let generic = choice == KernelChoice::Auto && faster && within && near && !adaptive;
    log.push(PassEntry {
        pass: "kernel",
        subject: "first picture".into(),
        decision: format!(
            "{}: predicted {compiled_s:.2} s and a frame compiled (pipeline cold), {generic_s:.2} s generic (pipeline cached; {GENERIC_PIPELINE_S} s more cold){}",
            if generic { "the generic shader" } else { "this shader" },
            match (faster, within, near) {
                (true, false, _) => format!(
                    "; the generic shader could run {generic_iterations:.0} loop iterations a pixel, past lavapipe's {LOOP_ITERATIONS}"
                ),
                (true, _, false) => format!(
                    "; the generic shader is checked only on scenes within {GENERIC_NEAR} of the origin and the eye"
                ),
                (true, true, true) if adaptive => {
                    "; the cost model does not time the generic shader's adaptive passes".to_string()
                }
                (true, true, true) if !generic => "; a kernel form was asked for".to_string(),
                _ => String::new(),
            }
        ),
    });
    FirstPicture { compiled_s, generic_s, generic_iterations, generic }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn compiled(scene: &str, bounces: u32, min_weight: f64) -> (ir::Module, crate::passes::Specialization) {
        let mut scene = crate::scene::parse(scene, "test.ron").unwrap();
        scene.max_bounces = bounces;
        scene.min_weight = min_weight;
        let module = crate::lower::lower(&scene).unwrap();
        let spec = crate::passes::run(&module, Default::default(), Default::default());
        (module, spec)
    }

    const MIRROR: &str = r#"Scene(camera: (eye: (0.0, 0.0, 5.0), look_at: (0.0, 0.0, 0.0)),
        lights: [Point(position: (0.0, 5.0, 5.0), color: (1.0, 1.0, 1.0))],
        materials: { "m": (mirror: 0.9) },
        objects: [(name: "a", material: "m", shape: [Sphere(center: (0.0, 0.0, 0.0), radius: 1.0)])])"#;
    const GLASS: &str = r#"Scene(camera: (eye: (0.0, 0.0, 5.0), look_at: (0.0, 0.0, 0.0)), image: (samples: 1),
        materials: { "g": (ior: Some(1.5)) },
        objects: [(name: "a", material: "g", shape: [Sphere(center: (0.0, 0.0, 0.0), radius: 1.0)])])"#;

    #[test]
    fn a_chain_needs_no_pending_slot_and_a_tree_one_per_depth() {
        assert_eq!(compiled(MIRROR, 5, 0.0).1.kernel.stack, 0);
        assert_eq!(compiled(GLASS, 5, 0.0).1.kernel.stack, 5);
        assert_eq!(compiled(GLASS, 5, 0.0).1.kernel.levels, 6);
    }

    #[test]
    fn the_ray_bound_counts_by_branching_and_by_weight() {
        // A chain: one ray per depth, primary included.
        let (m, s) = compiled(MIRROR, 5, 1.0 / 1024.0);
        assert_eq!(ray_bound(&m, &s.features), 6.0);
        // The whole tree of glass to depth 3: 1 + 2 + 4 + 8.
        let (m, s) = compiled(GLASS, 3, 0.0);
        assert_eq!(ray_bound(&m, &s.features), 15.0);
        // Depth 32 at 1/1024: 2^d up to d = 9 (1022 in all), then 1024 for each of 23 depths.
        let (m, s) = compiled(GLASS, 32, 1.0 / 1024.0);
        assert_eq!(ray_bound(&m, &s.features), 1.0 + 1022.0 + 23.0 * 1024.0);
    }

    #[test]
    fn auto_unrolls_small_kernels_and_loops_large_or_unbounded_ones() {
        let form = |scene, bounces, w| compiled(scene, bounces, w).1.kernel.form;
        assert_eq!(form(MIRROR, 0, 1.0 / 1024.0), KernelForm::Unrolled, "one level");
        assert_eq!(form(MIRROR, 1, 1.0 / 1024.0), KernelForm::Unrolled, "two small levels");
        assert_eq!(form(MIRROR, 32, 1.0 / 1024.0), KernelForm::Looped, "33 levels");
        // Depth 22 with the whole tree: 2^23 − 1 rays may be needed.
        assert_eq!(form(GLASS, 22, 0.0), KernelForm::Looped);
        let (_, s) = compiled(GLASS, 22, 0.0);
        assert!(s.kernel.refusal().is_none(), "the looped form reports a cut itself");
    }

    #[test]
    fn unrolled_is_refused_where_a_tree_may_pass_the_budget() {
        let mut scene = crate::scene::parse(GLASS, "test.ron").unwrap();
        scene.max_bounces = 22;
        scene.min_weight = 0.0;
        let module = crate::lower::lower(&scene).unwrap();
        let options = crate::passes::PassOptions { kernel: KernelChoice::Unrolled, ..Default::default() };
        let spec = crate::passes::run(&module, options, Default::default());
        assert!(
            spec.kernel.refusal().unwrap().contains("more than 65000 rays"),
            "no light: one iteration per ray, none for one sample"
        );
        scene.min_weight = 1.0 / 1024.0;
        let spec = crate::passes::run(&crate::lower::lower(&scene).unwrap(), options, Default::default());
        assert_eq!(spec.kernel.refusal(), None);
    }
}

#[cfg(test)]
mod first_picture_tests {
    use super::*;

    /// `n` glass spheres in rows of 20, nested dielectrics none of which
    /// the table can take, seen from `eye`, at 640×480, one bounce, no light.
    fn glass_row(n: usize, eye: f64) -> ir::Module {
        let objects: Vec<String> = (0..n)
            .map(|i| {
                let (x, y) = (eye + (i % 20) as f64 * 1.5 - 15.0, (i / 20) as f64 * 1.5 - 7.5);
                format!(r#"(name: "g{i}", material: "g", shape: [Sphere(center: ({x}, {y}, -20.0), radius: 0.5)])"#)
            })
            .collect();
        let source = format!(
            r#"Scene(camera: (eye: ({eye}, 0.0, 5.0), look_at: ({eye}, 0.0, 0.0)), max_bounces: 1,
            image: (samples: 1, width: 640, height: 480), materials: {{ "g": (ior: Some(1.5)) }}, objects: [{}])"#,
            objects.join(", ")
        );
        crate::lower::lower(&crate::scene::parse(&source, "t.ron").unwrap()).unwrap()
    }

    fn first(module: &ir::Module, kernel: KernelChoice) -> FirstPicture {
        let options = crate::passes::PassOptions { kernel, ..Default::default() };
        crate::passes::run(&module.centred_on_eye(), options, Default::default()).kernel.first_picture
    }

    #[test]
    fn the_generic_shader_is_taken_where_the_compile_alone_is_predicted_slower() {
        // Two glass spheres: a small shader, compiled.
        assert!(!first(&glass_row(2, 0.0), KernelChoice::Auto).generic);
        // 200: every ray of the generic shader tests 200 spheres (about 2 s
        // by the fit), the compiled shader inlines 200 routines and the
        // outside index of each (about 26,000 expressions, 10 s cold).
        let many = first(&glass_row(200, 0.0), KernelChoice::Auto);
        assert!(many.generic, "{many:?}");
        assert!(many.compiled_s > 2.0 * many.generic_s, "{many:?}");
        // Not where a form is asked for, nor far from the origin, where the
        // generic shader's general routines are unchecked.
        assert!(!first(&glass_row(200, 0.0), KernelChoice::Looped).generic);
        assert!(!first(&glass_row(200, 1.0e4), KernelChoice::Auto).generic);
    }
}

#[cfg(test)]
mod budget_tests {
    #[test]
    fn the_budget_shares_lavapipes_iterations_between_rays_lights_and_samples() {
        let textured = |lights: &str, samples: u32, material: &str| {
            let source = format!(
                r#"Scene(camera: (eye: (0.0, 0.0, 5.0), look_at: (0.0, 0.0, 0.0)), image: (samples: {samples}),
                lights: [{lights}], materials: {{ "m": ({material}) }},
                objects: [(name: "a", material: "m", shape: [Sphere(center: (0.0, 0.0, 0.0), radius: 1.0)])])"#
            );
            crate::lower::lower(&crate::scene::parse(&source, "t.ron").unwrap()).unwrap()
        };
        let scene = |lights: &str, samples: u32| textured(lights, samples, "");
        let light = "Point(position: (0.0, 5.0, 0.0), color: (1.0, 1.0, 1.0))";
        // One sample: no sample loop; no light: one iteration per ray.
        assert_eq!(super::ray_budget(&scene("", 1), false, 0), 65_000);
        // Two lights: three iterations per ray. 16 samples: 16 for the loop.
        assert_eq!(super::ray_budget(&scene(&format!("{light}, {light}"), 16), false, 0), (65_000 - 16) / 3);
        // Any count: 7 samples, 7 iterations.
        assert_eq!(super::ray_budget(&scene("", 7), false, 0), 65_000 - 7);
        // A filtered texture: up to 8 tap iterations a hit, besides its ray
        // and its light.
        let checker = "texture: Checker(a: (1.0, 1.0, 1.0), b: (0.0, 0.0, 0.0), size: 1.0)";
        assert_eq!(super::ray_budget(&textured(light, 1, checker), false, 0), 65_000 / 10);
    }
}
