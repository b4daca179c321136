//! The bench plot: GPU time (log) against error (log), one mark per
//! setting, one colour per scene, each scene's Pareto front drawn.
//! Text uses a font shipped in the repository, so no system font library
//! is needed.

use super::Row;
use plotters::prelude::*;

const FONT: &[u8] = include_bytes!("fonts/DejaVuSans.ttf");
/// Errors below this (identical images) are drawn at it, on the log axis.
const ERROR_FLOOR: f64 = 1e-5;

/// Renders the plot of `rows` as PNG bytes.
pub fn plot(rows: &[Row], title: &str) -> Result<Vec<u8>, String> {
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    let (width, height) = (1200u32, 800u32);
    let mut buffer = vec![0u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let times: Vec<f64> = rows.iter().map(|r| r.gpu_median_s * 1e3).filter(|t| *t > 0.0).collect();
        let errors: Vec<f64> = rows.iter().map(|r| (r.rmse * 255.0).max(ERROR_FLOOR)).collect();
        let (t_min, t_max) = bounds(&times, 0.5, 2.0);
        let (e_min, e_max) = bounds(&errors, 0.5, 2.0);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 24))
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d((t_min..t_max).log_scale(), (e_min..e_max).log_scale())
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("GPU time per frame (ms, log)")
            .y_desc("RMSE against the converged reference (1/255, log)")
            .x_labels(16)
            .y_labels(16)
            .x_label_formatter(&|v| number(*v))
            .y_label_formatter(&|v| number(*v))
            .label_style(("sans-serif", 16))
            .draw()
            .map_err(|e| e.to_string())?;
        let mut scenes: Vec<&str> = rows.iter().map(|r| r.scene.as_str()).collect();
        scenes.dedup();
        for (i, scene) in scenes.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            let points: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.scene == *scene && r.gpu_median_s > 0.0)
                .map(|r| (r.gpu_median_s * 1e3, (r.rmse * 255.0).max(ERROR_FLOOR)))
                .collect();
            let labels: Vec<&str> =
                rows.iter().filter(|r| r.scene == *scene && r.gpu_median_s > 0.0).map(|r| r.setting.as_str()).collect();
            chart
                .draw_series(points.iter().map(|&p| Circle::new(p, 5, color.filled())))
                .map_err(|e| e.to_string())?
                .label(*scene)
                .legend(move |(x, y)| Circle::new((x, y), 5, color.filled()));
            // Each point names its setting, so a reader can tell samples=4 from max_bounces=2.
            // Labels of points that (nearly) coincide are stacked, not overlaid.
            let near = |a: (f64, f64), b: (f64, f64)| (a.0 / b.0).ln().abs() < 0.03 && (a.1 / b.1).ln().abs() < 0.03;
            chart
                .draw_series(points.iter().zip(&labels).enumerate().map(|(i, (&p, label))| {
                    let stacked = points[..i].iter().filter(|q| near(**q, p)).count() as i32;
                    EmptyElement::at(p)
                        + Text::new(
                            label.to_string(),
                            (8, -6 + 12 * stacked),
                            ("sans-serif", 12).into_font().color(&color),
                        )
                }))
                .map_err(|e| e.to_string())?;
            chart.draw_series(LineSeries::new(pareto(&points), color.stroke_width(2))).map_err(|e| e.to_string())?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 16))
            .draw()
            .map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    let image = image::RgbImage::from_raw(width, height, buffer).ok_or("plot buffer size")?;
    let mut bytes = Vec::new();
    image.write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png).map_err(|e| e.to_string())?;
    Ok(bytes)
}

/// An axis label: plain for 0.01 .. 10,000, else in powers of ten.
fn number(v: f64) -> String {
    if (0.01..10_000.0).contains(&v) {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.0e}")
    }
}

/// Log-axis bounds around the values, widened by the factors and then out
/// to whole decades, so the axis is labelled at both of its ends.
fn bounds(values: &[f64], low: f64, high: f64) -> (f64, f64) {
    let min = values.iter().copied().fold(f64::INFINITY, f64::min);
    let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if min.is_finite() && max.is_finite() && min > 0.0 {
        (10f64.powf((min * low).log10().floor()), 10f64.powf((max * high).log10().ceil()))
    } else {
        (1e-3, 1.0)
    }
}

/// The points no other point beats in both time and error, by time.
pub fn pareto(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut sorted = points.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut front: Vec<(f64, f64)> = Vec::new();
    for p in sorted {
        if front.last().is_none_or(|last| p.1 < last.1) {
            front.push(p);
        }
    }
    front
}
