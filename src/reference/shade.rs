//! Whitted shading (docs/semantics.md §4–§7), in f64.

use super::intersect::{Ray, contains_point, intersect, nearest};
use crate::ir::{Light, Material, Module, Surface};
use glam::DVec3;

/// Secondary rays start this far off the surface, relative to max(1, |p|∞):
/// the f64 counterpart of the shader's offset against self-intersection
/// (§8 counts it as an error, not as meaning).
pub const ORIGIN_OFFSET: f64 = 1e-9;

/// p moved along n by ORIGIN_OFFSET·max(1, |p|∞).
pub fn offset_origin(p: DVec3, n: DVec3) -> DVec3 {
    p + n * (ORIGIN_OFFSET * p.abs().max_element().max(1.0))
}

/// Exact unpolarised Fresnel reflectance for cos θᵢ = `cos_i` (>= 0) going
/// from index n1 into n2, and cos θₜ; under total internal reflection
/// (sin²θₜ > 1) the reflectance is 1 and there is no cos θₜ.
pub fn fresnel(cos_i: f64, n1: f64, n2: f64) -> (f64, Option<f64>) {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let eta = n1 / n2;
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i);
    if sin2_t > 1.0 || !sin2_t.is_finite() {
        return (1.0, None);
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let (ds, dp) = (n1 * cos_i + n2 * cos_t, n1 * cos_t + n2 * cos_i);
    if ds == 0.0 || dp == 0.0 {
        return (1.0, Some(cos_t)); // grazing: the limit of both ratios is ±1
    }
    let rs = (n1 * cos_i - n2 * cos_t) / ds;
    let rp = (n1 * cos_t - n2 * cos_i) / dp;
    (0.5 * (rs * rs + rp * rp), Some(cos_t))
}

/// The material colour C at p (§5); `n_out` is the unflipped outward
/// normal and `footprint` the boxes each texture is averaged over
/// ([`Footprint::POINT`]: the point value).
pub fn surface_color(surface: &Surface, p: DVec3, n_out: DVec3, footprint: &Footprint) -> DVec3 {
    let taps = f64::from(footprint.taps);
    // The boxes' centres: `step` apart, about q.
    let centres = |q: DVec3| (0..footprint.taps).map(move |i| q + footprint.step * (f64::from(i) - 0.5 * (taps - 1.0)));
    match *surface {
        Surface::Solid(c) => c,
        Surface::Checker { a, b, size, .. } => {
            let q = p - n_out * (size * crate::ir::TEXTURE_INSET);
            let k = footprint.w / size;
            let parity: f64 = centres(q)
                .map(|c| c / size)
                .map(|c| square_box(c.x, k.x) * square_box(c.y, k.y) * square_box(c.z, k.z))
                .sum();
            b.lerp(a, 0.5 + 0.5 * parity / taps)
        }
        Surface::Stripes { a, b, width, axis, .. } => {
            let q = p - n_out * (width * crate::ir::TEXTURE_INSET);
            let parity: f64 = centres(q).map(|c| square_box(c[axis] / width, footprint.w[axis] / width)).sum();
            b.lerp(a, 0.5 + 0.5 * parity / taps)
        }
    }
}

/// The square wave (−1)^⌊x⌋ averaged over [x − w/2, x + w/2] (§5): its
/// integral, the triangle wave T, differenced across the box over w; the
/// point value below w = 1e-3, as the shaders take it.
pub fn square_box(x: f64, w: f64) -> f64 {
    let point = if x.rem_euclid(2.0) < 1.0 { 1.0 } else { -1.0 };
    if w < 1e-3 {
        return point;
    }
    let integral = |y: f64| 1.0 - (1.0 - y.rem_euclid(2.0)).abs();
    (integral(x + 0.5 * w) - integral(x - 0.5 * w)) / w
}

/// Where a ray cone meets a surface, what a texture is averaged over (§5):
/// `taps` boxes of widths `w` along the world axes, centred `step` apart.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footprint {
    /// Each box's width along x, y and z.
    pub w: DVec3,
    /// From one box's centre to the next.
    pub step: DVec3,
    /// How many boxes, 1..=MAX_TAPS.
    pub taps: u32,
}

impl Footprint {
    /// The most boxes a footprint is split into.
    pub const MAX_TAPS: u32 = crate::ir::MAX_TEXTURE_TAPS;

    /// The hit point alone.
    pub const POINT: Footprint = Footprint { w: DVec3::ZERO, step: DVec3::ZERO, taps: 1 };

