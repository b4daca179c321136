//! Table: objects of one shape share one routine, their constants in a
//! table the shader reads, found through a bounding hierarchy.
//!
//! Objects whose quadrics have the same forms in the same order (300
//! spheres cut by a slab: sphere then slab) form a group. A group the pass
//! tabulates is emitted as one routine that reads each member's constants
//! from the table; the members' boxes go into one hierarchy
//! ([`super::bvh`]) the shader walks. The rest keep a literal routine each,
//! tested one after the other. Only bounded objects can join (planes and
//! infinite cylinders stay literal), and only those with nothing per
//! object in the shader besides their constants: no inside test (nested
//! dielectrics), no Newton step. Every form has a record (sphere, slab,
//! plane, a quadratic in its principal frame, or all ten coefficients), so
//! the unit of a group is the routine, not the numbers: 400 objects each
//! with its own rotation and scale share a handful of routines.
//!
//! Why a storage buffer and not a `const` array: naga's SPIR-V back end
//! copies a `const` array indexed at run time into a function variable in
//! every invocation, and 256 spheres read that way rendered in 77 s against
//! 0.27 s as literals on lavapipe.

use super::bvh;
use super::cost::{Shape, TABLE_RECORD, TABLE_WALK};
use super::{Aabb, Form, PassEntry, Principal};
use crate::ir;

/// Whether repeated shapes are tabulated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TableChoice {
    /// Groups of at least [`TABLE_MIN_MEMBERS`] objects, those whose table
    /// the cost model predicts to compile faster than their literal routines.
    #[default]
    Auto,
    /// Every object that can join a group (`--table always`).
    Always,
    /// None: every object a literal routine (`--table never`).
    Never,
}

impl TableChoice {
    /// The name `--table` takes.
    pub fn name(self) -> &'static str {
        match self {
            TableChoice::Auto => "auto",
            TableChoice::Always => "always",
            TableChoice::Never => "never",
        }
    }
}

/// A group is tabulated, in the automatic choice, from this many members:
/// its routine is then shared at least this many times.
pub const TABLE_MIN_MEMBERS: usize = 2;

// The automatic choice tabulates the groups, largest first, that give the
// lowest predicted cold pipeline ([`super::cost::pipeline_seconds`]): a
// table costs its walk and a fixed compile of its own, and saves each
// member's literal routine, so it pays from about 1,200 expressions of
// routines beside a level's shading. Measured whole `render` processes,
// cold, three alternating pairs each: the first 4 of the anchors' 30
// spheres (about 670 expressions) took 0.26–0.37 s literal and 0.32–0.49 s
// tabulated, the first 8 (about 1,480) 0.49–0.52 s literal and 0.40–0.44 s
// tabulated.

/// How one quadric of a tabulated object is intersected: the routine its
/// record in the table feeds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TableKind {
    /// Centre and radius².
    Sphere,
    /// Unit normal and middle, both divided by the half width.
    Slab,
    /// Half the gradient and the constant.
    Plane,
    /// A quadratic in its principal frame: rotation, centre, scales,
    /// linear part and constant.
    Centred,
    /// A quadratic in the tracing frame's axes, all ten coefficients: where
    /// the principal frame does not pay (the eye close to a large surface)
    /// or the roots are naive.
    General,
}

impl TableKind {
    /// The span fields holding its crossings, as [`Form::roots`].
    pub fn roots(self) -> &'static [&'static str] {
        if self == TableKind::Plane { super::classify::ONE_ROOT } else { super::classify::TWO_ROOTS }
    }

    /// The table's vec4f records one quadric of this kind takes.
    pub fn records(self) -> usize {
        match self {
            TableKind::Sphere | TableKind::Slab | TableKind::Plane => 1,
            TableKind::Centred => 5,
            TableKind::General => 3,
        }
    }

    /// Its name in the shader (`table_sphere_span`, ...).
    pub fn name(self) -> &'static str {
        match self {
            TableKind::Sphere => "sphere",
            TableKind::Slab => "slab",
            TableKind::Plane => "plane",
            TableKind::Centred => "centred",
            TableKind::General => "general",
        }
    }
}

/// Objects sharing one routine: the same kinds of quadric in the same order.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TableGroup {
    /// Per quadric, in the objects' order.
    pub kinds: Vec<TableKind>,
    /// The objects, in scene order.
    pub members: Vec<usize>,
}

