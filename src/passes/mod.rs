//! Specialisation passes over the IR. Each is a named function that
//! decides something about the shader and logs what it did; codegen only
//! follows the decisions. Each can be switched off for measurement, and
//! [`PassOptions::none`] gives the unspecialised form: the general routine
//! for every quadric, no bounds, every feature present.

pub mod binding;
mod bounds;
pub mod bvh;
mod classify;
pub mod cost;
mod kernel;
mod numerics;
mod primary;
pub mod principal;
mod prune;
mod routines;
mod shading;
pub mod solid;
mod table;
mod table_layout;
mod view;

pub use crate::limits::{LANES, LOOP_ITERATIONS};
pub use binding::{Binding, Job, ValueKind};
pub use bounds::{Aabb, object_box, world_box};
pub use classify::Form;
pub use kernel::{
    Estimate, FirstPicture, GENERIC_NEAR, Kernel, KernelChoice, KernelForm, SHADOW_PASS_SAVING_S, UNROLLED_BUDGET_S,
    generic_crossing_budget, ray_bound, ray_budget, table_steps,
};
pub use numerics::{FIXED_OFFSET, Frame, Numerics, Offset, Roots, SCALED_OFFSET};
pub use primary::{Component, PrimaryRay, Rays, primary_ray, rays};
pub use principal::Principal;
pub use prune::{FeatureNote, Features, notes as feature_notes, used as features_used};
pub use shading::{CaseColour, Shading, SurfaceCase};
pub use table::{TABLE_MAX_ROWS, TABLE_MIN_MEMBERS, Table, TableChoice, TableGroup, TableKind};
pub use table_layout::{KIND_SHIFT, ROW_MASK, Starts, TABULATED, TableRow, kind_code, table_rows};
pub use view::sees_nothing;

use crate::ir;

/// Which passes run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PassOptions {
    /// Pick the cheapest exact intersection routine per quadric.
    pub classify: bool,
    /// Test a bounding box before the quadrics of bounded objects.
    pub bounds: bool,
    /// Leave out features, light kinds, textures and trace levels the scene does not use.
    pub prune: bool,
    /// The kernel form, or the cost model's choice.
    pub kernel: KernelChoice,
    /// Which repeated shapes share a routine and a table.
    pub table: TableChoice,
    /// What the shader writes: the colour (None) or the primary ray's AOV,
    /// which traces no bounce and casts no shadow pass.
    pub aov: Option<crate::abi::Aov>,
    /// What the render varies: which values are live ([`binding`]).
    pub job: Job,
}

impl Default for PassOptions {
    fn default() -> Self {
        Self {
            classify: true,
            bounds: true,
            prune: true,
            kernel: KernelChoice::Auto,
            table: TableChoice::Auto,
            aov: None,
            job: Job::Still,
        }
    }
}

impl PassOptions {
    /// The unspecialised form.
    pub fn none() -> Self {
        Self {
            classify: false,
            bounds: false,
            prune: false,
            kernel: KernelChoice::Auto,
            table: TableChoice::Never,
            aov: None,
            job: Job::Still,
        }
    }
}

/// What the passes decided.
#[derive(Debug, Clone, PartialEq)]
pub struct Specialization {
    /// Per object, per quadric: the routine that intersects it.
    pub forms: Vec<Vec<Form>>,
    /// Per object: a box containing its interior, in the tracing frame, if tested.
    pub bounds: Vec<Option<Aabb>>,
    /// The features the shader contains.
    pub features: Features,
    /// The kernel's form and the estimates it was chosen by.
    pub kernel: Kernel,
    /// What each pass did, for `inspect`.
    pub log: Vec<PassEntry>,
    /// Per object, per quadric: the principal frame it is traced in, for
    /// General and AxisAligned quadrics where that pays (else None: the
    /// frame-origin form).
    pub principal: Vec<Vec<Option<Principal>>>,
    /// Per object: whether it needs an inside test (nested dielectrics: the
    /// ior outside a dielectric depends on the others containing the point).
    pub inside_tests: Vec<bool>,
    /// The `surface_at` cases and the dielectrics the index outside tests.
    pub shading: Shading,
    /// Quadrics (numbered across the scene) whose hits get a Newton step.
    pub refined: Vec<usize>,
    /// The groups of objects that share a routine, their constants in a
    /// table, and the hierarchy over them; None when no group is tabulated.
    pub table: Option<Table>,
    /// Per object: the tests of its solid (§2.3), for a difference, union
    /// or merge; None for an intersection.
    pub solids: Vec<Option<solid::SolidTests>>,
    /// The primary ray's direction, each component about its zero line.
    pub primary: PrimaryRay,
    /// Where the primary rays start: the eye, the view's plane or the lens.
    pub rays: Rays,
    /// Which values are baked and which are read from `qr_values`.
    pub binding: Binding,
}