    /// The footprint in a space the linear map `m` takes world space to
    /// (§5): the boxes' centres and steps mapped, each box's widths those
    /// of the box bounding its mapped box, |m|·w.
    pub fn mapped(&self, m: &glam::DMat3) -> Footprint {
        let abs = glam::DMat3::from_cols(m.x_axis.abs(), m.y_axis.abs(), m.z_axis.abs());
        Footprint { w: abs * self.w, step: *m * self.step, taps: self.taps }
    }

    /// The footprint of a cone `width` across, for a ray along unit d
    /// meeting a surface of unit normal n: an ellipse `width` across the
    /// ray and width/|n·d| along it (|n·d| held at 1e-4 or more), cut along
    /// the ray into ⌈1/|n·d|⌉ parts (at most MAX_TAPS; one for width 0),
    /// each covered by the box bounding it.
    pub fn of(d: DVec3, n: DVec3, width: f64) -> Footprint {
        let across = n.cross(d);
        let sine = across.length();
        if sine < 1e-6 {
            let w = width * (DVec3::ONE - n * n).max(DVec3::ZERO).map(f64::sqrt);
            return Footprint { w, step: DVec3::ZERO, taps: 1 };
        }
        let u = across / sine;
        let v = n.cross(u);
        let c = n.dot(d).abs().max(1e-4);
        let taps = if width == 0.0 { 1.0 } else { (1.0 / c).ceil().min(f64::from(Self::MAX_TAPS)) };
        let part = width / c / taps;
        let w = (width * width * u * u + part * part * v * v).map(f64::sqrt);
        Footprint { w, step: v * part, taps: taps as u32 }
    }
}

/// The ior just outside dielectric object `k` at p (§6): that of the last
/// other dielectric object, in scene order, whose interior contains p, else 1.
pub fn outside_ior(module: &Module, k: usize, p: DVec3) -> f64 {
    outside_medium(module, k, p).and_then(|m| m.terms.ior).unwrap_or(1.0)
}

/// The material of the medium just outside object `k` at p (§6): the last
/// other dielectric object, in scene order, whose interior contains p; None
/// for the air around everything.
pub fn outside_medium(module: &Module, k: usize, p: DVec3) -> Option<&Material> {
    let mut medium = None;
    for (j, object) in module.objects.iter().enumerate() {
        let material = module.materials.get(object.material).filter(|m| m.terms.ior.is_some());
        if let Some(m) = material.filter(|_| j != k && contains_point(object, p)) {
            medium = Some(m);
        }
    }
    medium
}

/// (L, distance, light colour at p): L the unit direction from p toward
/// the light, and the length of its shadow ray (infinite for a directional
/// light); None where a spot light does not shine (outside its cone). A
/// cell of an area light shines from its point for light jitter `jitter`
/// (§4.5).
pub fn toward_light(light: &Light, p: DVec3, jitter: (f64, f64)) -> Option<(DVec3, f64, DVec3)> {
    match *light {
        Light::Point { color, .. } | Light::Cell { color, .. } => {
            let to = light.position(jitter).unwrap_or(p) - p;
            Some((to.normalize_or_zero(), to.length(), color))
        }
        Light::Directional { to_light, color } => Some((to_light, f64::INFINITY, color)),
        Light::Spot { position, axis, cos_cone, cos_hotspot, color } => {
            let to = position - p;
            let l = to.normalize_or_zero();
            let factor = Light::spot_factor(cos_cone, cos_hotspot, -l.dot(axis));
            (factor > 0.0).then(|| (l, to.length(), color * factor))
        }
    }
}

/// What a light does at p with shading normal N.
pub enum LightAt {
    /// N·L <= 0, or a spot light that does not shine at p.
    Behind,
    /// The shadow ray (from p offset along N) is blocked (§4.4).
    Blocked,
    /// It reaches p: (L, N·L, light colour ⊙ what the shadow ray let
    /// through, whether it crossed a dielectric on the way).
    Reaches(DVec3, f64, DVec3, bool),
}

/// Whether the light reaches p with shading normal N: N·L > 0 and the shadow
/// ray (from p offset along N) is not blocked; what it lets through.
pub fn light_at(module: &Module, light: &Light, p: DVec3, n: DVec3, jitter: (f64, f64)) -> LightAt {
    let Some((l, dist, color)) = toward_light(light, p, jitter) else {
        return LightAt::Behind; // a spot light's cone does not reach p
    };
    let n_dot_l = n.dot(l);
    if n_dot_l <= 0.0 {
        return LightAt::Behind;
    }
    let shadow = Ray { origin: offset_origin(p, n), dir: l };
    match through(module, &shadow, dist) {
        Shadow::Clear => LightAt::Reaches(l, n_dot_l, color, false),
        Shadow::Through(kept) => LightAt::Reaches(l, n_dot_l, color * kept, true),
        Shadow::Blocked => LightAt::Blocked,
    }
}

