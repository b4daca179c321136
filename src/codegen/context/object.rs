//! object.wgsl: each object's nearest crossing and its inside test.

use super::super::literal::vec3_literal;
use super::{Names, Plan, tabulated};
use crate::ir;
use crate::passes::Specialization;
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
    /// [min, max] of the bounding box, when the object has one.
    bounds: Option<[String; 2]>,
}

/// One section per object: its nearest crossing, and its inside test if needed.
pub(super) fn objects(module: &ir::Module, spec: &Specialization, names: &Names) -> Plan {
    let mut plan = Plan::new();
    for ((oi, object), ids) in module.objects.iter().enumerate().zip(module.quadric_ids()) {
        let ids: Vec<usize> = ids.collect();
        if tabulated(spec, oi) {
            continue;
        }
        let mut candidates = Vec::new();
        for li in 0..object.quadrics.len() {
            let others: Vec<String> =
                (0..object.quadrics.len()).filter(|&j| j != li).map(|j| format!("s{j}")).collect();
            // A plane's span ends at T_FAR, which is never a hit.
            let roots = spec.forms[oi][li].roots();
            for root in roots {
                candidates.push(CandidateCtx {
                    root: format!("s{li}.{root}"),
                    quadric: ids[li],
                    inside: others.clone(),
                });
            }
        }
        let ctx = ObjectCtx {
            id: oi,
            name: names.objects[oi].clone(),
            material: names.materials[object.material].clone(),
            quadrics: ids,
            candidates,
            with_inside: spec.inside_tests[oi],
            bounds: spec.bounds[oi]
                .map(|b| [vec3_literal(glam::DVec3::from_array(b.min)), vec3_literal(glam::DVec3::from_array(b.max))]),
        };
        plan.push(("object.wgsl", Some(object.name.clone()), Value::from_serialize(&ctx)));
    }
    plan
}
