//! A partial rerun (`lightcuts bench --update`): the rows of the settings measured now
//! replace theirs in the report read back from `report.json`, the others stay, each stamped
//! with the date it was measured.

use std::path::Path;
use std::time::{SystemTime, UNIX_EPOCH};

use super::{SceneReport, Setting};
use crate::error::{Error, Result};

/// The reports in the `report.json` at `path`.
pub fn read_json(path: &Path) -> Result<Vec<SceneReport>> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::file(path, format!("cannot read the report to update: {e}")))?;
    serde_json::from_str(&text).map_err(|e| {
        Error::at_line(
            path,
            e.line(),
            format!("not a report of lightcuts bench: {e}"),
        )
    })
}

/// Puts `new` into `reports`: a scene of the same name keeps its rows of the settings `new`
/// did not measure and takes `new`'s header (its reference is the newest) and rows, in the
/// order of `order` (settings not in it last); a scene not there is added at the end. Refuses
/// to mix rows of different frame sizes or reference pixels, whose figures do not compare.
/// Returns the merged scene.
pub fn merge<'a>(
    reports: &'a mut Vec<SceneReport>,
    mut new: SceneReport,
    order: &[Setting],
) -> Result<&'a SceneReport> {
    let Some(i) = reports.iter().position(|r| r.name == new.name) else {
        reports.push(new);
        return Ok(&reports[reports.len() - 1]);
    };
    let old = &mut reports[i];
    if (old.width, old.height, old.pixels) != (new.width, new.height, new.pixels) {
        return Err(Error::Usage(format!(
            "cannot update {}: the report has it at {} x {} with {} reference pixels, this run \
             at {} x {} with {}",
            new.name, old.width, old.height, old.pixels, new.width, new.height, new.pixels
        )));
    }
    let kept = old
        .rows
        .drain(..)
        .filter(|o| new.rows.iter().all(|n| n.setting != o.setting));
    new.rows.extend(kept.collect::<Vec<_>>());
    let rank = |s: &Setting| order.iter().position(|o| o == s).unwrap_or(order.len());
    // Stable: settings outside `order` keep their relative order.
    new.rows.sort_by_key(|r| rank(&r.setting));
    *old = new;
    Ok(old)
}

/// Today's date in UTC, "YYYY-MM-DD", from the system clock.
pub fn today() -> String {
    let seconds = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let (y, m, d) = civil_from_days((seconds / 86_400) as i64);
    format!("{y:04}-{m:02}-{d:02}")
}

/// The proleptic Gregorian (year, month, day) of `days` since 1970-01-01 (Howard Hinnant's
/// `civil_from_days`: eras of 400 years, years starting in March so that the leap day is
/// last).
fn civil_from_days(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let month = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let year = yoe + era * 400 + i64::from(month <= 2);
    (year, month, day)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::Row;
    use crate::scene::Method;

    #[test]
    fn days_to_dates() {
        assert_eq!(civil_from_days(0), (1970, 1, 1));
        assert_eq!(civil_from_days(-1), (1969, 12, 31));
        assert_eq!(civil_from_days(59), (1970, 3, 1));
        // 2000 is a leap year (divisible by 400), 2100 is not.
        assert_eq!(civil_from_days(11_016), (2000, 2, 29));
        assert_eq!(civil_from_days(47_540), (2100, 2, 28));
        assert_eq!(civil_from_days(47_541), (2100, 3, 1));
        assert_eq!(civil_from_days(20_800), (2026, 12, 13));
        let t = today();
        assert_eq!((t.len(), &t[4..5], &t[7..8]), (10, "-", "-"));
    }

    fn row(method: Method, value: f64, seconds: f64, date: &str) -> Row {
        Row {
            setting: Setting {
                method,
                value: Some(value),
            },
            label: format!("{} {value}", method.name()),
            seconds,
            scaled: false,
            skipped: false,
            runs: Some(1),
            measured: Some(date.into()),
            shadow_rays_per_eye_ray: Some(1.0),
            relative_rmse: Some(0.1),
            fraction_over_2_percent: Some(0.5),
            max_relative_error: Some(0.2),
        }
    }

    fn scene(name: &str, brute: f64, rows: Vec<Row>) -> SceneReport {
        SceneReport {
            name: name.into(),
            path: format!("{name}.toml").into(),
            width: 8,
            height: 6,
            triangles: 1,
            lights: 2,
            prepare_seconds: 0.0,
            pixels: 10,
            brute_subset_seconds: brute,
            brute_seconds_scaled: brute * 4.8,
            brute_shadow_rays_per_eye_ray: 2.0,
            rows,
        }
    }

    #[test]
    fn new_rows_replace_theirs_and_take_the_defaults_order() {
        let old = vec![
            scene(
                "a",
                1.0,
                vec![
                    row(Method::Lightcuts, 0.02, 5.0, "2026-12-13"),
                    row(Method::Power, 16.0, 2.0, "2026-12-13"),
                ],
            ),
            scene("b", 1.0, vec![row(Method::Power, 1.0, 1.0, "2026-12-13")]),
        ];
        let mut reports = old.clone();
        let new = scene(
            "a",
            3.0,
            vec![
                row(Method::Mdlc, 0.01, 7.0, "2026-12-18"),
                row(Method::Lightcuts, 0.02, 6.0, "2026-12-18"),
            ],
        );
        merge(&mut reports, new, &Setting::defaults()).unwrap();
        let a = &reports[0];
        let labels: Vec<(&str, f64, &str)> = a
            .rows
            .iter()
            .map(|r| (r.label.as_str(), r.seconds, r.measured.as_deref().unwrap()))
            .collect();
        assert_eq!(
            labels,
            [
                ("lightcuts 0.02", 6.0, "2026-12-18"),
                ("mdlc 0.01", 7.0, "2026-12-18"),
                ("power 16", 2.0, "2026-12-13"),
            ]
        );
        assert_eq!(a.brute_subset_seconds, 3.0, "the newest reference");
        assert_eq!(reports[1].rows.len(), 1, "a scene not run is kept");
        merge(
            &mut reports,
            scene("c", 1.0, Vec::new()),
            &Setting::defaults(),
        )
        .unwrap();
        assert_eq!(reports.len(), 3);
        let mut other_size = scene("b", 1.0, Vec::new());
        other_size.width = 16;
        let e = merge(&mut reports, other_size, &Setting::defaults()).unwrap_err();
        assert!(e.to_string().contains("8 x 6"), "{e}");
    }
}