/// What a shadow ray meets on its way to the light (§4.4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shadow {
    /// No shadow caster.
    Clear,
    /// Dielectrics only: the share of each channel they let through.
    Through(DVec3),
    /// An opaque caster.
    Blocked,
}

/// The shadow ray's crossings of the shadow casters before `t_max`,
/// nearest first (§4.4): an opaque caster blocks it; a dielectric lets
/// through 1 − F at each crossing, F the Fresnel reflectance at the
/// straight ray's angle from the lower of §6's two indices into the
/// higher, and the medium before each crossing keeps exp(−σ·length) as
/// §4.3 has it for a path ray.
pub fn through(module: &Module, ray: &Ray, t_max: f64) -> Shadow {
    let mut kept = DVec3::ONE;
    let mut crossed = false;
    let mut last = 0.0;
    while let Some(hit) = nearest(module, ray, last, t_max, true) {
        let Some(material) = module.objects.get(hit.object).and_then(|o| module.materials.get(o.material)) else {
            return Shadow::Blocked;
        };
        let Some(eta) = material.terms.ior else {
            return Shadow::Blocked;
        };
        let p = ray.at(hit.t);
        let entering = hit.normal.dot(ray.dir) < 0.0;
        // From the lower index into the higher, at the straight ray's angle.
        let outside = outside_ior(module, hit.object, p);
        let (f, _) = fresnel(hit.normal.dot(ray.dir).abs(), outside.min(eta), outside.max(eta));
        let absorption = segment_absorption(module, hit.object, material, p, entering);
        kept *= (1.0 - f) * (-absorption * (hit.t - last)).exp();
        crossed = true;
        last = hit.t;
    }
    if crossed { Shadow::Through(kept) } else { Shadow::Clear }
}

/// The absorption per unit length of the medium a ray crossed to hit object
/// `k` (of `material`) at p (§4.3): the object it leaves, or the dielectric
/// around the one it enters. That search looks at every object, so it is
/// made only where some material absorbs (O(materials) to know).
fn segment_absorption(module: &Module, k: usize, material: &Material, p: DVec3, entering: bool) -> DVec3 {
    if !entering {
        material.terms.absorption
    } else if module.materials.iter().any(|m| m.terms.absorption != DVec3::ZERO) {
        outside_medium(module, k, p).map_or(DVec3::ZERO, |m| m.terms.absorption)
    } else {
        DVec3::ZERO
    }
}

/// Recursive Whitted tracer over one module.
#[derive(Debug, Clone, Copy)]
pub struct Tracer<'a> {
    /// The scene to trace; its `min_weight` prunes faint children (§7).
    pub module: &'a Module,
    /// Where the module's frame has its origin in world space, where
    /// textures are defined ([`crate::ir::Module::centred_on_eye`]).
    pub origin: DVec3,
    /// How fast a ray's cone widens per unit of path length
    /// ([`crate::ir::Image::cone_spread`]; 0: textures point sampled).
    pub spread: f64,
    /// The sample's point in each area light's cells (§4.5; (0.5, 0.5)
    /// their centres).
    pub jitter: (f64, f64),
}

