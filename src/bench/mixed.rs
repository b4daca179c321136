//! Scenes of distinct objects for benchmarks: N objects of every shape kind
//! on a striped floor, each with its own rotation and scale, cut by slabs
//! and spheres, in mixed materials. Deterministic in its seed.
//!
//! The anchors' sphere scenes repeat one routine; these do not, so they
//! measure how the compile grows with the scene's variety and size.
//!
//! ```
//! let ron = quadray::bench::mixed_scene(12, 1);
//! let scene = quadray::scene::parse(&ron, "mixed_12.ron").unwrap();
//! assert_eq!(scene.objects.len(), 13); // the floor and 12 objects
//! ```

use std::fmt::Write;

/// The shape kinds, in the order objects cycle through them.
pub const MIXED_KINDS: [&str; 8] = [
    "ellipsoid",
    "sphere cut by a slab",
    "cylinder cut by a slab",
    "cone cut by a slab",
    "sphere cut by a sphere",
    "hyperboloid cut by a slab",
    "paraboloid cut by a slab",
    "sphere",
];

/// RON of a scene of `n` distinct objects (and a floor), 640×480,
/// max_bounces 2, two lights; the same `seed` gives the same text.
pub fn mixed_scene(n: usize, seed: u64) -> String {
    mixed_scene_at(n, seed, [0.0; 3])
}

