//! Shading: which `surface_at` case shades each object, and which objects
//! the index outside a dielectric tests.
//!
//! One case per material the scene uses, in the order objects first use
//! them; case k has the label k + 1, the `hit.surface` of its members (the
//! literal routines return it, the table's records carry it). With nested
//! dielectrics, the index just outside a dielectric at a hit is that of the
//! last other dielectric containing the point (docs/semantics.md §6): one
//! function of the hit object, testing each dielectric once, so the shader
//! grows with the dielectrics, not with their square, and a SIMD group of
//! rays hitting different glass runs it once.

use super::PassEntry;
use crate::ir;

/// The shading decisions.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Shading {
    /// The `surface_at` cases, label k + 1 for case k.
    pub cases: Vec<SurfaceCase>,
    /// Per object, the label of its case.
    pub labels: Vec<u32>,
    /// The dielectric objects whose interiors decide the index outside a
    /// dielectric, in scene order; empty without nested dielectrics (the
    /// index outside is then 1).
    pub nested: Vec<usize>,
}

/// One `surface_at` case: a material and the objects it shades.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SurfaceCase {
    /// The material, an index into the module's materials.
    pub material: usize,
    /// The objects it shades, in scene order.
    pub members: Vec<usize>,
}

pub(super) fn decide(module: &ir::Module, inside_tests: &[bool], log: &mut Vec<PassEntry>) -> Shading {
    let mut cases: Vec<SurfaceCase> = Vec::new();
    let mut labels = Vec::with_capacity(module.objects.len());
    for (oi, object) in module.objects.iter().enumerate() {
        let k = match cases.iter().position(|c| c.material == object.material) {
            Some(k) => k,
            None => {
                cases.push(SurfaceCase { material: object.material, members: Vec::new() });
                cases.len() - 1
            }
        };
        cases[k].members.push(oi);
        labels.push(k as u32 + 1);
    }
    let nested: Vec<usize> = (0..module.objects.len())
        .filter(|&oi| inside_tests[oi] && module.materials[module.objects[oi].material].terms.ior.is_some())
        .collect();
    log.push(PassEntry {
        pass: "shading",
        subject: format!("{} material{}", cases.len(), if cases.len() == 1 { "" } else { "s" }),
        decision: format!("one surface case each{}", match nested.len() {
            0 => String::new(),
            n => format!("; the index outside a dielectric tests the {n} dielectrics' interiors once per refraction"),
        }),
    });
    Shading { cases, labels, nested }
}
