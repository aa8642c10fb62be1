//! Time against error: every method and setting on a scene, measured against a brute-force
//! reference on seeded pixels (issue 5's report). `lightcuts bench` runs it and writes the
//! table and the plots.
//!
//! Per scene: brute force renders `pixels` seeded pixels (the reference; its full-frame time
//! is that time scaled by the pixel count, and says so). Each setting then renders the full
//! frame `runs` times (the median is reported; only once when the first run takes longer than
//! `max_seconds`) and its first run's values at the reference's pixels give the error. Every
//! method keys its random numbers by pixel, so the full frame's pixel is the pixel a subset
//! render would give. A setting whose first run would take longer than `max_seconds` is timed
//! on the subset instead and scaled, and says so. swz94, fernandez02, donikian06 and
//! reconstruction share per-tile work or image samples that scattered pixels do not: their
//! frame time is predicted from a crop at the frame's centre instead, and a setting predicted
//! to take longer than `skip_seconds` is not run at all (its row says so).

mod merge;
mod output;
mod plot;

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

pub use merge::{merge, read_json, today};
pub use output::{write_json, write_markdown};
pub use plot::write_plot;

use crate::error::Result;
use crate::image::{PixelSamples, compare};
use crate::render::{Pixels, Prepared, RenderOptions, RenderOutput, Selection, render};
use crate::scene::{Method, Scene, Settings};

/// One method with its parameter: the threshold of lightcuts, reconstruction and mdlc, the samples per eye ray of
/// power, light-bvh and swz94 (sample points per region of fernandez02, light samples per
/// pixel per pass of donikian06), the untested fraction of ward91; none for brute force.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Setting {
    /// The integrator, by its name.
    #[serde(serialize_with = "method_name", deserialize_with = "method_from_name")]
    pub method: Method,
    /// Its parameter.
    pub value: Option<f64>,
}

fn method_name<S: serde::Serializer>(m: &Method, s: S) -> std::result::Result<S::Ok, S::Error> {
    s.serialize_str(m.name())
}

fn method_from_name<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Method, D::Error> {
    let name = String::deserialize(d)?;
    Method::from_name(&name).map_err(serde::de::Error::custom)
}

impl Setting {
    /// The settings the issue asks for: lightcuts and multidimensional lightcuts at
    /// thresholds 0.005 to 0.1, each baseline over a range of effort from fast and noisy to
    /// slow and accurate.
    pub fn defaults() -> Vec<Setting> {
        let mut all = Vec::new();
        let mut add = |method, values: &[f64]| {
            all.extend(values.iter().map(|&v| Setting {
                method,
                value: Some(v),
            }))
        };
        add(Method::Lightcuts, &[0.005, 0.01, 0.02, 0.05, 0.1]);
        add(Method::Mdlc, &[0.002, 0.005, 0.01, 0.02, 0.05]);
        add(Method::Reconstruction, &[0.005, 0.01, 0.02, 0.05]);
        add(
            Method::Power,
            &[1.0, 4.0, 16.0, 64.0, 256.0, 1024.0, 4096.0],
        );
        add(Method::LightBvh, &[1.0, 4.0, 16.0, 64.0, 256.0, 1024.0]);
        add(Method::Ward91, &[0.3, 0.1, 0.03]);
        add(Method::Swz94, &[1.0, 4.0, 16.0, 64.0, 256.0, 1024.0]);
        add(Method::Fernandez02, &[4.0, 16.0, 64.0, 256.0]);
        add(Method::Donikian06, &[4.0, 16.0, 64.0, 256.0]);
        all
    }

    /// A short label: the method and its parameter.
    pub fn label(&self) -> String {
        match self.value {
            Some(v) => format!("{} {v}", self.method.name()),
            None => self.method.name().to_string(),
        }
    }

    /// Whether this setting asks at least the effort of `other`, a setting of the same
    /// method: as many samples or more, a threshold or an untested fraction as small or
    /// smaller.
    fn at_least(&self, other: &Setting) -> bool {
        match (self.method == other.method, self.value, other.value) {
            (false, _, _) => false,
            (true, Some(a), Some(b)) => match self.method {
                Method::Power
                | Method::LightBvh
                | Method::Swz94
                | Method::Fernandez02
                | Method::Donikian06 => a >= b,
                Method::Lightcuts | Method::Mdlc | Method::Reconstruction | Method::Ward91 => {
                    a <= b
                }
                Method::Brute => true,
            },
            (true, _, _) => true,
        }
    }

