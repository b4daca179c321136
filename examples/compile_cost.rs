//! Calibration of the compile-cost model (`passes::cost`, docs/performance.md
//! "The compile-cost model"): for each scene, the model's estimate of the
//! inlined size and of the cold pipeline beside naga's count on the emitted
//! module and the measured cold pipeline creation, in one process, Mesa's
//! shader cache off. Ends with the least-squares fit of the cold pipeline
//! against the measured size and whether the shader walks a table (weighted
//! by 1/t², so every size counts alike), the curve `passes::cost` carries.
//!
//! `cargo run --release --example compile_cost [-- --quick] [SCENES...]`
//!
//! Without scenes: the catalogue, the anchors' sphere scenes, and the mixed
//! scenes of `quadray::bench::mixed_scene` (100, 300 and 1000 objects as
//! compiled, and 10 to 400 with `--table never`, which reaches 150,000
//! inlined expressions and takes minutes on lavapipe). `--quick` leaves out
//! the literal ones past 100 objects.

use quadray::CompileOptions;
use quadray::gpu::{Gpu, RenderSettings, time_render};
use quadray::passes::{PassOptions, TableChoice};

struct Case {
    name: String,
    source: String,
    table: TableChoice,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let quick = args.iter().any(|a| a == "--quick");
    args.retain(|a| a != "--quick");
    let mut cases = Vec::new();
    let read = |path: &str| -> Result<Case, std::io::Error> {
        let name = std::path::Path::new(path).file_name().unwrap_or_default().to_string_lossy().into_owned();
        Ok(Case { name, source: std::fs::read_to_string(path)?, table: TableChoice::Auto })
    };
    if args.is_empty() {
        let mut paths: Vec<String> = std::fs::read_dir("scenes")?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "ron"))
            .map(|p| p.display().to_string())
            .collect();
        paths.sort();
        for n in [30, 100, 300, 1000] {
            paths.push(format!("../shared/anchors/scenes/spheres_{n}.ron"));
        }
        for path in &paths {
            match read(path) {
                Ok(case) => cases.push(case),
                Err(e) => eprintln!("{path}: {e} (left out)"),
            }
        }
        for n in [100, 300, 1000] {
            let source = quadray::bench::mixed_scene(n, 1);
            cases.push(Case { name: format!("mixed_{n}"), source, table: TableChoice::Auto });
        }
        let literal: &[usize] = if quick { &[10, 30, 100] } else { &[10, 30, 100, 200, 400] };
        for &n in literal {
            let source = quadray::bench::mixed_scene(n, 1);
            cases.push(Case { name: format!("mixed_{n}"), source, table: TableChoice::Never });
        }
    } else {
        for path in &args {
            cases.push(read(path)?);
        }
    }
    // Safety: set before any thread exists, before the driver loads.
    unsafe { std::env::set_var("MESA_SHADER_CACHE_DISABLE", "true") };
    let gpu = Gpu::new(&Default::default())?;
    println!("Adapter: {}; Mesa's shader cache off (every pipeline cold).\n", gpu.describe());
    println!(
        "| scene | table | objects | routines | estimated size | measured size | predicted pipeline s | cold pipeline s | measured / predicted |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    let mut points = Vec::new();
    for case in &cases {
        let options = CompileOptions {
            // The pipeline does not depend on the size; the one frame
            // time_render runs is cheap at this one.
            width: Some(64),
            height: Some(48),
            passes: PassOptions { table: case.table, ..Default::default() },
            ..Default::default()
        };
        let compiled = quadray::compile_source(&case.source, &case.name, &options).map_err(|e| e.report())?;
        let k = &compiled.spec.kernel;
        let estimate = k.emitted();
        let measured =
            quadray::validate::inlined(&compiled.validated.module, &compiled.abi.entry_point).unwrap_or_default();
        let timed = time_render(&gpu, &compiled.validated.module, &compiled.abi, RenderSettings::default(), 0, 1)?;
        let seconds = timed.timing.pipeline_seconds;
        let routines = compiled.spec.table.as_ref().map_or(0, |t| t.groups.len())
            + (0..compiled.ir.objects.len())
                .filter(|&oi| compiled.spec.table.as_ref().is_none_or(|t| !t.holds(oi)))
                .count();
        println!(
            "| {} | {} | {} | {routines} | {} | {} | {:.3} | {seconds:.3} | {:.2} |",
            case.name,
            case.table.name(),
            compiled.ir.objects.len(),
            estimate.size,
            measured.expressions,
            estimate.pipeline_s,
            seconds / estimate.pipeline_s,
        );
        let table = if compiled.spec.table.is_some() { 1.0 } else { 0.0 };
        points.push(([1.0, measured.expressions as f64 / 1000.0, 0.0, table], seconds));
    }
    for p in &mut points {
        p.0[2] = p.0[1] * p.0[1];
    }
    let [a, b, c, d] = fit(&points);
    use quadray::passes::cost;
    println!(
        "\nFit, cold pipeline s against measured kexpr E (weights 1/t²): {a:.4} + {b:.5}·E + {c:.6}·E² + {d:.4} \
         with a table (passes::cost has {:.4} + {:.5}·E + {:.6}·E² + {:.4})",
        cost::SECONDS_FIXED,
        cost::SECONDS_PER_KEXPR,
        cost::SECONDS_PER_KEXPR_SQUARED,
        cost::SECONDS_WITH_TABLE,
    );
    Ok(())
}

/// Weighted least squares of t = x·c (weights 1/t²: the relative error
/// counts), by the normal equations and Gaussian elimination.
fn fit(points: &[([f64; 4], f64)]) -> [f64; 4] {
    const N: usize = 4;
    let mut m = [[0.0f64; N + 1]; N];
    for &(x, t) in points {
        let w = 1.0 / (t * t);
        for i in 0..N {
            for j in 0..N {
                m[i][j] += w * x[i] * x[j];
            }
            m[i][N] += w * x[i] * t;
        }
    }
    for col in 0..N {
        let pivot = (col..N).max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs())).unwrap();
        m.swap(col, pivot);
        for row in 0..N {
            if row != col && m[col][col] != 0.0 {
                let f = m[row][col] / m[col][col];
                for k in col..=N {
                    m[row][k] -= f * m[col][k];
                }
            }
        }
    }
    [0, 1, 2, 3].map(|i| if m[i][i] != 0.0 { m[i][N] / m[i][i] } else { 0.0 })
}
