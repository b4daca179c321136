use super::{Failure, adapter_line, check_output, progress_bar, read_input};
use quadray::gpu::{AdapterChoice, Gpu};
use quadray::stress::{MARKDOWN_HEADER, Reference, markdown_row, measure, variants};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct StressArgs {
    /// Scenes to measure (default: every scene in scenes/stress/).
    pub scenes: Vec<PathBuf>,
    /// 161×121 instead of 321×241.
    #[arg(long)]
    pub quick: bool,
    /// Also write the table to this markdown file.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Where each scene's pictures go, one PNG per scene and numerics
    /// (default: TABLE-pictures/ beside the -o table, else stress-pictures/).
    #[arg(long)]
    pub pictures: Option<PathBuf>,
    /// Use the adapter whose name contains this.
    #[arg(long)]
    pub adapter: Option<String>,
}

/// Renders every stress scene with each numerics variant, compares each with
/// the f64 reference and prints the table; exit 1 if any output is non-finite.
pub fn run(args: StressArgs) -> Result<(), Failure> {
    let scenes = if args.scenes.is_empty() {
        quadray::scene::files("scenes/stress".as_ref())
            .map_err(|e| Failure::bad_input(format!("scenes/stress/: {e} (name the scenes to measure)")))?
    } else {
        args.scenes.clone()
    };
    if let Some(output) = &args.output {
        check_output(output, &scenes.iter().map(|p| p.as_path()).collect::<Vec<_>>(), None)?;
    }
    let sources = scenes.iter().map(|p| Ok((p.clone(), read_input(p)?))).collect::<Result<Vec<_>, Failure>>()?;
    let pictures = args.pictures.clone().unwrap_or_else(|| match &args.output {
        Some(table) => {
            let stem = table.file_stem().map_or_else(|| "stress".into(), |s| s.to_string_lossy().into_owned());
            table.with_file_name(format!("{stem}-pictures"))
        }
        None => PathBuf::from("stress-pictures"),
    });
    std::fs::create_dir_all(&pictures)
        .map_err(|e| Failure::bad_input(format!("cannot create {}: {e}", pictures.display())))?;
    // The table links each picture relative to the table's own folder.
    let table_dir = args.output.as_ref().and_then(|t| t.parent()).map(std::path::Path::to_path_buf).unwrap_or_default();
    let link_base = pictures.strip_prefix(&table_dir).map_or_else(|_| pictures.clone(), std::path::Path::to_path_buf);
    // Odd, so that a pixel centre lies on the optical axis, where cone_apex
    // and cylinder_axis aim their centre rays.
    let (width, height) = if args.quick { (161, 121) } else { (321, 241) };
    let gpu = Gpu::new(&AdapterChoice { name: args.adapter.clone() }).map_err(Failure::runtime)?;
    let variants = variants();

    let bar = progress_bar(sources.len() * (variants.len() + 1));
    let mut table = format!(
        "{}; quadray {}  \n{width}×{height}, the scenes' own samples and bounces\n\n{MARKDOWN_HEADER}",
        adapter_line(&gpu),
        env!("CARGO_PKG_VERSION"),
    );
    let mut non_finite = Vec::new();
    for (path, source) in &sources {
        let name = path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
        bar.set_message(format!("{name}: f64 reference"));
        let reference = Reference::new(source, &path.display().to_string(), width, height)?;
        bar.inc(1);
        for &variant in &variants {
            bar.set_message(format!("{name}: {}", variant.label));
            let (mut row, picture) = measure(&gpu, source, &path.display().to_string(), variant, &reference)?;
            row.scene = name.clone();
            let stem = path.file_stem().map_or_else(|| name.clone(), |s| s.to_string_lossy().into_owned());
            let file = format!("{stem}.{}.png", slug(variant.label));
            let mut png = Vec::new();
            picture
                .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
                .map_err(|e| Failure::runtime(format!("{file}: {e}")))?;
            let target = pictures.join(&file);
            quadray::image_io::write_atomic(&target, &png)
                .map_err(|e| Failure::runtime(format!("cannot write {}: {e}", target.display())))?;
            if row.non_finite > 0 {
                non_finite.push(format!("{name} ({}): {} values", row.variant, row.non_finite));
            }
            table.push_str(&markdown_row(&row, &link_base.join(&file).display().to_string()));
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    print!("{table}");
    eprintln!(
        "pictures in {}: each the GPU's image | its error ×16 (magenta: another object hit) | acne red, leaks blue",
        pictures.display()
    );
    if let Some(output) = &args.output {
        quadray::image_io::write_atomic(output, table.as_bytes())
            .map_err(|e| Failure::runtime(format!("cannot write {}: {e}", output.display())))?;
    }
    if !non_finite.is_empty() {
        return Err(Failure::runtime(format!("non-finite values in the output: {}", non_finite.join(", "))));
    }
    Ok(())
}

/// A variant's label as a file name part: "robust + Newton" → "robust-newton".
fn slug(label: &str) -> String {
    let words: Vec<String> = label
        .split(|c: char| !c.is_ascii_alphanumeric())
        .filter(|w| !w.is_empty())
        .map(str::to_ascii_lowercase)
        .collect();
    words.join("-")
}
