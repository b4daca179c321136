//! scene.wgsl: the nearest hit over every object, the normal, the hit point.

use super::{Names, switch_chunks, tabulated};
use crate::ir;
use crate::limits::MAX_SWITCH_CASES;
use crate::passes::{Specialization, TABULATED};
use minijinja::Value;
use serde::Serialize;

#[derive(Serialize)]
struct NamedCtx {
    id: usize,
    /// Its `surface_at` case.
    surface: u32,
    name: String,
    caster: bool,
}

/// What scene.wgsl receives.
#[derive(Serialize)]
struct SceneCtx {
    /// The objects traced one by one, and those of them casting shadows.
    objects: Vec<NamedCtx>,
    casters: Vec<NamedCtx>,
    /// Their quadric ids, in switches of at most `max_cases`.
    quadrics: Vec<Vec<usize>>,
    max_cases: usize,
    table: bool,
    /// The bit of a tabulated hit.quadric.
    tabulated: String,
    shadows: bool,
    /// Shadow rays cross glass nearest first (§4.4).
    glass: bool,
    /// Quadrics whose hits take a Newton step, in switches.
    refine: bool,
    refined: Vec<Vec<usize>>,
    surface_hit: bool,
    cast: bool,
}

pub(super) fn scene(
    module: &ir::Module,
    spec: &Specialization,
    names: &Names,
) -> (&'static str, Option<String>, Value) {
    let labels = &spec.shading.labels;
    let named = |id: usize| NamedCtx {
        id,
        surface: labels[id],
        name: names.objects[id].clone(),
        caster: module.objects[id].shadows,
    };
    let literal = || (0..module.objects.len()).filter(|&oi| !tabulated(spec, oi));
    let objects: Vec<NamedCtx> = literal().map(named).collect();
    let casters: Vec<NamedCtx> = literal().filter(|&id| module.objects[id].shadows).map(named).collect();
    let quadrics: Vec<usize> = (module.quadric_ids().into_iter().enumerate())
        .filter(|&(oi, _)| !tabulated(spec, oi))
        .flat_map(|(_, ids)| ids)
        .collect();
    let ctx = SceneCtx {
        objects,
        casters,
        quadrics: switch_chunks(&quadrics),
        max_cases: MAX_SWITCH_CASES,
        table: spec.table.is_some(),
        tabulated: format!("0x{TABULATED:x}u"),
        shadows: spec.features.shadows,
        glass: spec.glass_shadows(),
        refine: !spec.refined.is_empty(),
        refined: switch_chunks(&spec.refined),
        surface_hit: spec.kernel.shades_hits,
        cast: spec.kernel.casts,
    };
    ("scene.wgsl", None, Value::from_serialize(&ctx))
}
