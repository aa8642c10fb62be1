//! The time-against-error plot of one scene: log-log axes, one curve per method through its
//! settings, brute force's scaled time as a vertical line (it has no error), drawn with
//! plotters into an RGB buffer and written as PNG.

use std::path::Path;

use plotters::prelude::*;

use super::SceneReport;
use crate::error::{Error, Result};
use crate::image::{font, write_rgb8};
use crate::scene::Method;

const SIZE: (u32, u32) = (900, 640);

/// A distinct colour per method, in the order they first appear: the ten of matplotlib's
/// `tab10` ("Tableau 10"), enough for every method but brute force (which is drawn in a
/// darker grey than the eighth).
const COLOURS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];
// No two methods' curves share a colour.
const _: () = assert!(COLOURS.len() + 1 >= Method::ALL.len());

/// Draws the plot of `report` into `path` (PNG).
pub fn write_plot(path: &Path, report: &SceneReport) -> Result<()> {
    font::register()?;
    let (w, h) = SIZE;
    let mut buffer = vec![255u8; (w * h * 3) as usize];
    draw(&mut buffer, report).map_err(|e| Error::Internal(format!("plot: {e}")))?;
    write_rgb8(path, w, h, &buffer)
}

fn draw(buffer: &mut [u8], report: &SceneReport) -> std::result::Result<(), String> {
    let e = |e: &dyn std::fmt::Display| e.to_string();
    let root = BitMapBackend::with_buffer(buffer, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let points: Vec<(f64, f64)> = report
        .rows
        .iter()
        .filter_map(|r| Some((r.seconds, r.relative_rmse?)))
        .filter(|&(t, err)| t > 0.0 && err > 0.0)
        .collect();
    let span = |v: &mut dyn Iterator<Item = f64>| {
        v.fold((f64::INFINITY, 0.0f64), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        })
    };
    let (t0, t1) = span(
        &mut points
            .iter()
            .map(|p| p.0)
            .chain([report.brute_seconds_scaled]),
    );
    let (e0, e1) = span(&mut points.iter().map(|p| p.1));
    let (e0, e1) = if e0.is_finite() {
        (e0, e1)
    } else {
        (1e-4, 1.0)
    };
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "{}: {} lights, {} x {}",
                report.name, report.lights, report.width, report.height
            ),
            (font::FAMILY, 24),
        )
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(
            (t0 / 1.5..t1 * 1.5).log_scale(),
            (e0 / 1.5..e1 * 1.5).log_scale(),
        )
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .x_desc("seconds (full frame)")
        .y_desc("relative RMSE against brute force")
        .y_label_formatter(&|v| format!("{:.2}%", 100.0 * v))
        .label_style((font::FAMILY, 15))
        .light_line_style(RGBColor(238, 238, 238))
        .draw()
        .map_err(|x| e(&x))?;

    // Skipped rows have no error: left out, and a method with none run has no curve.
    let mut methods: Vec<Method> = Vec::new();
    for r in report.rows.iter().filter(|r| r.relative_rmse.is_some()) {
        if !methods.contains(&r.setting.method) {
            methods.push(r.setting.method);
        }
    }
    for (i, m) in methods.iter().enumerate() {
        let colour = COLOURS[i % COLOURS.len()];
        let mut curve: Vec<(f64, f64)> = report
            .rows
            .iter()
            .filter(|r| r.setting.method == *m)
            .filter_map(|r| Some((r.seconds, r.relative_rmse?)))
            .filter(|&(t, err)| t > 0.0 && err > 0.0)
            .collect();
        curve.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(LineSeries::new(curve.clone(), colour.stroke_width(2)))
            .map_err(|x| e(&x))?
            .label(m.name())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2)));
        chart
            .draw_series(curve.iter().map(|&p| Circle::new(p, 4, colour.filled())))
            .map_err(|x| e(&x))?;
    }
    // Brute force is exact: its (scaled) time as a vertical line across the plot.
    let grey = RGBColor(90, 90, 90);
    chart
        .draw_series(LineSeries::new(
            [
                (report.brute_seconds_scaled, e0 / 1.5),
                (report.brute_seconds_scaled, e1 * 1.5),
            ],
            grey.stroke_width(2),
        ))
        .map_err(|x| e(&x))?
        .label("brute force (time scaled)")
        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], grey.stroke_width(2)));
    chart
        .configure_series_labels()
        // Fast and accurate is the corner no method reaches: the legend goes there.
        .position(SeriesLabelPosition::LowerLeft)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font((font::FAMILY, 15))
        .draw()
        .map_err(|x| e(&x))?;
    root.present().map_err(|x| e(&x))
}
