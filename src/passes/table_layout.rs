//! QR_TABLE's layout as data: its rows (the hierarchy's nodes, then a
//! record per tabulated object in leaf order, see templates/table_rows.wgsl)
//! and the codes of a tabulated hit's `hit.quadric`. Codegen only formats
//! them; the templates get the masks and shifts from here.

use super::{Form, Principal, Specialization, TableKind};
use crate::ir;

/// A tabulated quadric's hit.quadric: its kind's nibble in the top four
/// bits (from [`KIND_SHIFT`]), its first row below ([`ROW_MASK`]). Every
/// nibble has the top bit, [`TABULATED`], so literal quadrics, numbered
/// from 0, lie far below.
pub const KIND_SHIFT: u32 = 28;
/// The first-row part of a tabulated hit.quadric.
pub const ROW_MASK: u32 = (1 << KIND_SHIFT) - 1;
/// The bit every tabulated hit.quadric has.
pub const TABULATED: u32 = 1 << 31;

/// The top four bits of the hit.quadric of a tabulated quadric of `kind`.
pub fn kind_code(kind: TableKind) -> u32 {
    match kind {
        TableKind::Sphere => 8,
        TableKind::Slab => 9,
        TableKind::Plane => 10,
        TableKind::Centred => 11,
        TableKind::General => 12,
    }
}

/// What a row of QR_TABLE starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Starts {
    /// The hierarchy's nodes.
    Nodes,
    /// The record of object `.0` (0-based).
    Record(usize),
}

/// One row of QR_TABLE: its four values (as the shader reads them) and
/// what it starts.
#[derive(Debug, Clone)]
pub struct TableRow {
    /// Its four values, as the shader reads them.
    pub values: [f32; 4],
    /// What the row starts, if it starts something.
    pub starts: Option<Starts>,
}

/// QR_TABLE's rows: the hierarchy's nodes, then a record per tabulated
/// object in the order its leaves come (see templates/table_rows.wgsl).
pub fn table_rows(module: &ir::Module, spec: &Specialization) -> Vec<TableRow> {
    let Some(table) = &spec.table else {
        return Vec::new();
    };
    let labels = &spec.shading.labels;
    let row = |v: [f64; 4], starts: Option<Starts>| TableRow { values: v.map(|x| x as f32), starts };
    let record_rows = |oi: usize| table.groups[table.group_of(oi).expect("tabulated")].record_rows();
    // Where each object's record starts: after every node, in leaf order.
    let mut next = 2 * table.nodes.len();
    let mut starts = vec![0; module.objects.len()];
    for &oi in table.nodes.iter().flat_map(|n| &n.items) {
        starts[oi] = next;
        next += record_rows(oi);
    }
    let mut rows = Vec::with_capacity(next);
    for node in &table.nodes {
        let (b, record) = (node.bounds, node.items.first().map_or(0, |&oi| starts[oi]));
        rows.push(row([b.min[0], b.min[1], b.min[2], node.miss as f64], None));
        rows.push(row([b.max[0], b.max[1], b.max[2], record as f64], None));
    }
    if let Some(first) = rows.first_mut() {
        first.starts = Some(Starts::Nodes);
    }
    for node in &table.nodes {
        for (k, &oi) in node.items.iter().enumerate() {
            let object = &module.objects[oi];
            let group = table.group_of(oi).expect("tabulated");
            let id = (oi + 1) as f64 * if object.shadows { 1.0 } else { -1.0 };
            let following = node.items.get(k + 1).map_or(0, |&next| starts[next]);
            let header = [group as f64, id, f64::from(labels[oi]), following as f64];
            rows.push(row(header, Some(Starts::Record(oi))));
            for (si, (q, form)) in object.quadrics.iter().zip(&spec.forms[oi]).enumerate() {
                for values in table_records(q, form, spec.principal[oi][si].as_ref()) {
                    rows.push(row(values, None));
                }
            }
        }
    }
    debug_assert_eq!(rows.len(), table.rows(), "the layout and Table::rows count the same rows");
    rows
}

/// The rows of one tabulated quadric (see templates/table.wgsl).
fn table_records(q: &ir::Quadric, form: &Form, principal: Option<&Principal>) -> Vec<[f64; 4]> {
    match (*form, principal) {
        (Form::Sphere { center: c, radius_sq, .. }, _) => vec![[c[0], c[1], c[2], radius_sq]],
        (Form::Slab { normal: n, middle, half }, _) => vec![[n[0] / half, n[1] / half, n[2] / half, middle / half]],
        (Form::Plane, _) => {
            let c = &q.coeffs;
            vec![[c.x / 2.0, c.y / 2.0, c.z / 2.0, c.c]]
        }
        (_, Some(pr)) => {
            // Only General quadrics turn; AxisAligned ones keep the axes.
            let rt = if *form == Form::General { pr.rotation.transpose() } else { glam::DMat3::IDENTITY };
            let (c, s, l) = (pr.centre, pr.scales, pr.linear);
            vec![
                [rt.x_axis.x, rt.x_axis.y, rt.x_axis.z, c.x],
                [rt.y_axis.x, rt.y_axis.y, rt.y_axis.z, c.y],
                [rt.z_axis.x, rt.z_axis.y, rt.z_axis.z, c.z],
                [s.x, s.y, s.z, pr.constant],
                [l.x, l.y, l.z, 0.0],
            ]
        }
        (Form::AxisAligned | Form::General, None) => {
            let c = &q.coeffs;
            vec![
                [c.xx, c.yy, c.zz, c.c],
                [c.xy / 2.0, c.xz / 2.0, c.yz / 2.0, 0.0],
                [c.x / 2.0, c.y / 2.0, c.z / 2.0, 0.0],
            ]
        }
    }
}