    fn options(&self, seed: u64, threads: usize, selection: Selection) -> RenderOptions {
        let mut settings = Settings {
            method: self.method,
            ..Settings::default()
        };
        if let Some(v) = self.value {
            match self.method {
                Method::Lightcuts | Method::Mdlc | Method::Reconstruction => {
                    settings.threshold.flag(Some(v as f32))
                }
                Method::Power
                | Method::LightBvh
                | Method::Swz94
                | Method::Fernandez02
                | Method::Donikian06 => settings.samples.flag(Some(v as i64)),
                Method::Ward91 => settings.ward_fraction.flag(Some(v as f32)),
                Method::Brute => {}
            }
        }
        let integrator = settings
            .resolve()
            .expect("the report's settings are in range");
        RenderOptions {
            seed,
            threads,
            ..RenderOptions::new(integrator, selection)
        }
    }
}

/// How to measure.
#[derive(Clone, Debug)]
pub struct BenchConfig {
    /// Seeded reference pixels.
    pub pixels: usize,
    /// Full-frame runs per setting (the median is reported).
    pub runs: usize,
    /// Rendering threads (0: one per core).
    pub threads: usize,
    /// Frame size, overriding the scene's.
    pub size: Option<(u32, u32)>,
    /// Eye rays per pixel, overriding the scene's (mdlc's gather points).
    pub spp: Option<u32>,
    /// A setting whose first full-frame run is predicted (from its subset run) to take
    /// longer than this is timed on the subset and scaled instead; a first run that does
    /// take longer is not repeated.
    pub max_seconds: f64,
    /// A per-tile setting (see [`Method::per_tile`]) whose frame is predicted (from a crop) to take
    /// longer than this is not run.
    pub skip_seconds: f64,
    /// The date the rows are stamped with ("YYYY-MM-DD", see [`today`]).
    pub measured: String,
    /// What to measure.
    pub settings: Vec<Setting>,
}

/// One setting's figures.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Row {
    /// The method and parameter.
    pub setting: Setting,
    /// `setting.label()`.
    pub label: String,
    /// Full-frame seconds: the median of the runs, the subset's time scaled, or (skipped)
    /// the crop's time scaled, or that of the setting of the same method and no more
    /// effort that was skipped before it (this one would take longer).
    pub seconds: f64,
    /// Whether `seconds` was scaled from the subset.
    pub scaled: bool,
    /// Whether the setting was not run because its predicted frame time (`seconds`) was over
    /// `skip_seconds`; it then has no figures below.
    #[serde(default)]
    pub skipped: bool,
    /// Full-frame runs timed: 0 when scaled or skipped, 1 when the first took longer than
    /// `max_seconds`; `None` in reports from before it was recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub runs: Option<usize>,
    /// When the row was measured ("YYYY-MM-DD", UTC); `None` in reports from before it was
    /// recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measured: Option<String>,
    /// Shadow rays per eye ray.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shadow_rays_per_eye_ray: Option<f64>,
    /// Relative RMSE against the reference on its pixels.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relative_rmse: Option<f64>,
    /// Fraction of those pixels over 2% relative error.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fraction_over_2_percent: Option<f64>,
    /// Their largest relative error.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_relative_error: Option<f64>,
}

/// A scene's figures.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SceneReport {
    /// The scene's name (its file's folder, or its file stem).
    pub name: String,
    /// The scene file.
    pub path: PathBuf,
    /// Frame size.
    pub width: u32,
    /// Frame height.
    pub height: u32,
    /// Triangles.
    pub triangles: usize,
    /// Point lights.
    pub lights: usize,
    /// Seconds converting lights and building the ray-tracing structure.
    pub prepare_seconds: f64,
    /// Reference pixels.
    pub pixels: usize,
    /// Brute force on the reference pixels, seconds.
    pub brute_subset_seconds: f64,
    /// That time scaled to the full frame (an estimate, not a measurement).
    pub brute_seconds_scaled: f64,
    /// Brute force's shadow rays per eye ray.
    pub brute_shadow_rays_per_eye_ray: f64,
    /// The settings.
    pub rows: Vec<Row>,
}

