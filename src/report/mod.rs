//! Time against error: every method and setting on a scene, measured against a brute-force
//! reference on seeded pixels (issue 5's report). `lightcuts bench` runs it and writes the
//! table and the plots.
//!
//! Per scene: brute force renders `pixels` seeded pixels (the reference; its full-frame time
//! is that time scaled by the pixel count, and says so). Each setting then renders the full
//! frame `runs` times (the median is reported) and its first run's values at the reference's
//! pixels give the error. Every method keys its random numbers by pixel, so the full frame's
//! pixel is the pixel a subset render would give. A setting whose first run would take longer
//! than `max_seconds` is timed on the subset instead and scaled, and says so (not swz94,
//! fernandez02, donikian06 or reconstruction, whose per-tile work or image samples the
//! scattered pixels do not share).

mod output;
mod plot;

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

pub use output::{write_json, write_markdown};
pub use plot::write_plot;

use crate::error::Result;
use crate::image::{PixelSamples, compare};
use crate::render::{Pixels, Prepared, RenderOptions, RenderOutput, Selection, render};
use crate::scene::{Method, Scene, Settings};

/// One method with its parameter: the threshold of lightcuts, reconstruction and mdlc, the samples per eye ray of
/// power, light-bvh and swz94 (sample points per region of fernandez02, light samples per
/// pixel per pass of donikian06), the untested fraction of ward91; none for brute force.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Setting {
    /// The integrator.
    #[serde(serialize_with = "method_name")]
    pub method: Method,
    /// Its parameter.
    pub value: Option<f64>,
}

fn method_name<S: serde::Serializer>(m: &Method, s: S) -> std::result::Result<S::Ok, S::Error> {
    s.serialize_str(m.name())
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
    /// longer than this is timed on the subset and scaled instead.
    pub max_seconds: f64,
    /// What to measure.
    pub settings: Vec<Setting>,
}

/// One setting's figures.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    /// The method and parameter.
    pub setting: Setting,
    /// `setting.label()`.
    pub label: String,
    /// Full-frame seconds: the median of the runs, or the subset's time scaled.
    pub seconds: f64,
    /// Whether `seconds` was scaled from the subset.
    pub scaled: bool,
    /// Shadow rays per eye ray.
    pub shadow_rays_per_eye_ray: f64,
    /// Relative RMSE against the reference on its pixels.
    pub relative_rmse: f64,
    /// Fraction of those pixels over 2% relative error.
    pub fraction_over_2_percent: f64,
    /// Their largest relative error.
    pub max_relative_error: f64,
}

/// A scene's figures.
#[derive(Clone, Debug, Serialize)]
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
fn scene_name(path: &Path) -> String {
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
        // The subset first: it predicts the full frame's time, and gives the errors of a
        // setting too slow for the full frame.
        let sub = render(&prepared, &setting.options(seed, config.threads, subset))?;
        let predicted = sub.seconds * frame / pixels.max(1) as f64;
        // swz94, fernandez02 and donikian06 pay for work per tile, and reconstruction for
        // image samples shared by the pixels around them, which scattered pixels do not
        // share: their time on them does not predict their time on the frame, so they are
        // always timed there.
        let may_scale = !matches!(
            setting.method,
            Method::Swz94 | Method::Fernandez02 | Method::Donikian06 | Method::Reconstruction
        );
        let (seconds, scaled, values, rays) = if may_scale && predicted > config.max_seconds {
            let rays = rays_per_eye_ray(&sub);
            (predicted, true, sub.pixels.into_samples(), rays)
        } else {
            let full = setting.options(seed, config.threads, Selection::Full);
            let mut times = Vec::with_capacity(config.runs);
            let first = render(&prepared, &full)?;
            times.push(first.seconds);
            for _ in 1..config.runs {
                times.push(render(&prepared, &full)?.seconds);
            }
            times.sort_by(f64::total_cmp);
            let rays = rays_per_eye_ray(&first);
            let values = at_pixels(first.pixels, &reference);
            (times[times.len() / 2], false, values, rays)
        };
        let e = compare(&reference, &values, 0.02).map_err(crate::error::Error::Internal)?;
        rows.push(Row {
            setting: *setting,
            label: setting.label(),
            seconds,
            scaled,
            shadow_rays_per_eye_ray: rays,
            relative_rmse: e.relative_rmse,
            fraction_over_2_percent: e.fraction_over_threshold,
            max_relative_error: e.max_relative_error,
        });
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
