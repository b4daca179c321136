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
    let (tv, th) = (c.half_height, c.half_height * aspect);
    // A lens's ray from a point L of its disk (|L| <= r) through the plane
    // in focus at depth f is, at depth z, L·(1 − z/f) off the pinhole's: the
    // frustum's sides widen by r·|1 − z/f|. Each side stays concave in the
    // point, so "outside" stays convex and testing the box's corners holds.
    let (r, f) = c.lens.map_or((0.0, 1.0), |l| (l.radius, l.focal_distance));
    let blur = move |z: f64| r * (1.0 - z / f).abs();
    // Each plane as a function of the point's camera coordinates (x right,
    // y up, z forward), positive outside: the perspective frustum, or the
    // orthographic box's four sides.
    let planes: [&dyn Fn(f64, f64, f64) -> f64; 5] = match c.projection {
        ir::Projection::Perspective => [
            &|_, _, z| -z,
            &|x, _, z| x - z * th - blur(z),
            &|x, _, z| -x - z * th - blur(z),
            &|_, y, z| y - z * tv - blur(z),
            &|_, y, z| -y - z * tv - blur(z),
        ],
        ir::Projection::Orthographic => {
            [&|_, _, z| -z, &|x, _, _| x - th, &|x, _, _| -x - th, &|_, y, _| y - tv, &|_, y, _| -y - tv]
        }
    };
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

    fn camera(camera: &str) -> crate::ir::Module {
        let source = format!(
            r#"Scene(camera: ({camera}), materials: {{ "m": () }}, image: (width: 100, height: 100, samples: 4),
            objects: [(name: "ball", material: "m", shape: [Sphere(center: (0.0, 0.0, 0.0), radius: 1.0)])])"#
        );
        crate::lower::lower(&crate::scene::parse(&source, "t.ron").unwrap()).unwrap()
    }

    #[test]
    fn an_orthographic_view_sees_within_its_box_at_any_depth() {
        let ortho = |x: f64, z: f64| {
            super::sees_nothing(&camera(&format!(
                "eye: ({x}, 0.0, {z}), look_at: ({x}, 0.0, {}), projection: Orthographic(height: 4.0)",
                z - 1.0
            )))
        };
        // The view is 4 wide: the ball (radius 1) is in it up to x = 3 off.
        assert!(!ortho(0.0, 100.0) && !ortho(2.9, 3.0));
        assert!(ortho(3.1, 3.0), "beside the box");
        assert!(ortho(0.0, -2.0), "behind the view's plane");
    }

    #[test]
    fn a_lens_sees_past_its_pinhole_frustum() {
        // 90° view from 5 away, looking 7.5 aside: the ball's box, depths 4
        // to 6, lies 6.5 to 8.5 off the axis, past the pinhole's edge (at
        // most 6 off there). In focus at 0.5, a lens of radius 2 widens the
        // edge by 2·|1 − 4/0.5| = 14 or more at those depths.
        let at = "eye: (7.5, 0.0, 5.0), look_at: (7.5, 0.0, 0.0), fov_y: 90.0";
        assert!(super::sees_nothing(&camera(at)));
        assert!(!super::sees_nothing(&camera(&format!("{at}, aperture: 4.0, focal_distance: 0.5"))));
    }
}
