//! Prune: the features, light kinds, textures and trace levels the scene
//! uses; everything else stays out of the shader.

use super::PassEntry;
use crate::ir::{self, Material, Surface};

pub(super) fn prune(module: &ir::Module, enabled: bool, log: &mut Vec<PassEntry>) -> Features {
    if !enabled {
        return everything(module);
    }
    let used = used(module);
    for note in notes(module, &used) {
        let decision = match note.left_out {
            None => "kept".to_string(),
            Some(why) => format!("left out: {why}"),
        };
        log.push(PassEntry { pass: "prune", subject: note.feature.to_string(), decision });
    }
    used
}

/// One feature of the shader, and why it was left out if it was.
#[derive(Debug, Clone, PartialEq)]
pub struct FeatureNote {
    /// What the feature is, e.g. "mirror reflection".
    pub feature: &'static str,
    /// None when the shader has it; else the reason it does not.
    pub left_out: Option<String>,
}

/// The table of features and why each is out: the one place that words it,
/// for the prune pass's log and for `inspect`.
pub fn notes(module: &ir::Module, f: &Features) -> Vec<FeatureNote> {
    let reflective = module.materials.iter().any(|m| m.reflects());
    let dielectrics = module.objects.iter().filter(|o| module.materials[o.material].ior.is_some()).count();
    let no_bounce = if reflective { "max_bounces is 0" } else { "no material is a mirror or dielectric" };
    let at_zero = module.max_bounces == 0;
    let entries: [(&'static str, bool, String); 8] = [
        ("shadow rays", f.shadows, "the scene has no lights".into()),
        (
            "specular term",
            f.specular,
            if f.shadows { "no material has specular > 0".into() } else { "no lights".into() },
        ),
        ("mirror reflection", f.mirror, if at_zero { no_bounce.into() } else { "no material has mirror > 0".into() }),
        (
            "refraction and Fresnel",
            f.dielectric,
            if at_zero && dielectrics > 0 { no_bounce.into() } else { "no dielectric material".into() },
        ),
        (
            "ior of enclosing dielectrics",
            f.nested_dielectrics,
            format!("{dielectrics} dielectric object(s): the outside is always ior 1"),
        ),
        ("checker texture", f.checker, "no material uses it".into()),
        ("stripes texture", f.stripes, "no material uses it".into()),
        ("trace levels beyond 0", f.trace_levels > 1, format!("{no_bounce}: no secondary ray is ever spawned")),
    ];
    entries.into_iter().map(|(feature, kept, why)| FeatureNote { feature, left_out: (!kept).then_some(why) }).collect()
}

/// Every feature, as a generic shader would carry it.
fn everything(module: &ir::Module) -> Features {
    Features {
        shadows: true,
        specular: true,
        mirror: module.max_bounces > 0,
        dielectric: module.max_bounces > 0,
        nested_dielectrics: module.max_bounces > 0,
        checker: true,
        stripes: true,
        trace_levels: module.max_bounces + 1,
    }
}

/// What a scene needs from the shader; codegen emits nothing else.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Features {
    /// Some light exists, so shadow rays are traced.
    pub shadows: bool,
    /// Some light exists and some material has specular > 0.
    pub specular: bool,
    /// Some material has mirror > 0 and max_bounces > 0.
    pub mirror: bool,
    /// Some material has an ior and max_bounces > 0.
    pub dielectric: bool,
    /// More than one dielectric object (and max_bounces > 0): the ior
    /// outside a surface depends on position (§6).
    pub nested_dielectrics: bool,
    /// Some material has a checker texture.
    pub checker: bool,
    /// Some material has a stripes texture.
    pub stripes: bool,
    /// Number of trace levels emitted: 1 + max_bounces when rays bounce, else 1.
    pub trace_levels: u32,
}

/// The features the scene's materials and lights use.
pub fn used(module: &ir::Module) -> Features {
    let used = |f: &dyn Fn(&Material) -> bool| module.materials.iter().any(f);
    let lit = !module.lights.is_empty();
    let mirror = used(&|m| m.mirror > 0.0);
    let dielectrics = module.materials.iter().filter(|m| m.ior.is_some()).count();
    let dielectric_objects = module.objects.iter().filter(|o| module.materials[o.material].ior.is_some()).count();
    let bounces = (mirror || dielectrics > 0) && module.max_bounces > 0;
    Features {
        shadows: lit,
        specular: lit && used(&|m| m.specular > 0.0),
        mirror: mirror && module.max_bounces > 0,
        dielectric: dielectrics > 0 && module.max_bounces > 0,
        nested_dielectrics: dielectric_objects > 1 && module.max_bounces > 0,
        checker: used(&|m| matches!(m.surface, Surface::Checker { .. })),
        stripes: used(&|m| matches!(m.surface, Surface::Stripes { .. })),
        trace_levels: if bounces { module.max_bounces + 1 } else { 1 },
    }
}
