//! The primary ray's direction, component by component, in pixel units.
//!
//! Each component of the unnormalised direction forward + x·right + y·up
//! (§3) is a linear function of the sample's pixel position (X, Y):
//! d_k = α·X + β·Y + γ. Formed in f32 from x and y, it cancels where it is
//! near zero: a floor's normal component at its horizon, where the plane's
//! hit t = −f(eye)/(n·d) then loses most of its digits. Written about a
//! point (X₀, Y₀) of its zero line instead, d_k = α·(X − X₀) + β·(Y − Y₀),
//! the differences are exact in f32 (an integer pixel less an integer, a
//! sample offset less a fraction), so the component keeps its relative
//! precision however small it is. The point is worked out here in f64.

use crate::ir;

/// One component: `value` + α·(X − X₀) + β·(Y − Y₀), X₀ and Y₀ each split
/// into an integer and a fraction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Component {
    /// ∂d_k/∂X.
    pub alpha: f64,
    /// ∂d_k/∂Y.
    pub beta: f64,
    /// X₀ = `x0.0` + `x0.1`, the integer and the fraction.
    pub x0: (f64, f64),
    /// Y₀, likewise.
    pub y0: (f64, f64),
    /// The component at (X₀, Y₀): 0 where its zero line crosses or nears
    /// the image; else (the component has no zero near the picture) its
    /// value at the image's centre.
    pub value: f64,
}

/// The three components of the primary ray's direction, x, y and z.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrimaryRay {
    /// Per component of the direction.
    pub components: [Component; 3],
}

/// Where the primary rays start (§3.2): what the entry point computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Rays {
    /// All at the eye: a pinhole, or a lens seen through one sample a pixel
    /// (its centre) or in an AOV (the pixel centre).
    Pinhole,
    /// Across the view's plane, all along forward.
    Orthographic,
    /// Each sample from its own point of the lens.
    Lens,
}

/// The primary rays of `module`'s camera, for a shader writing `aov`.
pub fn rays(module: &ir::Module, aov: Option<crate::abi::Aov>) -> Rays {
    let cam = &module.camera;
    match (cam.projection, cam.lens) {
        (ir::Projection::Orthographic, _) => Rays::Orthographic,
        (ir::Projection::Perspective, Some(_)) if module.image.samples > 1 && aov.is_none() => Rays::Lens,
        (ir::Projection::Perspective, _) => Rays::Pinhole,
    }
}

/// What [`rays`] decided, for `inspect`.
pub(super) fn log_rays(rays: Rays, module: &ir::Module, log: &mut Vec<super::PassEntry>) {
    let decision = match (rays, module.camera.lens) {
        (Rays::Orthographic, _) => "orthographic: each from its point of the view's plane".to_string(),
        (Rays::Lens, _) => format!("thin lens: each of the {} samples from its own lens point", module.image.samples),
        (Rays::Pinhole, Some(_)) => "from the eye: the lens's centre (one sample a pixel, or an AOV)".to_string(),
        (Rays::Pinhole, None) => "from the eye (a pinhole)".to_string(),
    };
    log.push(super::PassEntry { pass: "primary", subject: "rays".into(), decision });
}

/// What [`primary_ray`] decided, one line per component, for `inspect`.
pub(super) fn log(ray: &PrimaryRay, log: &mut Vec<super::PassEntry>) {
    for (axis, c) in ["x", "y", "z"].into_iter().zip(&ray.components) {
        let at = |(whole, fraction): (f64, f64)| whole + fraction;
        let decision = if c.value != 0.0 {
            "no zero near the picture: about its centre".to_string()
        } else if c.alpha == 0.0 {
            format!("zero on row {:.4}: written about it", at(c.y0))
        } else if c.beta == 0.0 {
            format!("zero on column {:.4}: written about it", at(c.x0))
        } else {
            format!("zero through pixel ({:.4}, {:.4}): written about it", at(c.x0), at(c.y0))
        };
        log.push(super::PassEntry { pass: "primary", subject: format!("direction {axis}"), decision });
    }
}

