use super::{Failure, adapter_line, progress_bar, read_input};
use crate::plot::plot;
use quadray::bench::{BenchOptions, Built, CSV_HEADER, IdCache, PartialCsv, Row, converged_reference, measure, sweep};
use quadray::gpu::{AdapterChoice, Gpu};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, PoisonError};

#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// Scenes to measure (default: every scene in scenes/).
    pub scenes: Vec<PathBuf>,
    /// Ten settings at 160×120: all of scenes/ in about a minute and a half on lavapipe (every pipeline cold).
    #[arg(long)]
    pub quick: bool,
    /// Where bench.csv, bench.md and bench.png go (default bench-out/).
    #[arg(short, long, default_value = "bench-out")]
    pub output: PathBuf,
    /// Image width (default 320, or 160 with --quick).
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height (default 240, or 120 with --quick).
    #[arg(long)]
    pub height: Option<u32>,
    /// Measured frames per setting, after 1 warm-up frame.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..=1000))]
    pub runs: u64,
    /// Use the adapter whose name contains this.
    #[arg(long)]
    pub adapter: Option<String>,
}

pub fn run(args: BenchArgs) -> Result<(), Failure> {
    let scenes = if args.scenes.is_empty() { catalogue()? } else { args.scenes.clone() };
    let sources = scenes.iter().map(|p| Ok((p.clone(), read_input(p)?))).collect::<Result<Vec<_>, Failure>>()?;
    std::fs::create_dir_all(&args.output)
        .map_err(|e| Failure::bad_input(format!("cannot create {}: {e}", args.output.display())))?;
    let (width, height) = if args.quick { (160, 120) } else { (320, 240) };
    let options = BenchOptions {
        width: args.width.unwrap_or(width),
        height: args.height.unwrap_or(height),
        runs: args.runs as usize,
        // Pipeline creation already ran one dispatch; one frame more warms
        // the caches.
        warmup: 1,
    };
    // Every row's pipeline is built cold, as a user's after an edit, unless
    // its shader repeats an earlier row's (the row says which).
    let _cache = super::ColdShaderCache::new(args.output.join("cache").join("mesa-shaders"))?;
    let gpu = Gpu::new(&AdapterChoice { name: args.adapter.clone() }).map_err(Failure::runtime)?;
    let header = header(&gpu, options);
    let settings = sweep(args.quick);

    // Rows go to bench.csv.partial as they finish; only a complete run
    // replaces the previous bench.csv. The mutex lets Ctrl-C wait for a row
    // being written, so a half row never lands.
    let partial = PartialCsv::path(&args.output);
    let io = |e: std::io::Error| Failure::runtime(format!("{}: {e}", partial.display()));
    let csv = PartialCsv::create(&args.output, &header, CSV_HEADER).map_err(io)?;
    let csv = Arc::new(Mutex::new(Some(csv)));

    let bar = progress_bar(sources.len() * (settings.len() + 1));
    let total_rows = sources.len() * settings.len();
    let (handler_csv, handler_bar) = (Arc::clone(&csv), bar.clone());
    if let Err(e) = ctrlc::set_handler(move || interrupted(&handler_csv, &handler_bar, total_rows)) {
        eprintln!("note: cannot catch Ctrl-C ({e}); an interrupted run leaves its rows in {}", partial.display());
    }
    let cache = args.output.join("cache");
    let mut rows = Vec::new();
    let mut built = Built::default();
    for (path, source) in &sources {
        let name = path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
        bar.set_message(format!("{name}: converged reference"));
        let reference = converged_reference(source, &name, options.width, options.height, &cache)?;
        bar.inc(1);
        let mut ids = IdCache::default();
        for setting in &settings {
            bar.set_message(format!("{name}: {}", setting.label));
            let row = match measure(&gpu, &name, source, setting, options, &reference, &mut ids, &mut built) {
                Ok(row) => row,
                // A setting the scene cannot be rendered right with, or one
                // it refuses (the scene itself compiled for its reference:
                // adaptive with a lens): said, not measured.
                Err(
                    e @ (quadray::Error::Kernel(_) | quadray::Error::RaysCut { .. } | quadray::Error::Lower { .. }),
                ) => {
                    // Through stderr, not the bar: a hidden bar (no terminal) drops its lines.
                    bar.suspend(|| eprintln!("{name}, {}: not measured: {e}", setting.label));
                    bar.inc(1);
                    continue;
                }
                Err(e) => return Err(e.into()),
            };
            if let Some(csv) = lock(&csv).as_mut() {
                csv.push(&row.csv()).map_err(io)?;
            }
            rows.push(row);
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    let finished = lock(&csv).take().map(PartialCsv::finish);
    let csv_path = match finished {
        Some(Ok(path)) => path,
        Some(Err(e)) => return Err(Failure::runtime(format!("{}: {e}", args.output.join("bench.csv").display()))),
        // Ctrl-C took it and is ending the process (it keeps the lock until
        // then, so this is not reached).
        None => loop {
            std::thread::park();
        },
    };

    let table = markdown(&header, &rows);
    print!("{table}");
    write(&args.output.join("bench.md"), table.as_bytes())?;
    let title = format!("quadray bench, {}×{} on {}", options.width, options.height, gpu.info.name);
    let png = plot(&rows, &title).map_err(Failure::runtime)?;
    write(&args.output.join("bench.png"), &png)?;
    eprintln!("wrote {}, bench.md and bench.png in {}", csv_path.display(), args.output.display());
    Ok(())
}

fn lock<T>(mutex: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    mutex.lock().unwrap_or_else(PoisonError::into_inner)
}

/// The Ctrl-C handler: waits for a row being written, keeps the rows under
/// a name that is not bench.csv, says where, and exits with 130.
fn interrupted(csv: &Mutex<Option<PartialCsv>>, bar: &indicatif::ProgressBar, total_rows: usize) {
    // Held until exit, so no row is written after the file is renamed.
    let mut guard = lock(csv);
    bar.abandon();
    match guard.take() {
        Some(partial) => {
            let rows = partial.rows();
            match partial.interrupt() {
                Ok(path) => eprintln!(
                    "interrupted: kept {rows} of {total_rows} rows in {}; the previous bench.csv, if any, is untouched",
                    path.display()
                ),
                Err(e) => eprintln!("interrupted: the {rows} rows written stay in bench.csv.partial ({e})"),
            }
        }
        None => eprintln!("interrupted after bench.csv was written; bench.md and bench.png may be from an earlier run"),
    }
    exit_now(130);
}

/// Ends the process without exit()'s atexit handlers: the main thread may be
/// inside the driver (compiling a pipeline), whose handlers would tear down
/// state it is using.
fn exit_now(code: i32) -> ! {
    #[cfg(unix)]
    // SAFETY: _exit only ends the process; every file was written and closed above.
    unsafe {
        libc::_exit(code)
    }
    #[cfg(not(unix))]
    std::process::exit(code)
}

fn write(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    quadray::image_io::write_atomic(path, bytes)
        .map_err(|e| Failure::runtime(format!("cannot write {}: {e}", path.display())))
}

fn catalogue() -> Result<Vec<PathBuf>, Failure> {
    quadray::scene::files("scenes".as_ref())
        .map_err(|e| Failure::bad_input(format!("scenes/: {e} (name scenes to bench)")))
}

/// What every output starts with, so results from two machines are never confused.
fn header(gpu: &Gpu, options: BenchOptions) -> String {
    let revision = std::process::Command::new("git")
        .args(["rev-parse", "--short", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map_or("unknown".to_string(), |o| String::from_utf8_lossy(&o.stdout).trim().to_string());
    let cpus = std::thread::available_parallelism().map_or(0, |n| n.get());
    format!(
        "{}\nCPUs: {cpus}\nquadray {} (git {revision})\ndate: {}\n\
         image: {}×{}; GPU time: median of {} frames after {} warm-up frame(s)\n\
         pipelines: built in an empty Mesa shader cache (cold) unless a row's shader repeats an earlier row's (warm)\n\
         error: against the f64 CPU reference at 12 bounces and 16×16 jittered strata (256 samples), 64×64 (4,096) where a pixel's \
         estimated error passes 0.1 levels, rays below weight 1e-4 not traced; \
         id mismatch n/a for --generic (no id AOV)\n",
        adapter_line(gpu),
        env!("CARGO_PKG_VERSION"),
        utc_now(),
        options.width,
        options.height,
        options.runs,
        options.warmup
    )
}

/// The current UTC time as YYYY-MM-DD HH:MM:SS.
fn utc_now() -> String {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs()) as i64;
    let (days, rest) = (secs.div_euclid(86400), secs.rem_euclid(86400));
    // Civil date from days since 1970-01-01 (Howard Hinnant's algorithm).
    let z = days + 719468;
    let era = z.div_euclid(146097);
    let doe = z - era * 146097;
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02} {:02}:{:02}:{:02} UTC", rest / 3600, rest % 3600 / 60, rest % 60)
}

fn markdown(header: &str, rows: &[Row]) -> String {
    let mut out = String::new();
    for line in header.lines() {
        out.push_str(&format!("{line}  \n"));
    }
    out.push_str("\n| scene | setting | kernel | table | GPU ms (median) | spread ms | vs base | codegen ms | naga ms | pipeline ms | RMSE (1/255) | PSNR dB | mean FLIP | id mismatch |\n");
    out.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for row in rows {
        let base =
            rows.iter().find(|r| r.scene == row.scene && r.setting == "base").map_or(f64::NAN, |b| b.gpu_median_s);
        out.push_str(&format!(
            "| {} | {} | {} | {} | {:.2} | {:.2}–{:.2} | {:.2}× | {:.2} | {:.2} | {:.0} ({}) | {:.3} | {:.1} | {:.4} | {} |\n",
            row.scene,
            row.setting,
            row.kernel,
            row.table,
            row.gpu_median_s * 1e3,
            row.gpu_min_s * 1e3,
            row.gpu_max_s * 1e3,
            row.gpu_median_s / base,
            row.codegen_s * 1e3,
            row.validate_s * 1e3,
            row.pipeline_s * 1e3,
            row.pipeline,
            row.rmse * 255.0,
            row.psnr,
            row.flip,
            row.id_mismatch.map_or("n/a".to_string(), |m| format!("{:.3}%", m * 100.0))
        ));
    }
    out
}
