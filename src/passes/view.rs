//! View: whether the camera can see any object at all, for a warning. An
//! object is out of view when its box lies wholly outside one plane of the
//! view frustum (behind the eye, or past a side); an unbounded object
//! counts as seen. Conservative: an object this calls unseen is unseen.

use crate::ir;

/// Whether no object of `module` can appear in its picture (and there is
/// at least one object).
pub fn sees_nothing(module: &ir::Module) -> bool {
    let c = &module.camera;
    let aspect = f64::from(module.image.width) / f64::from(module.image.height.max(1));
    let (tv, th) = (c.tan_half_fov, c.tan_half_fov * aspect);
    // Each plane as a function of the point's camera coordinates (x right,
    // y up, z forward), positive outside.
    let planes: [&dyn Fn(f64, f64, f64) -> f64; 5] =
        [&|_, _, z| -z, &|x, _, z| x - z * th, &|x, _, z| -x - z * th, &|_, y, z| y - z * tv, &|_, y, z| -y - z * tv];
    let unseen = |o: &ir::Object| {
        let Some(b) = super::object_box(o) else { return false };
        let corners: Vec<(f64, f64, f64)> = (0..8)
            .map(|i| {
                let p = glam::DVec3::new(
                    if i & 1 == 0 { b.min[0] } else { b.max[0] },
                    if i & 2 == 0 { b.min[1] } else { b.max[1] },
                    if i & 4 == 0 { b.min[2] } else { b.max[2] },
                ) - c.eye;
                (p.dot(c.right), p.dot(c.up), p.dot(c.forward))
            })
            .collect();
        planes.iter().any(|plane| corners.iter().all(|&(x, y, z)| plane(x, y, z) > 0.0))
    };
    !module.objects.is_empty() && module.objects.iter().all(unseen)
}

#[cfg(test)]
mod tests {
    fn module(look_at: &str) -> crate::ir::Module {
        let source = format!(
            r#"Scene(camera: (eye: (0.0, 0.0, 5.0), look_at: {look_at}), materials: {{ "m": () }},
            objects: [(name: "ball", material: "m", shape: [Sphere(center: (0.0, 0.0, 0.0), radius: 1.0)])])"#
        );
        crate::lower::lower(&crate::scene::parse(&source, "t.ron").unwrap()).unwrap()
    }

    #[test]
    fn a_ball_ahead_is_seen_and_one_behind_or_aside_is_not() {
        assert!(!super::sees_nothing(&module("(0.0, 0.0, 0.0)")));
        assert!(super::sees_nothing(&module("(0.0, 0.0, 10.0)")), "behind the eye");
        assert!(super::sees_nothing(&module("(20.0, 0.0, 5.0)")), "looking along +x");
        // At the edge of the 40° view: the ball's rim is still in it.
        assert!(!super::sees_nothing(&module("(2.2, 0.0, 0.0)")));
    }
}