/// What the table pass decided.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Table {
    /// The tabulated groups.
    pub groups: Vec<TableGroup>,
    /// The hierarchy over every tabulated object; a leaf's items are
    /// object indices.
    pub nodes: Vec<bvh::Node>,
    /// Per object of the scene, its group, if it is in the table.
    pub group: Vec<Option<usize>>,
}

/// Rows QR_TABLE may have: the shader reads row indices stored as f32,
/// exact below 2^24.
pub const TABLE_MAX_ROWS: usize = 1 << 24;

impl TableGroup {
    /// Rows of one member's record: a header, then its quadrics' records.
    pub fn record_rows(&self) -> usize {
        1 + self.kinds.iter().map(|k| k.records()).sum::<usize>()
    }
}

impl Table {
    /// QR_TABLE's rows: two per node, and per object a header and its
    /// quadrics' records.
    pub fn rows(&self) -> usize {
        let records: usize = self.groups.iter().map(|g| g.members.len() * g.record_rows()).sum();
        2 * self.nodes.len() + records
    }

    /// Why the table cannot be read exactly, if it cannot.
    pub fn refusal(&self) -> Option<String> {
        (self.rows() > TABLE_MAX_ROWS).then(|| {
            format!(
                "the scene's repeated shapes need {} table rows, more than the {TABLE_MAX_ROWS} whose indices an \
                 f32 holds exactly: split the scene",
                self.rows()
            )
        })
    }

    /// Where the shader finds the table: a uniform buffer while it fits one.
    pub fn memory(&self) -> crate::abi::TableMemory {
        crate::abi::TableMemory::for_rows(self.rows())
    }

    /// Whether object `oi` is in the table.
    pub fn holds(&self, oi: usize) -> bool {
        self.group_of(oi).is_some()
    }

    /// The group of object `oi`, if it is in the table.
    pub fn group_of(&self, oi: usize) -> Option<usize> {
        self.group.get(oi).copied().flatten()
    }
}

