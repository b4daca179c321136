//! The bench plot: GPU time (log) against error (log), one mark per
//! setting, one colour per scene, each scene's Pareto front drawn.
//! Text uses a font shipped in the repository, so no system font library
//! is needed.

use plotters::prelude::*;
use quadray::bench::Row;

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
        let (t_min, t_max) = bounds(&times);
        let (e_min, e_max) = bounds(&errors);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 24))
            .margin(20)
            // The legend goes right of the plot, where it covers no point.
            .margin_right(200)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(
                (t_min..t_max).log_scale().with_key_points(ticks(t_min, t_max)),
                (e_min..e_max).log_scale().with_key_points(ticks(e_min, e_max)),
            )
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
        // Every point's label, placed after all points are known so that no
        // label covers another or a point.
        let mut labels: Vec<(Point, String, RGBAColor)> = Vec::new();
        for (i, scene) in scenes.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            let points: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.scene == *scene && r.gpu_median_s > 0.0)
                .map(|r| (r.gpu_median_s * 1e3, (r.rmse * 255.0).max(ERROR_FLOOR)))
                .collect();
            let names: Vec<&str> =
                rows.iter().filter(|r| r.scene == *scene && r.gpu_median_s > 0.0).map(|r| r.setting.as_str()).collect();
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 5, color.filled()))).map_err(|e| e.to_string())?;
            // Each point names its setting, so a reader can tell samples=4 from max_bounces=2.
            for (&p, name) in points.iter().zip(&names) {
                labels.push((chart.backend_coord(&p), name.to_string(), color));
            }
            chart.draw_series(LineSeries::new(pareto(&points), color.stroke_width(2))).map_err(|e| e.to_string())?;
        }
        let font = ("sans-serif", 12).into_font();
        let points: Vec<Point> = labels.iter().map(|l| l.0).collect();
        let sizes: Vec<(u32, u32)> = labels
            .iter()
            .map(|(_, text, _)| {
                root.estimate_text_size(text, &TextStyle::from(font.clone())).unwrap_or((7 * text.len() as u32, 12))
            })
            .collect();
        let plot_area = chart.plotting_area().get_pixel_range();
        let area = Rect {
            x: plot_area.0.start,
            y: plot_area.1.start,
            w: plot_area.0.end - plot_area.0.start,
            h: plot_area.1.end - plot_area.1.start,
        };
        for ((point, text, color), place) in labels.iter().zip(place_labels(&points, &sizes, area)) {
            if place.leader {
                // To the label's near side, at its middle.
                let r = place.rect;
                let end = (if r.x >= point.0 { r.x } else { r.x + r.w }, r.y + r.h / 2);
                root.draw(&PathElement::new(vec![*point, end], color.mix(0.6))).map_err(|e| e.to_string())?;
            }
            root.draw(&Text::new(text.clone(), (place.rect.x, place.rect.y), font.clone().color(color)))
                .map_err(|e| e.to_string())?;
        }
        // The legend, right of the plot, where it covers no point.
        let legend = ("sans-serif", 15).into_font();
        for (i, scene) in scenes.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            let (x, y) = (area.x + area.w + 24, area.y + 10 + 22 * i as i32);
            root.draw(&Circle::new((x, y + 8), 5, color.filled())).map_err(|e| e.to_string())?;
            root.draw(&Text::new(scene.to_string(), (x + 12, y), legend.clone())).map_err(|e| e.to_string())?;
        }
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

/// Log-axis bounds fitted to the values: a margin of a tenth of their span
/// (in log) on each side, and at least a factor of 2 in all, so points
/// between 10 and 17 fill the axis instead of a decade's sliver of it.
fn bounds(values: &[f64]) -> (f64, f64) {
    let min = values.iter().copied().fold(f64::INFINITY, f64::min);
    let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !(min.is_finite() && max.is_finite() && min > 0.0) {
        return (1e-3, 1.0);
    }
    let (lo, hi) = (min.log10(), max.log10());
    let margin = ((hi - lo) * 0.1).max((2f64.log10() - (hi - lo)).max(0.0) / 2.0).max(0.02);
    (10f64.powf(lo - margin), 10f64.powf(hi + margin))
}

/// Labelled ticks of a log axis: 1, 2, 5 times each power of ten in the
/// range; every integer multiple where that gives fewer than four; steps
/// of 0.2 to 0.5 in the mantissa where even that does.
fn ticks(min: f64, max: f64) -> Vec<f64> {
    let within = |steps: &[f64]| {
        let mut out = Vec::new();
        for decade in (min.log10().floor() as i32)..=(max.log10().ceil() as i32) {
            for &s in steps {
                // Rounded to 11 digits: 1.2 × 10 is 12, not 12.000000000000002.
                let v: f64 = format!("{:.10e}", s * 10f64.powi(decade)).parse().unwrap_or(s);
                if (min..=max).contains(&v) {
                    out.push(v);
                }
            }
        }
        out
    };
    let fine = vec![1.0, 1.2, 1.4, 1.6, 1.8, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0];
    [vec![1.0, 2.0, 5.0], (1..10).map(f64::from).collect(), fine]
        .iter()
        .map(|steps| within(steps))
        .find(|t| t.len() >= 4)
        .unwrap_or_else(|| vec![min, max])
}