impl Tracer<'_> {
    /// trace(ray, depth) of §4; `weight` is the product of the reflection,
    /// Fresnel and absorption factors on the path from the primary ray (1
    /// there), channel by channel; its largest channel prunes (§7). `width`
    /// its cone's width at the ray's origin (0 at the eye, §5); `marks`
    /// what the primary ray's tree has recorded so far (§3.1).
    pub fn trace(&self, ray: &Ray, depth: u32, weight: DVec3, width: f64, marks: &mut Marks) -> DVec3 {
        let module = self.module;
        let Some(hit) = intersect(module, ray, 0.0) else {
            return module.background;
        };
        let Some(material) = module.objects.get(hit.object).and_then(|o| module.materials.get(o.material)) else {
            return DVec3::ZERO; // not valid IR: every object names a material
        };
        marks.key = crate::ir::key_step(marks.key, hit.object as u32 + 1);
        let d = ray.dir;
        let p = ray.at(hit.t);
        let n_out = hit.normal;
        let entering = n_out.dot(d) < 0.0;
        let n = if entering { n_out } else { -n_out };
        // The cone's width at the hit; children start with it (§5).
        let width = width + self.spread * hit.t;
        let footprint = Footprint::of(d, n_out, width);
        let world = p + self.origin;
        let color = match module.objects[hit.object].texture_frame(material) {
            // In the object's own space: q = F(p − ε·n) = F(p) − ε·L·n (§5).
            Some(frame) => surface_color(
                &material.surface,
                frame.point(world),
                frame.linear * n_out,
                &footprint.mapped(&frame.linear),
            ),
            None => surface_color(&material.surface, world, n_out, &footprint),
        };
        let direct = self.direct(material, color, p, n, d, marks);
        let mut radiance = module.ambient * color + direct.light;
        // What the medium this ray crossed lets through (§4.3).
        let absorption = segment_absorption(module, hit.object, material, p, entering);
        let kept = if absorption == DVec3::ZERO { DVec3::ONE } else { (-absorption * hit.t).exp() };
        let weight = weight * kept;
        // The flat picture (§3.1): a primary hit's light with its texture at
        // its mean, less its light. A texture seen in a mirror or through
        // glass keeps its colour: a child's cone does not follow the
        // surface's curvature, so its filter is not trusted to average it.
        if depth == 0 {
            marks.flat += weight * (module.ambient + direct.diffuse) * (material.surface.mean() - color);
        }

        if depth >= module.max_bounces {
            return kept * radiance; // children would have depth > max_bounces
        }
        let cos_i = (-d.dot(n)).clamp(0.0, 1.0);
        let metal = material.terms.metal;
        let mut reflect_weight = DVec3::splat(material.terms.mirror);
        if metal != DVec3::ZERO {
            reflect_weight += metal + (DVec3::ONE - metal) * (1.0 - cos_i).powi(5);
        }
        let mut refracted = None;
        if let Some(eta) = material.terms.ior {
            let outside = outside_ior(module, hit.object, p);
            let (n1, n2) = if entering { (outside, eta) } else { (eta, outside) };
            let (f, cos_t) = fresnel(-d.dot(n), n1, n2);
            reflect_weight += DVec3::splat(f);
            if let Some(cos_t) = cos_t {
                let ratio = n1 / n2;
                let dir = (ratio * d + (ratio * cos_i - cos_t) * n).normalize_or_zero();
                refracted = Some((1.0 - f, Ray { origin: offset_origin(p, -n), dir }));
            }
        }
        // Mirror and Fresnel reflection follow the same ray: traced once.
        if reflect_weight.max_element() > 0.0 {
            let dir = (d - 2.0 * d.dot(n) * n).normalize_or_zero();
            let child = Ray { origin: offset_origin(p, n), dir };
            radiance += reflect_weight * self.child(&child, depth, weight * reflect_weight, width, marks);
        }
        match refracted {
            Some((w, child)) if w > 0.0 => {
                radiance += w * self.child(&child, depth, weight * w, width, marks);
            }
            _ => {}
        }
        kept * radiance
    }

    fn child(&self, ray: &Ray, depth: u32, weight: DVec3, width: f64, marks: &mut Marks) -> DVec3 {
        if weight.max_element() < self.module.min_weight {
            return DVec3::ZERO;
        }
        self.trace(ray, depth + 1, weight, width, marks)
    }

    /// Σ over visible lights of light ⊙ (diffuse·C·N·L + specular·(N·H)^shininess).
    fn direct(&self, material: &Material, color: DVec3, p: DVec3, n: DVec3, d: DVec3, marks: &mut Marks) -> Direct {
        let mut sum = DVec3::ZERO;
        let mut diffuse = DVec3::ZERO;
        for (i, light) in self.module.lights.iter().enumerate() {
            let (l, n_dot_l, light_color) = match light_at(self.module, light, p, n, self.jitter) {
                LightAt::Reaches(l, n_dot_l, color, crossed) => {
                    if crossed {
                        marks.key = crate::ir::key_step(marks.key, i as u32 | 3 << 30);
                    }
                    (l, n_dot_l, color)
                }
                LightAt::Blocked => {
                    marks.key = crate::ir::key_step(marks.key, i as u32 | 1 << 31);
                    continue;
                }
                LightAt::Behind => continue,
            };
            let n_dot_h = n.dot((l - d).normalize_or_zero());
            let highlight =
                if n_dot_h > 0.0 { material.terms.specular * n_dot_h.powf(material.terms.shininess) } else { 0.0 };
            sum += light_color * (material.terms.diffuse * n_dot_l * color + DVec3::splat(highlight));
            diffuse += light_color * (material.terms.diffuse * n_dot_l);
        }
        Direct { light: sum, diffuse }
    }
}

/// What a primary ray's tree records besides its colour (§3.1).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Marks {
    /// Its discontinuity key so far, stepped by each hit and each light
    /// found blocked there.
    pub key: u32,
    /// What its flat picture (its primary hit's texture at its mean) adds
    /// to its colour.
    pub flat: DVec3,
}

/// A hit's direct light, and the part of it a texture's colour scales.
struct Direct {
    /// Σ light ⊙ (diffuse·C·N·L + highlight).
    light: DVec3,
    /// Σ light · diffuse·N·L: `light`'s factor of C.
    diffuse: DVec3,
}