pub(super) fn decide(
    module: &ir::Module,
    forms: &[Vec<Form>],
    principal: &[Vec<Option<Principal>>],
    inside_tests: &[bool],
    refined: &[usize],
    choice: TableChoice,
    log: &mut Vec<PassEntry>,
) -> Option<Table> {
    let quadric_ids = module.quadric_ids();
    let mut candidates: Vec<(Vec<TableKind>, Vec<usize>)> = Vec::new();
    let mut boxes: Vec<Option<Aabb>> = vec![None; module.objects.len()];
    for (oi, object) in module.objects.iter().enumerate() {
        let ids = quadric_ids[oi].clone();
        // A solid's routine tests more than its quadrics' insides.
        let solid = object.solid.is_some();
        if choice == TableChoice::Never || inside_tests[oi] || solid || ids.clone().any(|q| refined.contains(&q)) {
            continue;
        }
        let kinds: Option<Vec<TableKind>> = forms[oi]
            .iter()
            .zip(&principal[oi])
            .map(|(form, principal)| match (form, principal) {
                (Form::Sphere { .. }, _) => Some(TableKind::Sphere),
                (Form::Slab { half, .. }, _) if *half > 0.0 => Some(TableKind::Slab),
                (Form::Plane, _) => Some(TableKind::Plane),
                (Form::AxisAligned | Form::General, Some(_)) => Some(TableKind::Centred),
                (Form::AxisAligned | Form::General, None) => Some(TableKind::General),
                _ => None,
            })
            .collect();
        let (Some(kinds), Some(b)) = (kinds, super::bounds::object_box(object)) else {
            continue;
        };
        boxes[oi] = Some(b);
        match candidates.iter_mut().find(|(k, _)| *k == kinds) {
            Some((_, members)) => members.push(oi),
            None => candidates.push((kinds, vec![oi])),
        }
    }
    let min = if choice == TableChoice::Always { 1 } else { TABLE_MIN_MEMBERS };
    let size = |members: &[usize]| -> usize {
        members.iter().map(|&oi| super::cost::object_size(&forms[oi], &principal[oi], false)).sum()
    };
    // The groups by size, largest first; the automatic choice takes the
    // prefix with the lowest predicted cold pipeline, beside the rest of
    // one level. The table keeps the groups in scene order.
    let mut order: Vec<usize> = (0..candidates.len()).filter(|&g| candidates[g].1.len() >= min).collect();
    order.sort_by_key(|&g| std::cmp::Reverse(size(&candidates[g].1)));
    let taken = match choice {
        TableChoice::Auto if order.is_empty() => {
            log.push(PassEntry {
                pass: "table",
                subject: "repeated shapes".into(),
                decision: "no table: no shape repeats".into(),
            });
            return None;
        }
        TableChoice::Auto => {
            let mut grouped = vec![false; module.objects.len()];
            order.iter().flat_map(|&g| &candidates[g].1).for_each(|&oi| grouped[oi] = true);
            let rest: usize = (0..module.objects.len())
                .filter(|&oi| !grouped[oi])
                .map(|oi| super::cost::object_size(&forms[oi], &principal[oi], false))
                .sum::<usize>()
                + super::cost::SHADE_BASE;
            let seconds = |k: usize| -> f64 {
                let literal: usize = order[k..].iter().map(|&g| size(&candidates[g].1)).sum();
                let first = |g: usize| candidates[g].1[0];
                let routines: usize = (order[..k].iter())
                    .map(|&g| super::cost::object_size(&forms[first(g)], &principal[first(g)], false) + TABLE_RECORD)
                    .sum();
                let walk = if k > 0 { TABLE_WALK } else { 0 };
                super::cost::pipeline_seconds(rest + literal + routines + walk, Shape { table: k > 0, stack: false })
            };
            let best = (0..=order.len()).min_by(|&a, &b| seconds(a).total_cmp(&seconds(b))).unwrap_or(0);
            if best == 0 {
                log.push(PassEntry {
                    pass: "table",
                    subject: "repeated shapes".into(),
                    decision: format!(
                        "no table: predicted cold pipeline {:.2} s with their literal routines, {:.2} s with a table",
                        seconds(0),
                        seconds(order.len())
                    ),
                });
                return None;
            }
            order[..best].to_vec()
        }
        _ => order,
    };
    let mut groups = Vec::new();
    for (g, (kinds, members)) in candidates.into_iter().enumerate() {
        let shape = kinds.iter().map(|k| k.name()).collect::<Vec<_>>().join(" ∩ ");
        let tabulated = taken.contains(&g);
        log.push(PassEntry {
            pass: "table",
            subject: format!("{} object{} of shape {shape}", members.len(), if members.len() == 1 { "" } else { "s" }),
            decision: if tabulated {
                "one routine, constants in the table, found through the hierarchy".into()
            } else if members.len() < min {
                format!("a literal routine each: fewer than {min} objects")
            } else {
                "a literal routine each: a table of them would compile slower".into()
            },
        });
        if tabulated {
            groups.push(TableGroup { kinds, members });
        }
    }
    if groups.is_empty() {
        return None;
    }
    let objects: Vec<usize> = groups.iter().flat_map(|g| g.members.iter().copied()).collect();
    let padded: Vec<Aabb> = objects.iter().map(|&oi| pad(boxes[oi].expect("members are bounded"))).collect();
    let mut nodes = bvh::build(&padded, module.camera.eye.to_array());
    for node in &mut nodes {
        for item in &mut node.items {
            *item = objects[*item];
        }
    }
    log.push(PassEntry {
        pass: "table",
        subject: "hierarchy".into(),
        decision: format!(
            "{} nodes over {} objects, {} leaves of up to {}",
            nodes.len(),
            objects.len(),
            nodes.iter().filter(|n| n.is_leaf()).count(),
            bvh::LEAF_MAX
        ),
    });
    let mut group = vec![None; module.objects.len()];
    for (g, members) in groups.iter().map(|g| &g.members).enumerate() {
        for &oi in members {
            group[oi] = Some(g);
        }
    }
    let table = Table { groups, nodes, group };
    log.push(PassEntry {
        pass: "table",
        subject: format!("{} rows", table.rows()),
        decision: match table.memory() {
            crate::abi::TableMemory::Uniform => "in a uniform buffer".into(),
            crate::abi::TableMemory::Texture => format!(
                "in a texture: more than the {} rows a uniform buffer holds everywhere",
                crate::abi::TABLE_UNIFORM_ROWS
            ),
        },
    });
    Some(table)
}

/// The box grown by a few f32 ulps of its magnitude, so that it still
/// contains the object after rounding to f32 and the shader's f32 box test.
fn pad(b: Aabb) -> Aabb {
    let mut out = b;
    for i in 0..3 {
        let m = b.min[i].abs().max(b.max[i].abs()).max(b.max[i] - b.min[i]);
        let e = m * 4e-6;
        out.min[i] = b.min[i] - e;
        out.max[i] = b.max[i] + e;
    }
    out
}
