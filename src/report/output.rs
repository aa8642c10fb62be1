//! The report as a Markdown table and as JSON, with lightcuts at 0.02 set against each other
//! method at equal time and at equal error.

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use super::{Row, SceneReport};
use crate::error::{Error, Result};
use crate::scene::Method;

/// Lightcuts at 0.02 against one other method, on one scene.
#[derive(Clone, Debug, Serialize)]
pub struct Versus {
    /// The other method.
    pub method: String,
    /// The other method's relative RMSE at lightcuts' time, interpolated log-log between its
    /// settings (`None` when lightcuts' time is outside the settings' range).
    pub error_at_equal_time: Option<f64>,
    /// The other method's seconds at lightcuts' error, likewise.
    pub seconds_at_equal_error: Option<f64>,
}

/// The lightcuts 0.02 row of a report.
fn lightcuts_002(report: &SceneReport) -> Option<&Row> {
    report
        .rows
        .iter()
        .find(|r| r.setting.method == Method::Lightcuts && r.setting.value == Some(0.02))
}

/// y at x on the polyline through `points` in log-log space; `None` outside its x range.
fn interpolate_log(points: &[(f64, f64)], x: f64) -> Option<f64> {
    let mut p: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|&(a, b)| a > 0.0 && b > 0.0)
        .collect();
    p.sort_by(|a, b| a.0.total_cmp(&b.0));
    p.windows(2).find_map(|w| {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        (x0 <= x && x <= x1).then(|| {
            let t = if x1 > x0 {
                (x.ln() - x0.ln()) / (x1.ln() - x0.ln())
            } else {
                0.0
            };
            (y0.ln() + t * (y1.ln() - y0.ln())).exp()
        })
    })
}

/// Lightcuts at 0.02 against each other method with at least two settings.
pub fn versus(report: &SceneReport) -> Vec<Versus> {
    let Some(lc) = lightcuts_002(report) else {
        return Vec::new();
    };
    let mut methods: Vec<Method> = Vec::new();
    for r in &report.rows {
        if r.setting.method != Method::Lightcuts && !methods.contains(&r.setting.method) {
            methods.push(r.setting.method);
        }
    }
    methods
        .into_iter()
        .map(|m| {
            let rows: Vec<&Row> = report
                .rows
                .iter()
                .filter(|r| r.setting.method == m)
                .collect();
            let time_error: Vec<(f64, f64)> =
                rows.iter().map(|r| (r.seconds, r.relative_rmse)).collect();
            let error_time: Vec<(f64, f64)> =
                rows.iter().map(|r| (r.relative_rmse, r.seconds)).collect();
            Versus {
                method: m.name().to_string(),
                error_at_equal_time: interpolate_log(&time_error, lc.seconds),
                seconds_at_equal_error: interpolate_log(&error_time, lc.relative_rmse),
            }
        })
        .collect()
}

/// The report as Markdown: one section per scene.
pub fn markdown(reports: &[SceneReport]) -> String {
    let mut md = String::from("# Time against error\n\n");
    md.push_str(
        "Written by `lightcuts bench`. Errors are against brute force on the seeded pixels; \
         brute force's full-frame time is its time on those pixels scaled to the frame (an \
         estimate); a time marked * is likewise scaled from the pixels.\n",
    );
    for r in reports {
        let _ = write!(
            md,
            "\n## {}\n\n{} x {}, {} triangles, {} point lights, prepared in {:.2} s. Brute force: \
             {} pixels in {:.2} s, {:.1} s for the frame scaled, {:.1} shadow rays per eye ray.\n\n",
            r.name,
            r.width,
            r.height,
            r.triangles,
            r.lights,
            r.prepare_seconds,
            r.pixels,
            r.brute_subset_seconds,
            r.brute_seconds_scaled,
            r.brute_shadow_rays_per_eye_ray
        );
        md.push_str("| method | seconds | speed-up over brute force | shadow rays per eye ray | relative RMSE | pixels over 2% | max error |\n");
        md.push_str("|---|---|---|---|---|---|---|\n");
        for row in &r.rows {
            let _ = writeln!(
                md,
                "| {} | {:.2}{} | {:.1} | {:.1} | {:.3}% | {:.2}% | {:.1}% |",
                row.label,
                row.seconds,
                if row.scaled { "*" } else { "" },
                r.brute_seconds_scaled / row.seconds.max(1e-9),
                row.shadow_rays_per_eye_ray,
                100.0 * row.relative_rmse,
                100.0 * row.fraction_over_2_percent,
                100.0 * row.max_relative_error
            );
        }
        let vs = versus(r);
        if let (false, Some(lc)) = (vs.is_empty(), lightcuts_002(r)) {
            let _ = write!(
                md,
                "\nLightcuts at 0.02 ({:.2} s, RMSE {:.3}%) against the others, interpolated \
                 log-log between their settings (- where lightcuts lies outside their range):\n\n\
                 | method | its RMSE at equal time | its seconds at equal error |\n|---|---|---|\n",
                lc.seconds,
                100.0 * lc.relative_rmse
            );
            for v in vs {
                let _ = writeln!(
                    md,
                    "| {} | {} | {} |",
                    v.method,
                    v.error_at_equal_time
                        .map_or("-".into(), |e| format!("{:.3}%", 100.0 * e)),
                    v.seconds_at_equal_error
                        .map_or("-".into(), |s| format!("{s:.2}"))
                );
            }
        }
    }
    md
}

/// Writes the Markdown report of `reports` to `path`.
pub fn write_markdown(path: &Path, reports: &[SceneReport]) -> Result<()> {
    std::fs::write(path, markdown(reports))
        .map_err(|e| Error::Internal(format!("{}: cannot write: {e}", path.display())))
}

/// Writes `reports`, with the equal-time and equal-error comparisons, as JSON to `path`.
pub fn write_json(path: &Path, reports: &[SceneReport]) -> Result<()> {
    #[derive(Serialize)]
    struct Scene<'a> {
        #[serde(flatten)]
        report: &'a SceneReport,
        lightcuts_002_versus: Vec<Versus>,
    }
    let scenes: Vec<Scene> = reports
        .iter()
        .map(|report| Scene {
            report,
            lightcuts_002_versus: versus(report),
        })
        .collect();
    let json = serde_json::to_string_pretty(&scenes).map_err(|e| Error::Internal(e.to_string()))?;
    std::fs::write(path, json + "\n")
        .map_err(|e| Error::Internal(format!("{}: cannot write: {e}", path.display())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_log_interpolation() {
        // y = x^-1 through (1, 1) and (100, 0.01): at x = 10, y = 0.1 exactly in log-log.
        let p = [(100.0, 0.01), (1.0, 1.0)];
        assert!((interpolate_log(&p, 10.0).unwrap() - 0.1).abs() < 1e-12);
        assert_eq!(interpolate_log(&p, 1.0), Some(1.0));
        assert_eq!(interpolate_log(&p, 0.5), None);
        assert_eq!(interpolate_log(&p, 101.0), None);
        assert_eq!(interpolate_log(&[(1.0, 1.0)], 1.0), None);
    }
}
