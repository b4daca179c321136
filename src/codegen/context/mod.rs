//! What each template receives: decisions made and numbers formatted, one
//! typed context per template, each in its own file.

mod entry;
mod object;
mod prelude;
mod quadric;
mod scene;
mod shading;
mod table;
mod trace;

use super::CodegenOptions;
use super::literal::{comment_text, f32_literal, vec3_literal};
use crate::ir;
use crate::limits::MAX_SWITCH_CASES;
use crate::passes::Specialization;
use minijinja::Value;

/// The sections of a shader in order: (template, subject, context).
pub(super) type Plan = Vec<(&'static str, Option<String>, Value)>;

/// Every section of the shader, in order, each from the passes' decisions.
/// With `live_values`, also the rows of `qr_values`.
pub(super) fn plan(
    module: &ir::Module,
    spec: &Specialization,
    options: &CodegenOptions,
    rows: &[crate::passes::TableRow],
) -> (Plan, Vec<[f32; 4]>) {
    let names = Names {
        objects: module.objects.iter().map(|o| comment_text(&o.name)).collect(),
        materials: module.materials.iter().map(|m| comment_text(&m.name)).collect(),
    };
    let mut live = Live { on: options.live_values, rows: Vec::new() };
    let mut plan: Plan = Vec::new();
    plan.extend(quadric::quadrics(module, spec, options, &names));
    plan.extend(object::objects(module, spec, &names));
    plan.extend(table::table(module, spec, options, rows));
    plan.push(scene::scene(module, spec, &names));
    plan.push(shading::shading(module, spec, options, &names, &mut live));
    plan.extend(trace::trace(module, spec, options, &mut live));
    plan.push(entry::entry(module, spec, options, &mut live));
    // The prelude declares qr_values, whose length is known only now.
    let values = live.rows;
    plan.insert(0, prelude::prelude(module, spec, options, values.len()));
    (plan, values)
}

/// Where the values an edit most often changes go (colours, diffuse,
/// specular and shininess, lights, ambient, background, the camera's
/// axes): literals, or with `live_values` rows of the `qr_values` uniform,
/// so that a shader of the same structure takes new values without a new
/// pipeline. Each value takes one row; the text names the row.
struct Live {
    on: bool,
    rows: Vec<[f32; 4]>,
}

impl Live {
    fn row(&mut self, row: [f64; 3]) -> usize {
        self.rows.push([row[0] as f32, row[1] as f32, row[2] as f32, 0.0]);
        self.rows.len() - 1
    }

    fn vec3(&mut self, v: glam::DVec3) -> String {
        if self.on { format!("qr_values[{}].xyz", self.row(v.to_array())) } else { vec3_literal(v) }
    }

    fn scalar(&mut self, x: f64) -> String {
        if self.on { format!("qr_values[{}].x", self.row([x, 0.0, 0.0])) } else { f32_literal(x) }
    }
}

/// Object and material names as they may appear in comments.
struct Names {
    objects: Vec<String>,
    materials: Vec<String>,
}

/// Whether object `oi` is in the table (its quadrics and routine are not
/// emitted one by one).
fn tabulated(spec: &Specialization, oi: usize) -> bool {
    spec.table.as_ref().is_some_and(|t| t.holds(oi))
}

/// Ascending ids in runs of at most [`MAX_SWITCH_CASES`], one switch each.
fn switch_chunks(ids: &[usize]) -> Vec<Vec<usize>> {
    ids.chunks(MAX_SWITCH_CASES).map(<[usize]>::to_vec).collect()
}