/// [`mixed_scene`] moved by `offset`: camera, lights, floor and objects.
pub fn mixed_scene_at(n: usize, seed: u64, offset: [f64; 3]) -> String {
    let [ox, oy, oz] = offset;
    let mut rng = SplitMix(seed);
    let cols = ((n as f64 * 4.0 / 3.0).sqrt().ceil() as usize).max(1);
    let rows = n.div_ceil(cols).max(1);
    let spacing = 1.3;
    let (w, d) = (cols as f64 * spacing, rows as f64 * spacing);
    let mut s = String::new();
    let eye = (ox, oy + 0.55 * d.max(w) + 1.5, oz + 0.35 * d + 2.5);
    let look = (ox, oy, oz - 0.45 * d);
    writeln!(s, "// {n} distinct objects, seed {seed}: written by quadray::bench::mixed_scene.").unwrap();
    writeln!(s, "Scene(").unwrap();
    writeln!(
        s,
        "    camera: (eye: ({:.3}, {:.3}, {:.3}), look_at: ({:.3}, {:.3}, {:.3}), up: (0.0, 1.0, 0.0), fov_y: 50.0),",
        eye.0, eye.1, eye.2, look.0, look.1, look.2
    )
    .unwrap();
    writeln!(s, "    image: (width: 640, height: 480, samples: 1),").unwrap();
    writeln!(s, "    max_bounces: 2,").unwrap();
    writeln!(s, "    ambient: (0.08, 0.08, 0.1),").unwrap();
    writeln!(s, "    lights: [").unwrap();
    writeln!(
        s,
        "        Point(position: ({:.1}, {:.1}, {:.1}), color: (0.9, 0.9, 0.85)),",
        ox - 0.4 * w,
        oy + 2.0 * d,
        oz + 0.5 * d
    )
    .unwrap();
    writeln!(s, "        Directional(direction: (0.6, -1.0, -0.4), color: (0.3, 0.3, 0.35)),").unwrap();
    writeln!(s, "    ],").unwrap();
    writeln!(s, "    materials: {{").unwrap();
    writeln!(
        s,
        "        \"floor\": (texture: Stripes(a: (0.85, 0.85, 0.8), b: (0.25, 0.25, 0.3), width: 0.5, axis: X), diffuse: 0.9),"
    )
    .unwrap();
    writeln!(s, "        \"clay\": (color: (0.75, 0.4, 0.25), diffuse: 0.9, specular: 0.1, shininess: 10.0),").unwrap();
    writeln!(s, "        \"jade\": (color: (0.2, 0.6, 0.35), diffuse: 0.8, specular: 0.5, shininess: 60.0),").unwrap();
    writeln!(
        s,
        "        \"chrome\": (color: (0.9, 0.9, 0.9), diffuse: 0.1, specular: 0.8, shininess: 200.0, mirror: 0.8),"
    )
    .unwrap();
    writeln!(s, "    }},").unwrap();
    writeln!(s, "    objects: [").unwrap();
    writeln!(
        s,
        "        (name: \"floor\", material: \"floor\", shape: [Plane(normal: (0.0, 1.0, 0.0), offset: {oy:.3})]),"
    )
    .unwrap();
    let materials = ["clay", "jade", "chrome"];
    for i in 0..n {
        let (col, row) = (i % cols, i / cols);
        let x = ox + (col as f64 + 0.5) * spacing - 0.5 * w + rng.range(-0.15, 0.15);
        let z = oz - (row as f64 + 0.5) * spacing + rng.range(-0.15, 0.15);
        let rotate = (rng.range(-180.0, 180.0), rng.range(-180.0, 180.0), rng.range(-180.0, 180.0));
        let kind = i % MIXED_KINDS.len();
        // Spheres scale uniformly (they stay spheres); the rest do not.
        let scale = if matches!(kind, 1 | 4 | 7) {
            let k = rng.range(0.7, 1.1);
            (k, k, k)
        } else {
            (rng.range(0.6, 1.1), rng.range(0.6, 1.1), rng.range(0.6, 1.1))
        };
        // The cut that closes the shapes along their local y axis.
        const CUT: &str = "Slab(normal: (0.0, 1.0, 0.0), min: -0.4, max: 0.4)";
        let shape = match kind {
            0 => "Ellipsoid(center: (0.0, 0.0, 0.0), radii: (0.5, 0.35, 0.25))".to_string(),
            1 => format!(
                "Sphere(center: (0.0, 0.0, 0.0), radius: 0.45), Slab(normal: (0.0, 1.0, 0.0), min: {:.3}, max: 0.45)",
                rng.range(-0.4, 0.1)
            ),
            2 => format!("Cylinder(axis: Y, center: (0.0, 0.0, 0.0), radius: {:.3}), {CUT}", rng.range(0.2, 0.35)),
            3 => format!("Cone(axis: Y, apex: (0.0, 0.4, 0.0), half_angle: {:.1}), {CUT}", rng.range(18.0, 30.0)),
            4 => format!(
                "Sphere(center: (0.0, 0.0, 0.0), radius: 0.45), Sphere(center: ({:.3}, 0.0, 0.0), radius: 0.45)",
                rng.range(0.3, 0.5)
            ),
            5 => format!(
                "Hyperboloid(axis: Y, center: (0.0, 0.0, 0.0), radii: ({0:.3}, 0.3, {0:.3}), sheets: 1), {CUT}",
                rng.range(0.12, 0.2)
            ),
            6 => format!("Paraboloid(axis: Y, vertex: (0.0, -0.4, 0.0), focal: {:.3}), {CUT}", rng.range(0.03, 0.08)),
            _ => format!("Sphere(center: (0.0, 0.0, 0.0), radius: {:.3})", rng.range(0.3, 0.45)),
        };
        writeln!(
            s,
            "        (name: \"o{i}\", material: \"{}\", shape: [{shape}], transform: (scale: ({:.3}, {:.3}, {:.3}), rotate: ({:.1}, {:.1}, {:.1}), translate: ({x:.3}, {:.3}, {z:.3}))),",
            materials[(i + row) % materials.len()],
            scale.0,
            scale.1,
            scale.2,
            rotate.0,
            rotate.1,
            rotate.2,
            oy + 0.55,
        )
        .unwrap();
    }
    writeln!(s, "    ],").unwrap();
    writeln!(s, ")").unwrap();
    s
}

/// SplitMix64: a small, fixed pseudo-random sequence.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [lo, hi).
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}