/// The scene's name for the report: its folder for a `scene.toml`, else its file stem.
pub fn scene_name(path: &Path) -> String {
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned());
    match (stem.as_deref(), path.parent().and_then(|p| p.file_name())) {
        (Some("scene"), Some(folder)) => folder.to_string_lossy().into_owned(),
        (Some(stem), _) => stem.to_string(),
        _ => path.display().to_string(),
    }
}

/// Measures every setting of `config` on the scene at `path`; `progress` hears each step.
pub fn run_scene(
    path: &Path,
    config: &BenchConfig,
    mut progress: impl FnMut(&str),
) -> Result<SceneReport> {
    let mut scene = Scene::load(path)?;
    if let Some(spp) = config.spp {
        scene.film.spp = spp;
    }
    if let Some((w, h)) = config.size {
        (scene.film.width, scene.film.height) = (w, h);
    }
    let (width, height, seed) = (scene.film.width, scene.film.height, scene.seed);
    let start = Instant::now();
    let prepared = Prepared::new(scene, config.threads)?;
    let prepare_seconds = start.elapsed().as_secs_f64();
    let name = scene_name(path);
    let frame = width as f64 * height as f64;

    progress(&format!("{name}: brute force on {} pixels", config.pixels));
    let brute = Setting {
        method: Method::Brute,
        value: None,
    };
    let subset = Selection::Subset(config.pixels);
    let reference = render(&prepared, &brute.options(seed, config.threads, subset))?;
    let brute_subset_seconds = reference.seconds;
    let brute_rays = rays_per_eye_ray(&reference);
    let reference = reference.pixels.into_samples();
    let pixels = reference.pixels.len();

    let mut rows = Vec::with_capacity(config.settings.len());
    for setting in &config.settings {
        progress(&format!("{name}: {}", setting.label()));
        let over = rows
            .iter()
            .find(|r: &&Row| r.skipped && setting.at_least(&r.setting));
        let row = if let Some(cheaper) = over {
            // A setting of no more effort was predicted over the limit: this one would take
            // longer still, and predicting it on the crop could itself take that long.
            Row::skipped(*setting, cheaper.seconds, &config.measured)
        } else if setting.method.per_tile() {
            // The crop predicts the frame's time: it holds whole tiles and regions, as the
            // frame does, where scattered pixels would each pay for a tile of their own.
            let (crop, crop_pixels) = centre_crop(width, height);
            let run = render(&prepared, &setting.options(seed, config.threads, crop))?;
            let predicted = run.seconds * frame / crop_pixels as f64;
            if predicted > config.skip_seconds {
                Row::skipped(*setting, predicted, &config.measured)
            } else {
                full_frame(&prepared, setting, config, &reference)?
            }
        } else {
            // The subset first: it predicts the full frame's time, and gives the errors of a
            // setting too slow for the full frame.
            let sub = render(&prepared, &setting.options(seed, config.threads, subset))?;
            let predicted = sub.seconds * frame / pixels.max(1) as f64;
            if predicted > config.max_seconds {
                let rays = rays_per_eye_ray(&sub);
                Row {
                    scaled: true,
                    runs: Some(0),
                    ..Row::new(*setting, predicted, &config.measured)
                }
                .with_figures(&reference, &sub.pixels.into_samples(), rays)?
            } else {
                full_frame(&prepared, setting, config, &reference)?
            }
        };
        rows.push(row);
    }
    Ok(SceneReport {
        name,
        path: path.to_path_buf(),
        width,
        height,
        triangles: prepared.scene.geometry.triangles.len(),
        lights: prepared.lights.len(),
        prepare_seconds,
        pixels,
        brute_subset_seconds,
        brute_seconds_scaled: brute_subset_seconds * frame / pixels.max(1) as f64,
        brute_shadow_rays_per_eye_ray: brute_rays,
        rows,
    })
}

impl Row {
    /// A row of `setting` at `seconds` without figures, measured on `date`.
    fn new(setting: Setting, seconds: f64, date: &str) -> Row {
        Row {
            setting,
            label: setting.label(),
            seconds,
            scaled: false,
            skipped: false,
            runs: None,
            measured: Some(date.to_string()),
            shadow_rays_per_eye_ray: None,
            relative_rmse: None,
            fraction_over_2_percent: None,
            max_relative_error: None,
        }
    }

