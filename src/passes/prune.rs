//! Prune: the features, light kinds, textures and trace levels the scene
//! uses; everything else stays out of the shader.

use super::PassEntry;
use crate::ir::{self, Features};

pub(super) fn prune(module: &ir::Module, enabled: bool, log: &mut Vec<PassEntry>) -> Features {
    let used = module.features();
    if !enabled {
        return everything(module);
    }
    let mut note = |subject: &str, kept: bool, why: &str| {
        log.push(PassEntry {
            pass: "prune",
            subject: subject.to_string(),
            decision: if kept { "kept".to_string() } else { format!("left out: {why}") },
        });
    };
    let reflective = module.materials.iter().any(|m| m.reflects());
    let no_bounce = if reflective { "max_bounces is 0" } else { "no mirror or dielectric material" };
    note("point lights", used.point_lights, "no point light");
    note("directional lights", used.directional_lights, "no directional light");
    note("shadow rays", used.shadows, "the scene has no lights");
    note("specular term", used.specular, "no lit material has specular > 0");
    note("mirror reflection", used.mirror, if module.max_bounces == 0 { no_bounce } else { "no material has mirror > 0" });
    note("refraction and Fresnel", used.dielectric, if module.max_bounces == 0 && reflective { no_bounce } else { "no dielectric material" });
    note("ior of enclosing dielectrics", used.nested_dielectrics, "fewer than two dielectric objects");
    note("checker texture", used.checker, "no material uses it");
    note("stripes texture", used.stripes, "no material uses it");
    let levels = format!("trace levels 1..={}", module.max_bounces);
    note(&levels, used.trace_levels > 1, no_bounce);
    used
}

/// Every feature, as a generic shader would carry it.
fn everything(module: &ir::Module) -> Features {
    Features {
        point_lights: true,
        directional_lights: true,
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
