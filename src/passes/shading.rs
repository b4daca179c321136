//! Shading: which `surface_at` case shades each object, and which objects
//! the index outside a dielectric tests.
//!
//! One case per material the scene uses (and, for a texture in object
//! space, per object frame), in the order objects first use them; case k has the label k + 1, the `hit.surface` of its members (the
//! literal routines return it, the table's records carry it). With nested
//! dielectrics, the index just outside a dielectric at a hit is that of the
//! last other dielectric containing the point (docs/semantics.md §6): one
//! function of the hit object, testing each dielectric once, so the shader
//! grows with the dielectrics, not with their square, and a SIMD group of
//! rays hitting different glass runs it once.

use super::PassEntry;
use crate::ir::{self, Surface, TEXTURE_INSET};
use glam::DVec3;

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
    /// The cases whose material is a dielectric, which a shadow ray
    /// crosses instead of stopping at (§4.4), by index; empty unless some
    /// dielectric casts shadows (every other case blocks).
    pub media: Vec<usize>,
}

/// One `surface_at` case: a material and the objects it shades.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SurfaceCase {
    /// The material, an index into the module's materials.
    pub material: usize,
    /// The objects it shades, in scene order.
    pub members: Vec<usize>,
    /// Its colour in the tracing frame.
    #[serde(skip)]
    pub colour: CaseColour,
    /// The object space its texture lies in (§5), shared by its members;
    /// None for world space (or no texture, or members without transforms).
    #[serde(skip)]
    pub frame: Option<ir::Frame>,
}

/// A material's colour as the shader evaluates it in a tracing frame whose
/// origin is `origin` in world space. Textures live in world space, p +
/// origin: the whole cells of origin / cell decide which colour is even,
/// and its fraction is a phase. Both are split off here in f64, so the
/// shader never adds the (possibly large) origin to p.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CaseColour {
    /// One colour.
    Solid(DVec3),
    /// checker(p − n_out·inset, size, phase, even, odd), p first mapped
    /// by `linear` where the texture lies in object space.
    Checker {
        /// The linear part of the map to the object's space, if any.
        linear: Option<glam::DMat3>,
        /// How far inside the surface it is evaluated (size · TEXTURE_INSET).
        inset: f64,
        /// Side of a cell.
        size: f64,
        /// The origin's fraction of a cell.
        phase: DVec3,
        /// The colours of the frame's even and odd cells.
        even: DVec3,
        /// See `even`.
        odd: DVec3,
    },
    /// stripes((p − n_out·inset)[axis], width, phase, even, odd), p first
    /// mapped by `linear` where the texture lies in object space.
    Stripes {
        /// The linear part of the map to the object's space, if any.
        linear: Option<glam::DMat3>,
        /// How far inside the surface it is evaluated (width · TEXTURE_INSET).
        inset: f64,
        /// 0, 1 or 2 for x, y or z.
        axis: usize,
        /// Thickness of a layer.
        width: f64,
        /// The origin's fraction of a layer along the axis.
        phase: f64,
        /// The colours of the frame's even and odd layers.
        even: DVec3,
        /// See `even`.
        odd: DVec3,
    },
}

impl CaseColour {
    /// The linear map to its texture's object space, if it has one.
    pub fn linear(&self) -> Option<glam::DMat3> {
        match *self {
            CaseColour::Checker { linear, .. } | CaseColour::Stripes { linear, .. } => linear,
            CaseColour::Solid(_) => None,
        }
    }

    /// `surface` seen from a frame with origin `origin`, its texture in the
    /// object space `frame` takes world points to (None: world space).
    /// There q = L·(p + origin) + offset = L·p + c: c takes origin's part.
    pub fn of(surface: &Surface, origin: DVec3, frame: Option<&ir::Frame>) -> CaseColour {
        let linear = frame.map(|f| f.linear);
        let origin = frame.map_or(origin, |f| f.point(origin));
        let split = |v: DVec3, cell: f64| {
            let cells = (v / cell).floor();
            let odd = (cells.x + cells.y + cells.z).rem_euclid(2.0) == 1.0;
            (v / cell - cells, odd)
        };
        let ordered = |a, b, odd: bool| if odd { (b, a) } else { (a, b) };
        match *surface {
            Surface::Solid(c) => CaseColour::Solid(c),
            Surface::Checker { a, b, size, .. } => {
                let (phase, odd) = split(origin, size);
                let (even, odd) = ordered(a, b, odd);
                CaseColour::Checker { linear, inset: size * TEXTURE_INSET, size, phase, even, odd }
            }
            Surface::Stripes { a, b, width, axis, .. } => {
                let mut along = DVec3::ZERO;
                along[axis] = origin[axis];
                let (phase, odd) = split(along, width);
                let (even, odd) = ordered(a, b, odd);
                CaseColour::Stripes { linear, inset: width * TEXTURE_INSET, axis, width, phase: phase[axis], even, odd }
            }
        }
    }
}

pub(super) fn decide(
    module: &ir::Module,
    inside_tests: &[bool],
    glass_shadows: bool,
    log: &mut Vec<PassEntry>,
) -> Shading {
    let mut cases: Vec<SurfaceCase> = Vec::new();
    let mut labels = Vec::with_capacity(module.objects.len());
    for (oi, object) in module.objects.iter().enumerate() {
        let material = &module.materials[object.material];
        // A texture in object space takes a case per object frame.
        let frame = object.texture_frame(material).copied();
        let k = match cases.iter().position(|c| c.material == object.material && c.frame == frame) {
            Some(k) => k,
            None => {
                let colour = CaseColour::of(&material.surface, module.origin, frame.as_ref());
                cases.push(SurfaceCase { material: object.material, members: Vec::new(), colour, frame });
                cases.len() - 1
            }
        };
        cases[k].members.push(oi);
        labels.push(k as u32 + 1);
    }
    let nested: Vec<usize> = (0..module.objects.len())
        .filter(|&oi| inside_tests[oi] && module.materials[module.objects[oi].material].terms.ior.is_some())
        .collect();
    let media: Vec<usize> = (0..cases.len())
        .filter(|&k| glass_shadows && module.materials[cases[k].material].terms.ior.is_some())
        .collect();
    log.push(PassEntry {
        pass: "shading",
        subject: format!("{} material{}", cases.len(), if cases.len() == 1 { "" } else { "s" }),
        decision: format!("one surface case each{}", match nested.len() {
            0 => String::new(),
            n => format!("; the index outside a dielectric tests the {n} dielectrics' interiors once per refraction"),
        }),
    });
    if !media.is_empty() {
        log.push(PassEntry {
            pass: "shading",
            subject: "shadow rays".into(),
            decision: format!(
                "cross the {} dielectric material{}, nearest first, dimmed by Fresnel and absorption (§4.4)",
                media.len(),
                if media.len() == 1 { "" } else { "s" }
            ),
        });
    }
    Shading { cases, labels, nested, media }
}