    /// A row of `setting` not run, its frame predicted to take `seconds`, on `date`.
    fn skipped(setting: Setting, seconds: f64, date: &str) -> Row {
        Row {
            skipped: true,
            runs: Some(0),
            ..Row::new(setting, seconds, date)
        }
    }

    /// The row with the errors of `values` against `reference` and `rays` per eye ray.
    fn with_figures(
        self,
        reference: &PixelSamples,
        values: &PixelSamples,
        rays: f64,
    ) -> Result<Row> {
        let e = compare(reference, values, 0.02).map_err(crate::error::Error::Internal)?;
        Ok(Row {
            shadow_rays_per_eye_ray: Some(rays),
            relative_rmse: Some(e.relative_rmse),
            fraction_over_2_percent: Some(e.fraction_over_threshold),
            max_relative_error: Some(e.max_relative_error),
            ..self
        })
    }
}

/// Tiles and regions of the per-tile methods divide this many pixels (swz94's and
/// fernandez02's tiles, donikian06's regions), so a crop aligned to it holds whole ones.
const ALIGN: u32 = 32;
const _: () = assert!(
    ALIGN.is_multiple_of(crate::render::SWZ94_TILE)
        && ALIGN.is_multiple_of(crate::render::FERNANDEZ02_TILE)
        && ALIGN.is_multiple_of(crate::render::DONIKIAN06_BLOCK * crate::render::DONIKIAN06_REGION)
);

/// About a sixteenth of the frame at its centre (a quarter of each side, rounded up to
/// [`ALIGN`]), its corner on multiples of [`ALIGN`]; with its pixel count.
fn centre_crop(width: u32, height: u32) -> (Selection, u64) {
    let span = |side: u32| {
        let n = (side / 4).max(1).next_multiple_of(ALIGN).min(side);
        let start = (side - n) / 2 / ALIGN * ALIGN;
        (start, start + n)
    };
    let ((x0, x1), (y0, y1)) = (span(width), span(height));
    let pixels = u64::from(x1 - x0) * u64::from(y1 - y0);
    (Selection::Crop { x0, y0, x1, y1 }, pixels)
}

/// `setting` timed on the full frame: `runs` times, the median reported, or once when that
/// run takes longer than `max_seconds`; its first run's values at the reference's pixels give
/// the errors.
fn full_frame(
    prepared: &Prepared,
    setting: &Setting,
    config: &BenchConfig,
    reference: &PixelSamples,
) -> Result<Row> {
    let full = setting.options(prepared.scene.seed, config.threads, Selection::Full);
    let first = render(prepared, &full)?;
    let mut times = vec![first.seconds];
    // A run over the budget is not worth repeating for a steadier median.
    if first.seconds <= config.max_seconds {
        for _ in 1..config.runs {
            times.push(render(prepared, &full)?.seconds);
        }
    }
    times.sort_by(f64::total_cmp);
    let rays = rays_per_eye_ray(&first);
    let values = at_pixels(first.pixels, reference);
    Row {
        runs: Some(times.len()),
        ..Row::new(*setting, times[times.len() / 2], &config.measured)
    }
    .with_figures(reference, &values, rays)
}

fn rays_per_eye_ray(o: &RenderOutput) -> f64 {
    o.counters.shadow_rays as f64 / o.counters.eye_rays.max(1) as f64
}

/// The values of a full-frame render at the reference's pixels.
fn at_pixels(pixels: Pixels, reference: &PixelSamples) -> PixelSamples {
    let all = pixels.into_samples();
    let width = all.frame_width;
    PixelSamples {
        pixels: reference
            .pixels
            .iter()
            .map(|&(x, y, _)| all.pixels[y as usize * width + x as usize])
            .collect(),
        ..all
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_crop_is_a_sixteenth_of_the_frame_at_its_centre_on_whole_tiles() {
        let crop = |w, h| match centre_crop(w, h) {
            (Selection::Crop { x0, y0, x1, y1 }, n) => (x0, y0, x1, y1, n),
            other => panic!("{other:?}"),
        };
        // 160 x 120 rounded up to 160 x 128, its corner on multiples of 32.
        assert_eq!(crop(640, 480), (224, 160, 384, 288, 160 * 128));
        // A frame under 32 pixels across is its own crop.
        assert_eq!(crop(24, 18), (0, 0, 24, 18, 24 * 18));
        assert_eq!(crop(1, 1), (0, 0, 1, 1, 1));
    }
}
