//! object.wgsl: each object's nearest crossing and its inside test.

use super::{Live, Names, Plan, tabulated};
use crate::ir;
use crate::passes::solid::Cond;
use crate::passes::{Specialization, ValueKind};
use minijinja::Value;
use serde::Serialize;

#[derive(Serialize)]
struct CandidateCtx {
    root: String,
    quadric: usize,
    inside: Vec<String>,
}

#[derive(Serialize)]
struct ObjectCtx {
    id: usize,
    name: String,
    material: String,
    quadrics: Vec<usize>,
    candidates: Vec<CandidateCtx>,
    with_inside: bool,
    /// The inside test's condition.
    inside: String,
    /// difference, union or merge: an object with a solid (§2.3).
    kind: Option<&'static str>,
    /// [min, max] of the bounding box, when the object has one.
    bounds: Option<[String; 2]>,
}

/// One section per object: its nearest crossing, and its inside test if needed.
pub(super) fn objects(module: &ir::Module, spec: &Specialization, names: &Names, live: &mut Live) -> Plan {
    let mut plan = Plan::new();
    for ((oi, object), ids) in module.objects.iter().enumerate().zip(module.quadric_ids()) {
        let ids: Vec<usize> = ids.collect();
        if tabulated(spec, oi) {
            continue;
        }
        let solid = spec.solids[oi].as_ref();
        let mut candidates = Vec::new();
        for li in 0..object.quadrics.len() {
            // A plane's span ends at T_FAR, which is never a hit.
            let roots = spec.forms[oi][li].roots();
            for root in roots {
                let root = format!("s{li}.{root}");
                let in_span = |j: usize| format!("in_span(s{j}, {root})");
                let inside = match solid {
                    None => (0..object.quadrics.len()).filter(|&j| j != li).map(in_span).collect(),
                    Some(tests) if tests.crossings[li] == Cond::False => continue,
                    Some(tests) => tests.crossings[li].conjuncts().iter().map(|c| c.atom(&in_span, "&", "|")).collect(),
                };
                candidates.push(CandidateCtx { root, quadric: ids[li], inside });
            }
        }
        let inside = match solid {
            None => Cond::All((0..object.quadrics.len()).map(Cond::Inside).collect()),
            Some(tests) => tests.inside.clone(),
        };
        let kind = match &object.solid {
            None => None,
            Some(s) if s.bodies.len() > 1 => Some("union"),
            Some(s) if s.bodies[0].parts.len() > 1 => Some("merge"),
            Some(_) => Some("difference"),
        };
        let ctx = ObjectCtx {
            id: oi,
            name: names.objects[oi].clone(),
            material: names.materials[object.material].clone(),
            candidates,
            with_inside: spec.inside_tests[oi],
            inside: inside.write(&|j| format!("q{}_value(p) <= 0.0", ids[j]), "&&", "||"),
            quadrics: ids,
            kind,
            bounds: spec.bounds[oi]
                .map(|b| [b.min, b.max].map(|corner| live.vec3(ValueKind::Placement, glam::DVec3::from_array(corner)))),
        };
        plan.push(("object.wgsl", Some(object.name.clone()), Value::from_serialize(&ctx)));
    }
    plan
}