type Point = (i32, i32);

/// A label's box in pixels: its top-left corner and size.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Rect {
    x: i32,
    y: i32,
    w: i32,
    h: i32,
}

impl Rect {
    fn overlaps(&self, o: &Rect) -> bool {
        self.x < o.x + o.w && o.x < self.x + self.w && self.y < o.y + o.h && o.y < self.y + self.h
    }
    fn inside(&self, o: &Rect) -> bool {
        self.x >= o.x && self.y >= o.y && self.x + self.w <= o.x + o.w && self.y + self.h <= o.y + o.h
    }
}

/// Where a label goes, and whether a leader line joins it to its point.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Placement {
    rect: Rect,
    leader: bool,
}

/// Places each label (of the given pixel size, beside its point) so that
/// no two labels overlap and no label covers a point, greedily in order:
/// the four spots beside the point first, then spots further out on eight
/// directions, joined to the point by a leader line. A label with no free
/// spot within reach takes the last one tried (it is never dropped).
fn place_labels(points: &[Point], sizes: &[(u32, u32)], area: Rect) -> Vec<Placement> {
    const MARK: i32 = 6;
    let marks: Vec<Rect> =
        points.iter().map(|p| Rect { x: p.0 - MARK, y: p.1 - MARK, w: 2 * MARK, h: 2 * MARK }).collect();
    let mut placed: Vec<Rect> = Vec::new();
    let mut out = Vec::new();
    for (p, &(w, h)) in points.iter().zip(sizes) {
        let (w, h) = (w as i32 + 2, h as i32 + 2);
        let mut candidates = vec![
            (Rect { x: p.0 + 8, y: p.1 - h / 2, w, h }, false),
            (Rect { x: p.0 - 8 - w, y: p.1 - h / 2, w, h }, false),
            (Rect { x: p.0 - w / 2, y: p.1 - 8 - h, w, h }, false),
            (Rect { x: p.0 - w / 2, y: p.1 + 8, w, h }, false),
        ];
        for r in [24, 40, 60, 85, 115, 150] {
            for k in 0..16 {
                let angle = std::f64::consts::TAU * f64::from(k) / 16.0;
                let (cx, cy) = (p.0 + (f64::from(r) * angle.cos()) as i32, p.1 + (f64::from(r) * angle.sin()) as i32);
                let x = if angle.cos() >= 0.0 { cx } else { cx - w };
                candidates.push((Rect { x, y: cy - h / 2, w, h }, true));
            }
        }
        let free =
            |r: &Rect| r.inside(&area) && !placed.iter().any(|q| q.overlaps(r)) && !marks.iter().any(|m| m.overlaps(r));
        let (rect, leader) = candidates.iter().copied().find(|(r, _)| free(r)).unwrap_or(candidates[0]);
        placed.push(rect);
        out.push(Placement { rect, leader });
    }
    out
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_of_coinciding_points_do_not_overlap() {
        // Five settings at one point and three more close by, as a bench of
        // one scene gives: every label is placed, none covers another or a point.
        let points = [(300, 200), (300, 200), (300, 200), (300, 200), (300, 200), (305, 201), (310, 199), (600, 400)];
        let sizes = [(80, 12), (90, 12), (60, 12), (100, 12), (70, 12), (80, 12), (60, 12), (50, 12)];
        let area = Rect { x: 0, y: 0, w: 1000, h: 700 };
        let placed = place_labels(&points, &sizes, area);
        assert_eq!(placed.len(), points.len());
        for (i, a) in placed.iter().enumerate() {
            assert!(a.rect.inside(&area), "{a:?}");
            for b in &placed[..i] {
                assert!(!a.rect.overlaps(&b.rect), "{a:?} overlaps {b:?}");
            }
            for p in &points {
                let mark = Rect { x: p.0 - 6, y: p.1 - 6, w: 12, h: 12 };
                assert!(!a.rect.overlaps(&mark), "{a:?} covers the point {p:?}");
            }
        }
        // A lone point's label sits right beside it, with no leader line.
        assert_eq!(placed[7], Placement { rect: Rect { x: 608, y: 393, w: 52, h: 14 }, leader: false });
    }

    #[test]
    fn axes_fit_the_data() {
        // Points between 10 and 17 fill the axis (it was 1..100).
        let (lo, hi) = bounds(&[10.0, 12.0, 17.0]);
        assert!(lo > 8.0 && lo < 10.0 && hi > 17.0 && hi < 21.0, "{lo}..{hi}");
        assert_eq!(ticks(lo, hi), vec![10.0, 12.0, 14.0, 16.0, 18.0]);
    }
}
