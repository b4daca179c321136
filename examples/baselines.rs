//! quadray against the baselines on the anchors' lens scene
//! (`../shared/anchors/lens_diffuse.ron`, primary + shadow + diffuse,
//! 1280×960): the anchors' plain competent generic shader, quadray's own
//! `--generic` shader and the compiled shader, side by side in one process,
//! in rounds (each renderer once per round), frame time by timestamps.
//!
//! `cargo run --release --example baselines [-- ANCHORS_DIR]`

use quadray::CompileOptions;
use quadray::bench::{BenchOptions, time_generic};
use quadray::gpu::{Dispatch, Gpu, RenderSettings, time_dispatch, time_render};

const ROUNDS: usize = 5;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let anchors = std::env::args().nth(1).unwrap_or_else(|| "../shared/anchors".into());
    let dir = std::path::Path::new(&anchors);
    let gpu = Gpu::new(&Default::default())?;
    let competent_src = std::fs::read_to_string(dir.join("generic_competent.wgsl"))?;
    let quads = std::fs::read(dir.join("generic_competent.quads.bin"))?;
    let ranges = std::fs::read(dir.join("generic_competent.ranges.bin"))?;
    let competent = quadray::validate::validate(&competent_src, "generic_competent.wgsl").map_err(|e| e.rendered)?;
    let scene = std::fs::read_to_string(dir.join("lens_diffuse.ron"))?;
    let compiled =
        quadray::compile_source(&scene, "lens_diffuse.ron", &CompileOptions::default()).map_err(|e| e.report())?;
    let (w, h) = (compiled.abi.width, compiled.abi.height);
    println!(
        "Adapter: {}; lens_diffuse.ron at {w}×{h}; per round each renderer: pipeline, one dispatch dropped, median of 5; the table: median over {ROUNDS} rounds.\n",
        gpu.describe()
    );

    let inputs = [(1, quads.as_slice()), (2, ranges.as_slice())];
    let dispatch = Dispatch {
        entry_point: "main",
        inputs: &inputs,
        output_binding: 0,
        output_len: (w * h * 4) as usize,
        workgroups: [w.div_ceil(8), h.div_ceil(8), 1],
    };
    let bench = BenchOptions { width: w, height: h, runs: 5, warmup: 0 };
    let (mut a, mut b, mut c) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..ROUNDS {
        a.push(time_dispatch(&gpu, &competent.module, &dispatch, 0, 5)?.0.median());
        b.push(time_generic(&gpu, &compiled.ir, RenderSettings::default(), bench)?.timing.median());
        c.push(
            time_render(&gpu, &compiled.validated.module, &compiled.abi, RenderSettings::default(), 1, 5)?
                .timing
                .median(),
        );
    }
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (a, b, c) = (median(a), median(b), median(c));
    println!("| shader | frame ms | against the compiled shader |");
    println!("|---|---|---|");
    println!("| anchors' generic_competent.wgsl | {:.1} | {:.1}× |", a * 1e3, a / c);
    println!("| quadray --generic | {:.1} | {:.1}× |", b * 1e3, b / c);
    println!("| quadray compiled | {:.1} | 1.0× |", c * 1e3);
    Ok(())
}
