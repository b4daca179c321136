//! Prune: the features, light kinds, textures and trace levels the scene
//! uses; everything else stays out of the shader.

use super::PassEntry;
use crate::ir::{self, Material, Surface};
use crate::terms::{Needs, Term};
use std::collections::BTreeSet;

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
/// for the prune pass's log and for `inspect`. The material terms' rows
/// come from the one list ([`crate::terms`]); a term that is always in the
/// shader has none.
pub fn notes(module: &ir::Module, f: &Features) -> Vec<FeatureNote> {
    let reflective = module.materials.iter().any(|m| m.reflects());
    let dielectrics = module.objects.iter().filter(|o| module.materials[o.material].terms.ior.is_some()).count();
    let no_bounce = if reflective { "max_bounces is 0" } else { "no material is a mirror or dielectric" };
    let mut entries: Vec<(&'static str, bool, String)> =
        vec![("shadow rays", f.shadows, "the scene has no lights".into())];
    entries.push((
        "shadows through dielectrics",
        f.glass_shadows,
        if f.shadows { "no dielectric casts shadows" } else { "no lights" }.into(),
    ));
    for &term in Term::ALL {
        let unmet = match term.needs() {
            Needs::Always => continue,
            Needs::Use => None,
            Needs::Lights => (!f.shadows).then_some("no lights"),
            Needs::Bounces => (module.max_bounces == 0).then_some(no_bounce),
        };
        entries.push((term.feature(), f.has(term), unmet.unwrap_or(term.absent()).to_string()));
    }
    entries.extend([
        (
            "ior of enclosing dielectrics",
            f.nested_dielectrics,
            format!("{dielectrics} dielectric object(s): the outside is always ior 1"),
        ),
        ("checker texture", f.checker, "no material uses it".into()),
        ("stripes texture", f.stripes, "no material uses it".into()),
        (
            "texture filtering (ray cones)",
            f.filtered_textures,
            if f.checker || f.stripes { "image.texture_filter is Point" } else { "no material has a texture" }.into(),
        ),
        ("trace levels beyond 0", f.trace_levels > 1, format!("{no_bounce}: no secondary ray is ever spawned")),
    ]);
    entries.into_iter().map(|(feature, kept, why)| FeatureNote { feature, left_out: (!kept).then_some(why) }).collect()
}

/// Whether some light is a spot: the light kinds are the scene's with or
/// without the passes.
fn has_spots(module: &ir::Module) -> bool {
    module.lights.iter().any(|l| matches!(l, ir::Light::Spot { .. }))
}

/// Whether some light is a cell of an area light, aimed at by each
/// sample's jitter (§4.5).
fn has_cells(module: &ir::Module) -> bool {
    module.lights.iter().any(|l| matches!(l, ir::Light::Cell { .. }))
}

/// Every feature, as a generic shader would carry it.
fn everything(module: &ir::Module) -> Features {
    let bounces = module.max_bounces > 0;
    let terms = (Term::ALL.iter()).filter(|t| t.needs() != Needs::Bounces || bounces).copied().collect();
    Features {
        shadows: true,
        glass_shadows: true,
        terms,
        nested_dielectrics: true,
        checker: true,
        stripes: true,
        filtered_textures: module.image.texture_filter == ir::TextureFilter::Box,
        spots: has_spots(module),
        area_lights: has_cells(module),
        trace_levels: module.max_bounces + 1,
    }
}

/// What a scene needs from the shader; codegen emits nothing else.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Features {
    /// Some light exists, so shadow rays are traced.
    pub shadows: bool,
    /// Some shadow caster is a dielectric: shadow rays find their crossings
    /// nearest first and dim the light through glass (§4.4), instead of
    /// stopping at any caster.
    pub glass_shadows: bool,
    /// The material terms the shader has: those some material uses whose
    /// needs the scene meets (a light, bounces), and those always there.
    pub terms: BTreeSet<Term>,
    /// More than one dielectric object (and max_bounces > 0, or shadows
    /// through glass): the ior outside a surface depends on position (§6).
    pub nested_dielectrics: bool,
    /// Some material has a checker texture.
    pub checker: bool,
    /// Some material has a stripes texture.
    pub stripes: bool,
    /// Textures are box-filtered over each ray's cone (§5): rays carry
    /// their cone's width. Only with a texture and the Box filter.
    pub filtered_textures: bool,
    /// Some light is a spot, which may not shine at a point (§4.1): a light
    /// sample can say it is not cast for.
    pub spots: bool,
    /// Some light is a cell of an area light (§4.5): light samples read
    /// the sample's jitter.
    pub area_lights: bool,
    /// Number of trace levels emitted: 1 + max_bounces when rays bounce, else 1.
    pub trace_levels: u32,
}

impl Features {
    /// Whether the shader has material term `term`.
    pub fn has(&self, term: Term) -> bool {
        self.terms.contains(&term)
    }
}

/// The features the scene's materials and lights use.
pub fn used(module: &ir::Module) -> Features {
    let used = |f: &dyn Fn(&Material) -> bool| module.materials.iter().any(f);
    let lit = !module.lights.is_empty();
    let dielectric_objects = module.objects.iter().filter(|o| module.materials[o.material].terms.ior.is_some()).count();
    let bounces = used(&|m| m.reflects()) && module.max_bounces > 0;
    let glass_shadows = lit && module.casts_through_glass();
    let terms = (Term::ALL.iter().copied())
        .filter(|&t| match t.needs() {
            Needs::Always => true,
            Needs::Use => used(&|m| m.terms.uses(t)),
            Needs::Lights => lit && used(&|m| m.terms.uses(t)),
            Needs::Bounces => module.max_bounces > 0 && used(&|m| m.terms.uses(t)),
        })
        .collect();
    Features {
        shadows: lit,
        glass_shadows,
        terms,
        nested_dielectrics: dielectric_objects > 1 && (module.max_bounces > 0 || glass_shadows),
        checker: used(&|m| matches!(m.surface, Surface::Checker { .. })),
        stripes: used(&|m| matches!(m.surface, Surface::Stripes { .. })),
        filtered_textures: module.filters_textures(),
        spots: has_spots(module),
        area_lights: has_cells(module),
        trace_levels: if bounces { module.max_bounces + 1 } else { 1 },
    }
}
