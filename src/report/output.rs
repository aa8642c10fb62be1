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

/// The lightcuts 0.02 row of a report, with its time and error, if it was run.
fn lightcuts_002(report: &SceneReport) -> Option<(&Row, f64)> {
    report
        .rows
        .iter()
        .find(|r| r.setting.method == Method::Lightcuts && r.setting.value == Some(0.02))
        .and_then(|r| Some((r, r.relative_rmse?)))
}

/// The rows that were run, with their relative RMSE: the skipped have no error to compare.
fn measured(rows: &[Row]) -> impl Iterator<Item = (&Row, f64)> {
    rows.iter().filter_map(|r| Some((r, r.relative_rmse?)))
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

/// Lightcuts at 0.02 against each other method with a setting that was run.
pub fn versus(report: &SceneReport) -> Vec<Versus> {
    let Some((lc, lc_error)) = lightcuts_002(report) else {
        return Vec::new();
    };
    let mut methods: Vec<Method> = Vec::new();
    for (r, _) in measured(&report.rows) {
        if r.setting.method != Method::Lightcuts && !methods.contains(&r.setting.method) {
            methods.push(r.setting.method);
        }
    }
    methods
        .into_iter()
        .map(|m| {
            let time_error: Vec<(f64, f64)> = measured(&report.rows)
                .filter(|(r, _)| r.setting.method == m)
                .map(|(r, e)| (r.seconds, e))
                .collect();
            let error_time: Vec<(f64, f64)> = time_error.iter().map(|&(t, e)| (e, t)).collect();
            Versus {
                method: m.name().to_string(),
                error_at_equal_time: interpolate_log(&time_error, lc.seconds),
                seconds_at_equal_error: interpolate_log(&error_time, lc_error),
            }
        })
        .collect()
}

/// Which rows were measured when: "Rows measured D except A, B measured E." with a method's
/// name for all its rows and labels otherwise; `None` when no row has a date.
fn measured_note(rows: &[Row]) -> Option<String> {
    let mut dates: Vec<(Option<&str>, usize)> = Vec::new();
    for r in rows {
        let d = r.measured.as_deref();
        match dates.iter_mut().find(|(x, _)| *x == d) {
            Some((_, n)) => *n += 1,
            None => dates.push((d, 1)),
        }
    }
    if dates.iter().all(|(d, _)| d.is_none()) {
        return None;
    }
    // The date of most rows first (the earliest of a tie), the exceptions by date.
    dates.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    dates[1..].sort();
    let when = |d: Option<&str>| d.map_or("at a date not recorded".to_string(), str::to_string);
    let mut note = format!("Rows measured {}", when(dates[0].0));
    for (i, &(date, _)) in dates.iter().enumerate().skip(1) {
        let mut names: Vec<String> = Vec::new();
        for r in rows.iter().filter(|r| r.measured.as_deref() == date) {
            let all = rows
                .iter()
                .filter(|o| o.setting.method == r.setting.method)
                .all(|o| o.measured.as_deref() == date);
            let name = if all {
                r.setting.method.name().to_string()
            } else {
                r.label.clone()
            };
            if !names.contains(&name) {
                names.push(name);
            }
        }
        let joint = if i == 1 { " except" } else { ";" };
        let _ = write!(note, "{joint} {} measured {}", names.join(", "), when(date));
    }
    Some(note + ".")
}

/// The report as Markdown: one section per scene.
pub fn markdown(reports: &[SceneReport]) -> String {
    let mut md = String::from("# Time against error\n\n");
    md.push_str(
        "Written by `lightcuts bench`. Errors are against brute force on the seeded pixels; \
         brute force's full-frame time is its time on those pixels scaled to the frame (an \
         estimate); a time marked * is likewise scaled from the pixels. A time marked (1 run) \
         is one full-frame run where other rows of its scene had more: not repeated because it \
         took longer than `--max-seconds`, or measured by a rerun with `--runs 1`. \
         swz94, fernandez02, donikian06 and reconstruction are predicted from a crop at the \
         frame's centre; a setting predicted to take longer than `--skip-seconds` is not run, \
         and is left out of the plot and the comparisons.\n",
    );
    for r in reports {
        let _ = write!(
            md,
            "\n## {}\n\n{} x {}, {} triangles, {} point lights, prepared in {:.2} s. Brute force: \
             {} pixels in {:.2} s, {:.1} s for the frame scaled, {:.1} shadow rays per eye ray.",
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
        if let Some(note) = measured_note(&r.rows) {
            let _ = write!(md, " {note}");
        }
        md.push_str("\n\n| method | seconds | speed-up over brute force | shadow rays per eye ray | relative RMSE | pixels over 2% | max error |\n");
        md.push_str("|---|---|---|---|---|---|---|\n");
        let most_runs = r.rows.iter().filter_map(|row| row.runs).max().unwrap_or(0);
        for row in &r.rows {
            let (Some(rays), Some(rmse), Some(over), Some(max)) = (
                row.shadow_rays_per_eye_ray,
                row.relative_rmse,
                row.fraction_over_2_percent,
                row.max_relative_error,
            ) else {
                let _ = writeln!(
                    md,
                    "| {} | not run (predicted at least {:.0} s for the frame) | - | - | - | - | - |",
                    row.label, row.seconds
                );
                continue;
            };
            let _ = writeln!(
                md,
                "| {} | {:.2}{}{} | {:.1} | {:.1} | {:.3}% | {:.2}% | {:.1}% |",
                row.label,
                row.seconds,
                if row.scaled { "*" } else { "" },
                // Only marked where other rows were run more often: with `--runs 1` every
                // row is one run, and the header says the median of the runs.
                if row.runs == Some(1) && most_runs > 1 {
                    " (1 run)"
                } else {
                    ""
                },
                r.brute_seconds_scaled / row.seconds.max(1e-9),
                rays,
                100.0 * rmse,
                100.0 * over,
                100.0 * max
            );
        }
        let vs = versus(r);
        if let (false, Some((lc, lc_error))) = (vs.is_empty(), lightcuts_002(r)) {
            let _ = write!(
                md,
                "\nLightcuts at 0.02 ({:.2} s, RMSE {:.3}%) against the others, interpolated \
                 log-log between their settings (- where lightcuts lies outside their range):\n\n\
                 | method | its RMSE at equal time | its seconds at equal error |\n|---|---|---|\n",
                lc.seconds,
                100.0 * lc_error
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

    #[test]
    fn the_note_names_the_rows_measured_on_another_date() {
        let row = |method: &str, value: f64, date: Option<&str>| -> Row {
            serde_json::from_value(serde_json::json!({
                "setting": {"method": method, "value": value},
                "label": format!("{method} {value}"),
                "seconds": 1.0,
                "scaled": false,
                "measured": date,
            }))
            .unwrap()
        };
        let old = Some("2026-12-13");
        let new = Some("2026-12-18");
        let rows = [
            row("lightcuts", 0.01, old),
            row("lightcuts", 0.02, old),
            row("mdlc", 0.01, new),
            row("power", 1.0, new),
            row("power", 4.0, old),
        ];
        assert_eq!(
            measured_note(&rows).unwrap(),
            "Rows measured 2026-12-13 except mdlc, power 1 measured 2026-12-18."
        );
        assert_eq!(
            measured_note(&rows[..2]).unwrap(),
            "Rows measured 2026-12-13."
        );
        assert_eq!(measured_note(&[row("power", 1.0, None)]), None);
        // A row of an old report has no date, and no figures when it was skipped.
        assert!(rows[0].relative_rmse.is_none() && !rows[0].skipped);
    }
}