/// The primary ray of `module`'s camera and image.
pub fn primary_ray(module: &ir::Module) -> PrimaryRay {
    let cam = &module.camera;
    let (w, h) = (f64::from(module.image.width.max(1)), f64::from(module.image.height.max(1)));
    let right = cam.right * (cam.half_height * w / h);
    let up = cam.up * cam.half_height;
    // x = 2X/W − 1 and y = 1 − 2Y/H.
    let alpha = right * (2.0 / w);
    let beta = up * (-2.0 / h);
    let gamma = cam.forward - right + up;
    let centre = (w / 2.0, h / 2.0);
    let split = |v: f64| (v.round(), v - v.round());
    let components = std::array::from_fn(|k| {
        let (a, b, g) = (alpha[k], beta[k], gamma[k]);
        let at_centre = a * centre.0 + b * centre.1 + g;
        let norm2 = a * a + b * b;
        // The zero line's point nearest the centre, when it is near the picture.
        let step = if norm2 > 0.0 { at_centre / norm2 } else { f64::INFINITY };
        let (x0, y0) = (centre.0 - step * a, centre.1 - step * b);
        let near = (x0 - centre.0).abs() <= 2.0 * w && (y0 - centre.1).abs() <= 2.0 * h;
        if near {
            Component { alpha: a, beta: b, x0: split(x0), y0: split(y0), value: 0.0 }
        } else {
            Component { alpha: a, beta: b, x0: split(centre.0), y0: split(centre.1), value: at_centre }
        }
    });
    PrimaryRay { components }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    fn module(eye: DVec3, look_at: DVec3) -> ir::Module {
        let source = format!(
            "Scene(camera: (eye: ({}, {}, {}), look_at: ({}, {}, {})), image: (samples: 1, width: 640, height: 480))",
            eye.x, eye.y, eye.z, look_at.x, look_at.y, look_at.z
        );
        crate::lower::lower(&crate::scene::parse(&source, "t.ron").unwrap()).unwrap()
    }

    /// Each component, evaluated as the shader does, is the direction of §3
    /// at every corner and at the centre.
    #[test]
    fn components_are_the_direction_of_the_semantics() {
        let m = module(DVec3::new(0.3, 2.4, 6.5), DVec3::new(0.0, 1.0, 0.0));
        let ray = primary_ray(&m);
        for (x, y) in [(0.0, 0.0), (640.0, 0.0), (0.0, 480.0), (640.0, 480.0), (320.5, 240.5)] {
            let cam = &m.camera;
            let (u, v) =
                ((x / 640.0 * 2.0 - 1.0) * cam.half_height * 640.0 / 480.0, (1.0 - y / 480.0 * 2.0) * cam.half_height);
            let d = cam.forward + u * cam.right + v * cam.up;
            for (k, c) in ray.components.iter().enumerate() {
                let got = c.value + c.alpha * ((x - c.x0.0) - c.x0.1) + c.beta * ((y - c.y0.0) - c.y0.1);
                assert!((got - d[k]).abs() < 1e-12, "component {k} at ({x}, {y}): {got} against {}", d[k]);
            }
        }
    }

    /// A camera looking down at a floor: the y component vanishes on the
    /// horizon, inside the picture, so it is written about that row; x
    /// (zero on the middle column) likewise; z never vanishes.
    #[test]
    fn the_horizon_is_a_zero_line() {
        let ray = primary_ray(&module(DVec3::new(0.0, 2.4, 6.5), DVec3::new(0.0, 1.0, 0.0)));
        let [x, y, z] = ray.components;
        assert_eq!((y.value, y.alpha), (0.0, 0.0));
        // tan(atan(1.4/6.5)) / tan(20°) of the half height below the top.
        let expected = 240.0 * (1.0 - (1.4f64 / 6.5) / 20f64.to_radians().tan());
        assert!((y.y0.0 + y.y0.1 - expected).abs() < 1e-9, "{:?} against {expected}", y.y0);
        assert_eq!((x.value, x.x0), (0.0, (320.0, 0.0)));
        assert!(z.value < 0.0);
    }
}