/// The span helpers a shader's routines call, by the forms the passes
/// chose (prelude.wgsl emits only these).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SpanHelpers {
    /// span_quadratic: some quadric is neither a plane nor a slab.
    pub quadratic: bool,
    /// span_centred: some quadric is traced in its centred frame.
    pub centred: bool,
    /// span_sphere.
    pub sphere: bool,
    /// span_slab.
    pub slab: bool,
    /// span_general: for General forms, and for table records of the
    /// General kind (any quadratic, with --naive-roots).
    pub general: bool,
    /// hits_box: some object has a literal box.
    pub boxes: bool,
}

impl Specialization {
    /// Whether the index outside a dielectric depends on where it is hit
    /// (§6): nested dielectrics, with their interiors tested.
    pub fn nested_ior(&self) -> bool {
        self.features.nested_dielectrics && !self.shading.nested.is_empty()
    }

    /// Whether shadow rays cross glass (§4.4) in this shader: some
    /// dielectric casts shadows, and the shader shades hits (an id, depth
    /// or normal AOV casts no shadow ray).
    pub fn glass_shadows(&self) -> bool {
        self.features.glass_shadows && self.kernel.shades_hits
    }

    /// The span helpers the routines of this shader call.
    pub fn span_helpers(&self) -> SpanHelpers {
        let forms = || self.forms.iter().flatten();
        let general_records = self.table.iter().flat_map(|t| &t.groups).any(|g| g.kinds.contains(&TableKind::General));
        SpanHelpers {
            quadratic: forms().any(|f| !matches!(f, Form::Plane | Form::Slab { .. })),
            centred: self.principal.iter().flatten().any(Option::is_some),
            sphere: forms().any(|f| matches!(f, Form::Sphere { .. })),
            slab: forms().any(|f| matches!(f, Form::Slab { .. })),
            general: forms().any(|f| matches!(f, Form::General)) || general_records,
            boxes: self.bounds.iter().any(Option::is_some),
        }
    }
}

/// One line of a pass's log.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PassEntry {
    /// The pass's name: `binding`, `classify`, `bounds`, `prune`, `routines`, `shading`, `table`, `kernel` or `primary`.
    pub pass: &'static str,
    /// What it decided about: a quadric, an object or a feature.
    pub subject: String,
    /// The decision, in words.
    pub decision: String,
}

/// Runs the enabled passes; `numerics` are the methods the shader uses,
/// which some decisions depend on.
///
/// A pass that is off still gives its unspecialised decision (the general
/// routine, no box, every feature) and logs nothing.
pub fn run(module: &ir::Module, options: PassOptions, numerics: Numerics) -> Specialization {
    let mut log = Vec::new();
    let binding = binding::decide(options.job, &mut log);
    let forms = classify::classify(module, options.classify, &mut log);
    let bounds = bounds::bound(module, options.bounds, &mut log);
    let solids = solid::decide(module, &mut log);
    let features = prune::prune(module, options.prune, &mut log);
    let routines = routines::decide(module, &forms, &features, options.classify, &numerics, &mut log);
    let shading = shading::decide(module, &routines.inside_tests, features.glass_shadows, &mut log);
    let table = table::decide(
        module,
        &forms,
        &routines.principal,
        &routines.inside_tests,
        &routines.refined,
        options.table,
        &mut log,
    );
    let kernel = kernel::decide(
        module,
        &forms,
        &routines.principal,
        &bounds,
        table.as_ref(),
        &shading,
        &features,
        options.kernel,
        options.aov,
        &mut log,
    );
    let primary = primary::primary_ray(module);
    let rays = primary::rays(module, options.aov);
    primary::log_rays(rays, module, &mut log);
    if rays == Rays::Pinhole {
        primary::log(&primary, &mut log);
    }
    Specialization {
        forms,
        bounds,
        features,
        kernel,
        log,
        principal: routines.principal,
        inside_tests: routines.inside_tests,
        shading,
        refined: routines.refined,
        table,
        solids,
        primary,
        rays,
        binding,
    }
}
