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
use crate::passes::{Specialization, ValueKind};
use minijinja::Value;

/// The sections of a shader in order: (template, subject, context).
pub(super) type Plan = Vec<(&'static str, Option<String>, Value)>;

/// Every section of the shader, in order, each from the passes' decisions.
/// Also the rows of `qr_values` and the kind of each, for the values the
/// binding made live.
pub(super) fn plan(
    module: &ir::Module,
    spec: &Specialization,
    options: &CodegenOptions,
    rows: &[crate::passes::TableRow],
) -> (Plan, Vec<[f32; 4]>, Vec<ValueKind>) {
    let names = Names {
        objects: module.objects.iter().map(|o| comment_text(&o.name)).collect(),
        materials: module.materials.iter().map(|m| comment_text(&m.name)).collect(),
    };
    let mut live = Live { binding: spec.binding, rows: Vec::new(), kinds: Vec::new() };
    let mut plan: Plan = Vec::new();
    plan.extend(quadric::quadrics(module, spec, options, &names, &mut live));
    plan.extend(object::objects(module, spec, &names, &mut live));
    plan.extend(table::table(module, spec, options, rows));
    plan.push(scene::scene(module, spec, &names));
    plan.push(shading::shading(module, spec, options, &names, &mut live));
    plan.extend(trace::trace(module, spec, options, &mut live));
    plan.push(entry::entry(module, spec, options, &mut live));
    // The prelude declares qr_values, whose length is known only now; its
    // rows follow the prelude, as QR_VALUES, so that a file renders alone.
    let Live { rows: values, kinds, .. } = live;
    plan.insert(0, prelude::prelude(module, spec, options, values.len()));
    if !values.is_empty() {
        plan.insert(1, values_rows(&values, &kinds));
    }
    (plan, values, kinds)
}

/// Where each value goes: a literal, or where the binding pass made its
/// kind live ([`crate::passes::binding`]) a row of the `qr_values` uniform,
/// so that a shader of the same structure takes new values without a new
/// pipeline. Every site prints its value through here, one way or the
/// other; each live value takes one row, which the text names.
pub(super) struct Live {
    binding: crate::passes::Binding,
    rows: Vec<[f32; 4]>,
    kinds: Vec<ValueKind>,
}

impl Live {
    /// Whether values of `kind` are live.
    fn on(&self, kind: ValueKind) -> bool {
        self.binding.is_live(kind)
    }

    fn row(&mut self, kind: ValueKind, row: [f64; 3]) -> usize {
        self.row4(kind, [row[0], row[1], row[2], 0.0])
    }

    /// A row of four live values (always live: the caller asked `on`).
    fn row4(&mut self, kind: ValueKind, row: [f64; 4]) -> usize {
        self.rows.push(row.map(|x| x as f32));
        self.kinds.push(kind);
        self.rows.len() - 1
    }

    fn vec3(&mut self, kind: ValueKind, v: glam::DVec3) -> String {
        if self.on(kind) { format!("qr_values[{}].xyz", self.row(kind, v.to_array())) } else { vec3_literal(v) }
    }

    fn scalar(&mut self, kind: ValueKind, x: f64) -> String {
        if self.on(kind) { format!("qr_values[{}].x", self.row(kind, [x, 0.0, 0.0])) } else { f32_literal(x) }
    }

    /// One of a texture's two colours: which is even depends on where the
    /// eye is (the origin's whole cells, passes::shading), so it is live
    /// where colours or positions are.
    fn texture_colour(&mut self, v: glam::DVec3) -> String {
        match [ValueKind::Colour, ValueKind::Placement].into_iter().find(|&k| self.on(k)) {
            Some(kind) => self.vec3(kind, v),
            None => vec3_literal(v),
        }
    }

    /// A live vec3's three components, each as WGSL (None when `kind` is
    /// baked: the caller folds the literals into its own expression).
    fn components(&mut self, kind: ValueKind, v: glam::DVec3) -> Option<[String; 3]> {
        self.on(kind).then(|| {
            let r = self.row(kind, v.to_array());
            ["x", "y", "z"].map(|c| format!("qr_values[{r}].{c}"))
        })
    }
}

/// `expr + term`, where `expr` may be the literal zero a combination of no
/// terms writes.
fn plus(expr: String, term: &str) -> String {
    if expr == "0.0f" { term.to_string() } else { format!("{expr} + {term}") }
}

/// The section holding QR_VALUES, the live values' rows as the text spells
/// them.
fn values_rows(values: &[[f32; 4]], kinds: &[ValueKind]) -> (&'static str, Option<String>, Value) {
    #[derive(serde::Serialize)]
    struct RowCtx {
        values: String,
        comment: &'static str,
    }
    let rows: Vec<RowCtx> = (values.iter().zip(kinds))
        .map(|(v, k)| RowCtx {
            values: format!("vec4f({})", v.map(|x| f32_literal(f64::from(x))).join(", ")),
            comment: k.name(),
        })
        .collect();
    ("values_rows.wgsl", None, minijinja::context! { rows })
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
