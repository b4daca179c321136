//! table_rows.wgsl and table.wgsl: QR_TABLE's rows as the passes laid them
//! out, one routine per group, the walk of the hierarchy.

use super::super::CodegenOptions;
use super::super::literal::{comment_text, f32_literal, u32_literal};
use super::Plan;
use crate::abi;
use crate::ir;
use crate::passes::{KIND_SHIFT, ROW_MASK, Specialization, Starts, TableKind, TableRow, kind_code};
use minijinja::Value;
use serde::Serialize;

#[derive(Serialize)]
struct RowCtx {
    values: String,
    comment: Option<String>,
}

#[derive(Serialize)]
struct KindCtx {
    name: &'static str,
    /// The top four bits of its hit.quadric codes.
    nibble: u32,
    code: String,
}

#[derive(Serialize)]
struct TableCandidateCtx {
    root: String,
    code: String,
    inside: Vec<String>,
}

#[derive(Serialize)]
struct GroupCtx {
    id: usize,
    shape: String,
    members: usize,
    spans: Vec<String>,
    candidates: Vec<TableCandidateCtx>,
}

/// What table_rows.wgsl receives: QR_TABLE's rows, formatted.
#[derive(Serialize)]
struct TableRowsCtx {
    rows: Vec<RowCtx>,
    nodes: usize,
    objects: usize,
}

/// What table.wgsl receives.
#[derive(Serialize)]
struct TableCtx {
    nodes: usize,
    /// Where QR_TABLE lives (a constant array, a uniform, a texture).
    memory: abi::TableMemory,
    rows: usize,
    /// A row's texel in the texture: its column mask and row shift.
    texture_mask: String,
    texture_shift: String,
    /// A tabulated hit.quadric's kind shift and row mask (passes::table_layout).
    kind_shift: String,
    row_mask: String,
    kinds: Vec<KindCtx>,
    groups: Vec<GroupCtx>,
    non_casters: bool,
    /// A shadow ray's walk finds the nearest caster, not the first: it
    /// crosses glass (§4.4).
    glass: bool,
    /// The walk's step limit, where the kernel counts steps.
    steps: Option<String>,
    naive_roots: bool,
}

/// The table's sections: QR_TABLE's rows, then one routine per group and
/// the walk of the hierarchy.
pub(super) fn table(module: &ir::Module, spec: &Specialization, options: &CodegenOptions, rows: &[TableRow]) -> Plan {
    let Some(table) = &spec.table else {
        return Plan::new();
    };
    let rows: Vec<RowCtx> = rows
        .iter()
        .map(|r| RowCtx {
            values: format!("vec4f({})", r.values.map(|x| f32_literal(f64::from(x))).join(", ")),
            comment: r.starts.map(|starts| match starts {
                Starts::Nodes => "nodes".to_string(),
                Starts::Record(oi) => format!("\"{}\"", comment_text(&module.objects[oi].name)),
            }),
        })
        .collect();
    let mut kinds: Vec<TableKind> = table.groups.iter().flat_map(|g| g.kinds.iter().copied()).collect();
    kinds.sort_by_key(|k| kind_code(*k));
    kinds.dedup();
    let groups: Vec<GroupCtx> = table
        .groups
        .iter()
        .enumerate()
        .map(|(id, group)| {
            let mut offsets = Vec::new();
            let mut at = 0;
            for kind in &group.kinds {
                offsets.push(at);
                at += kind.records();
            }
            let row = |k: usize| {
                if offsets[k] == 0 { "r".to_string() } else { format!("r + {}u", offsets[k]) }
            };
            let spans = group
                .kinds
                .iter()
                .enumerate()
                .map(|(k, kind)| format!("table_{}_span(o, d, {})", kind.name(), row(k)))
                .collect();
            let mut candidates = Vec::new();
            for (k, kind) in group.kinds.iter().enumerate() {
                let others: Vec<String> = (0..group.kinds.len()).filter(|&j| j != k).map(|j| format!("s{j}")).collect();
                let roots = kind.roots();
                for root in roots {
                    candidates.push(TableCandidateCtx {
                        root: format!("s{k}.{root}"),
                        code: format!("TABLE_{} | ({})", kind.name().to_uppercase(), row(k)),
                        inside: others.clone(),
                    });
                }
            }
            let shape = group.kinds.iter().map(|k| k.name()).collect::<Vec<_>>().join(" ∩ ");
            GroupCtx { id, shape, members: group.members.len(), spans, candidates }
        })
        .collect();
    let kinds: Vec<KindCtx> = kinds
        .into_iter()
        .map(|k| KindCtx { name: k.name(), nibble: kind_code(k), code: format!("0x{:x}u", kind_code(k) << KIND_SHIFT) })
        .collect();
    let non_casters = table.groups.iter().flat_map(|g| &g.members).any(|&oi| !module.objects[oi].shadows);
    let objects: usize = table.groups.iter().map(|g| g.members.len()).sum();
    let rows_ctx = TableRowsCtx { rows, nodes: table.nodes.len(), objects };
    let ctx = TableCtx {
        nodes: table.nodes.len(),
        memory: table.memory(),
        rows: table.rows(),
        texture_mask: u32_literal(abi::TABLE_TEXTURE_WIDTH - 1),
        texture_shift: u32_literal(abi::TABLE_TEXTURE_WIDTH.trailing_zeros()),
        kind_shift: u32_literal(KIND_SHIFT),
        row_mask: format!("0x{ROW_MASK:08x}u"),
        kinds,
        groups,
        non_casters,
        glass: spec.glass_shadows(),
        steps: (spec.kernel.table_steps > 0).then(|| u32_literal(spec.kernel.table_steps)),
        naive_roots: options.numerics.roots == crate::passes::Roots::Naive,
    };
    vec![("table_rows.wgsl", None, Value::from_serialize(&rows_ctx)), ("table.wgsl", None, Value::from_serialize(&ctx))]
}
