//! Rendering: eye rays over the selected pixels, in parallel chunks on rayon, each hit shaded
//! by an integrator: brute force (the reference), Lightcuts, its reconstruction cuts,
//! multidimensional lightcuts, or one of the baselines they are measured against (`power`,
//! `light-bvh`, `ward91`, `swz94`, `fernandez02`, `donikian06`).
//! Every pixel's value depends only on the seed and the pixel, never on the thread that
//! rendered it.

mod batch;
mod brute;
mod donikian06;
mod fernandez02;
mod integrator;
mod light_bvh;
mod light_sampling;
mod lightcuts;
mod mdlc;
mod power;
mod prepared;
mod prepared_file;
mod reconstruction;
mod sensor;
mod shading;
mod stats;
mod swz94;
mod ward91;

use std::time::Instant;

use glam::Vec3;
use rayon::prelude::*;

pub use brute::Brute;
pub use donikian06::Donikian06;
pub use fernandez02::Fernandez02;
pub use integrator::{
    GatherPoint, Integrator, PerPoint, Pixel, PixelIntegrator, PixelKey, SampleKey,
};
pub use light_bvh::LightBvh;
pub use lightcuts::Lightcuts;
pub use mdlc::Mdlc;
pub use power::Power;
pub use prepared::Prepared;
pub use prepared_file::{
    AsWritten, FORMAT_VERSION, MAGIC, PreparedFile, PreparedHeader, layout_probe,
    representative_sets, write_prepared,
};
pub use reconstruction::Reconstruction;
pub use sensor::{SensorSample, eye_rays};
pub use shading::{LightTerm, ShadingPoint, intensity};
pub use stats::{Counters, IndirectReport, RenderStats, Seconds};
pub use swz94::Swz94;
pub use ward91::Ward91;
/// The tile and region sizes of the per-tile methods, for the report's crop that must hold
/// whole ones.
pub(crate) use {
    donikian06::{BLOCK as DONIKIAN06_BLOCK, REGION as DONIKIAN06_REGION},
    fernandez02::TILE as FERNANDEZ02_TILE,
    swz94::TILE as SWZ94_TILE,
};

use crate::embree::{OcclusionTime, Tracing, ticks};
use crate::error::{Error, Result};
use crate::image::{Image, PixelSamples, Tile, Tiling};
use crate::sampling::{Rng, Stream};
use crate::scene::{Camera, Medium, MethodSettings, Placement, Portals};

/// Which pixels to render.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Selection {
    /// The whole frame.
    Full,
    /// The pixels with x0 <= x < x1 and y0 <= y < y1.
    Crop {
        /// First column.
        x0: u32,
        /// First row.
        y0: u32,
        /// One past the last column.
        x1: u32,
        /// One past the last row.
        y1: u32,
    },
    /// This many distinct pixels drawn by the seed.
    Subset(usize),
    /// The rows of one tile of a tiling of the frame, every column.
    Tile {
        /// How the frame's rows are dealt to the tiles.
        tiling: Tiling,
        /// Which tile.
        tile: Tile,
    },
}

/// The rows of the blocks `render --tile` deals to tiles ([`Tiling`]) for `settings`: 1 for
/// the methods that render pixel by pixel; for those that share work over image regions the
/// regions' height, so that each region is computed by one tile only (as a whole render
/// computes it once).
pub fn tile_block(settings: &MethodSettings) -> u32 {
    match settings {
        MethodSettings::Swz94 { .. } => swz94::TILE,
        MethodSettings::Fernandez02 { .. } => fernandez02::TILE,
        MethodSettings::Donikian06 { .. } => donikian06::BLOCK * donikian06::REGION,
        MethodSettings::Reconstruction { spacing, .. } => *spacing,
        _ => 1,
    }
}

/// How to render.
#[derive(Clone, Copy, Debug)]
pub struct RenderOptions {
    /// The integrator and its settings.
    pub integrator: MethodSettings,
    /// The seed.
    pub seed: u64,
    /// Rendering threads; 0 for one per core.
    pub threads: usize,
    /// The pixels.
    pub selection: Selection,
    /// How batches of shadow rays go to Embree ([`Tracing::Single`]: `--no-batch`).
    pub tracing: Tracing,
}

impl RenderOptions {
    /// `integrator` (a method alone: with its default settings) on `selection` with seed 1
    /// and one thread per core.
    pub fn new(integrator: impl Into<MethodSettings>, selection: Selection) -> RenderOptions {
        RenderOptions {
            integrator: integrator.into(),
            seed: 1,
            threads: 0,
            selection,
            tracing: Tracing::default(),
        }
    }
}

/// Rendered pixel values.
#[derive(Clone, Debug)]
pub enum Pixels {
    /// The full frame or a crop of it.
    Image(Image),
    /// Scattered pixels (`Selection::Subset`).
    Samples(PixelSamples),
}

impl Pixels {
    /// The pixels with their frame positions, whichever way they were rendered.
    pub fn into_samples(self) -> PixelSamples {
        match self {
            Pixels::Image(image) => image.to_samples(),
            Pixels::Samples(samples) => samples,
        }
    }
}

/// The result of a render.
#[derive(Clone, Debug)]
pub struct RenderOutput {
    /// The pixels.
    pub pixels: Pixels,
    /// Mean cut size of each rendered pixel, in the order of the pixels.
    pub cut_sizes: Vec<f32>,
    /// Whether a cut of the pixel stopped at `max_cut` (lightcuts), in the order of the pixels.
    pub at_max_cut: Vec<bool>,
    /// Seconds each pixel took on its thread, in the order of the pixels (a measurement, as
    /// `seconds` is: it differs from run to run).
    pub pixel_seconds: Vec<f32>,
    /// Work done.
    pub counters: Counters,
    /// Seconds spent rendering.
    pub seconds: f64,
    /// Seconds spent inside Embree's occlusion calls, summed over threads (a measurement:
    /// not part of `counters`, which are the same for every run).
    pub shadow_ray_seconds: f64,
    /// Embree occlusion calls: one per shadow ray traced alone, one per batch.
    pub occlusion_calls: u64,
    /// Threads used.
    pub threads: usize,
}

/// A pixel's radiance, its mean cut size and whether a cut of it stopped at `max_cut`.
type PixelValue = ([f32; 3], f32, bool);

/// A chunk of pixels rendered: each pixel's value and clock ticks, the chunk's work and its
/// time inside Embree.
type Chunk = (Vec<(PixelValue, u64)>, Counters, OcclusionTime);

/// Pixels a parallel task renders: a few rows of a small image, or part of a row.
const CHUNK: usize = 256;

impl Selection {
    /// The selected pixels in row-major order, or a usage error if they do not fit the frame.
    pub fn pixels(self, width: u32, height: u32, seed: u64) -> Result<Vec<(u32, u32)>> {
        match self {
            Selection::Full => Ok((0..height)
                .flat_map(|y| (0..width).map(move |x| (x, y)))
                .collect()),
            Selection::Crop { x0, y0, x1, y1 } => {
                if x0 >= x1 || y0 >= y1 || x1 > width || y1 > height {
                    return Err(Error::Usage(format!(
                        "--crop {x0},{y0},{x1},{y1} is not a non-empty region of the {width}x{height} image"
                    )));
                }
                Ok((y0..y1)
                    .flat_map(|y| (x0..x1).map(move |x| (x, y)))
                    .collect())
            }
            Selection::Tile { tiling, tile } => {
                if tiling.height() != height || tiling.count() != tile.count {
                    return Err(Error::Internal(format!(
                        "tile {tile} is not of the {width}x{height} image"
                    )));
                }
                Ok(tiling
                    .rows(tile)
                    .flat_map(|y| (0..width).map(move |x| (x, y)))
                    .collect())
            }
            Selection::Subset(n) => {
                let total = width as usize * height as usize;
                if n == 0 || n > total {
                    return Err(Error::Usage(format!(
                        "--pixels {n}: the {width}x{height} image has {total} pixels"
                    )));
                }
                // The n pixels of smallest keyed hash: a uniform draw without replacement that
                // depends only on the seed and the frame size.
                let mut keyed: Vec<(u64, u32)> = (0..total as u32)
                    .map(|i| {
                        (
                            Rng::new(seed, Stream::PixelSubset, &[i as u64]).next_u64(),
                            i,
                        )
                    })
                    .collect();
                if n < total {
                    keyed.select_nth_unstable(n);
                }
                let mut chosen: Vec<u32> = keyed[..n].iter().map(|&(_, i)| i).collect();
                chosen.sort_unstable();
                Ok(chosen.into_iter().map(|i| (i % width, i / width)).collect())
            }
        }
    }
}

/// Renders the selected pixels of `prepared` with `options`.
pub fn render(prepared: &Prepared, options: &RenderOptions) -> Result<RenderOutput> {
    render_observed(prepared, options, &|_| {})
}

/// [`render`], calling `progress(pixels)` as each chunk of `pixels` pixels is done (from the
/// rendering threads, in no particular order).
pub fn render_observed(
    prepared: &Prepared,
    options: &RenderOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<RenderOutput> {
    if let Some(why) = prepared.scene.unsupported(options.integrator.method()) {
        return Err(Error::Usage(why));
    }
    let film = prepared.scene.film;
    let pixels = options
        .selection
        .pixels(film.width, film.height, options.seed)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.threads)
        .build()
        .map_err(|e| Error::Internal(format!("cannot start threads: {e}")))?;
    let sensor = Sensor {
        camera: prepared.scene.camera(),
        seed: options.seed,
        // Decided once, not per pixel: finding a moving vertex scans the geometry.
        motion: prepared.scene.view.shutter_open() && prepared.scene.geometry.moves(),
    };
    // In the pool: building an integrator may use threads (the packed light trees), never
    // more than the render's.
    let integrator = pool.install(|| integrator(prepared, options));

    let (start, start_ticks) = (Instant::now(), ticks());
    let chunks: Vec<Chunk> = pool.install(|| {
        pixels
            .par_chunks(CHUNK)
            .map(|chunk| {
                let mut counters = Counters::default();
                let mut points = Vec::new();
                // A chunk runs on one thread: its Embree time is that thread's growth.
                let occlusion = OcclusionTime::now();
                let values = chunk
                    .iter()
                    .map(|&xy| {
                        let before = ticks();
                        let value = pixel(
                            prepared,
                            &sensor,
                            integrator.as_ref(),
                            xy,
                            &mut points,
                            &mut counters,
                        );
                        (value, ticks().wrapping_sub(before))
                    })
                    .collect();
                let spent = OcclusionTime::now().since(occlusion);
                progress(chunk.len() as u64);
                (values, counters, spent)
            })
            .collect()
    });
    let seconds = start.elapsed().as_secs_f64();
    let seconds_per_tick = seconds / ticks().wrapping_sub(start_ticks).max(1) as f64;

    let mut counters = Counters::default();
    let mut values = Vec::with_capacity(pixels.len());
    let mut cut_sizes = Vec::with_capacity(pixels.len());
    let mut at_max_cut = Vec::with_capacity(pixels.len());
    let mut pixel_seconds = Vec::with_capacity(pixels.len());
    let mut occlusion = OcclusionTime::default();
    for (v, c, o) in chunks {
        occlusion.ticks += o.ticks;
        occlusion.calls += o.calls;
        for ((value, cut, at_max), spent) in v {
            values.push(value);
            cut_sizes.push(cut);
            at_max_cut.push(at_max);
            pixel_seconds.push((spent as f64 * seconds_per_tick) as f32);
        }
        counters += c;
    }
    let (w, h) = (film.width as usize, film.height as usize);
    let out = match options.selection {
        Selection::Full => Pixels::Image(Image::full(w, h, values)),
        Selection::Crop { x0, y0, x1, y1 } => Pixels::Image(Image {
            width: (x1 - x0) as usize,
            height: (y1 - y0) as usize,
            pixels: values,
            x0: x0 as usize,
            y0: y0 as usize,
            frame_width: w,
            frame_height: h,
        }),
        Selection::Tile { tiling, tile } => {
            // The rows from the tile's first to its last, the other tiles' zero.
            let (y0, y1) = tiling.window(tile);
            Pixels::Image(Image {
                width: w,
                height: (y1 - y0) as usize,
                pixels: tiling.spread(tile, &values, w),
                x0: 0,
                y0: y0 as usize,
                frame_width: w,
                frame_height: h,
            })
        }
        Selection::Subset(_) => Pixels::Samples(PixelSamples {
            frame_width: w,
            frame_height: h,
            pixels: pixels
                .iter()
                .zip(values)
                .map(|(&(x, y), c)| (x, y, c))
                .collect(),
        }),
    };
    Ok(RenderOutput {
        pixels: out,
        cut_sizes,
        at_max_cut,
        pixel_seconds,
        counters,
        seconds,
        shadow_ray_seconds: occlusion.ticks as f64 * seconds_per_tick,
        occlusion_calls: occlusion.calls,
        threads: pool.current_num_threads(),
    })
}

/// The integrator `options` name, over `prepared`.
fn integrator<'a>(
    prepared: &'a Prepared,
    options: &RenderOptions,
) -> Box<dyn PixelIntegrator + Send + 'a> {
    let seed = options.seed;
    match options.integrator {
        MethodSettings::Brute => Box::new(PerPoint(Brute {
            lights: &prepared.lights,
            rays: &prepared.rays,
        })),
        MethodSettings::Lightcuts(settings) => Box::new(PerPoint(Lightcuts::new(
            &prepared.lights,
            prepared.trees(),
            &prepared.rays,
            settings,
            options.tracing,
        ))),
        MethodSettings::Mdlc(settings) => Box::new(Mdlc::new(
            &prepared.lights,
            prepared.trees(),
            &prepared.rays,
            settings,
            seed,
            options.tracing,
        )),
        MethodSettings::Power { samples } => Box::new(PerPoint(Power {
            lights: &prepared.lights,
            power: prepared.power(),
            rays: &prepared.rays,
            samples,
            seed,
        })),
        MethodSettings::LightBvh { samples } => Box::new(PerPoint(LightBvh::new(
            &prepared.lights,
            prepared.trees(),
            &prepared.rays,
            samples,
            seed,
        ))),
        MethodSettings::Ward91 { fraction } => Box::new(PerPoint(Ward91 {
            lights: &prepared.lights,
            rays: &prepared.rays,
            fraction,
        })),
        MethodSettings::Swz94 { samples } => Box::new(PerPoint(Swz94::new(
            &prepared.scene,
            &prepared.lights,
            prepared.power(),
            &prepared.rays,
            samples,
            seed,
        ))),
        MethodSettings::Fernandez02 { samples } => Box::new(PerPoint(Fernandez02::new(
            &prepared.scene,
            &prepared.lights,
            &prepared.rays,
            samples,
            seed,
        ))),
        MethodSettings::Reconstruction { cut, spacing } => Box::new(PerPoint(Reconstruction::new(
            Lightcuts::new(
                &prepared.lights,
                prepared.trees(),
                &prepared.rays,
                cut,
                options.tracing,
            ),
            &prepared.scene,
            &prepared.rays,
            prepared.scene.camera(),
            spacing,
        ))),
        MethodSettings::Donikian06 { samples } => Box::new(Donikian06::new(
            &prepared.scene,
            &prepared.lights,
            prepared.trees(),
            &prepared.rays,
            samples,
            seed,
        )),
    }
}

/// Appends the scattering points of eye ray `eye` in `medium`, over its path through the
/// medium's box up to distance `tmax` (its surface hit, or infinity), as gather points:
/// `medium.gather_points` of them, one per stratum of the chosen placement, jittered
/// (stream `Medium`, keyed by pixel and eye ray). Each estimates the single-scattering
/// integral over its stratum (PBRT 3rd ed., section 15.2): its strength is the eye ray's
/// weight over (N pdf(t)), its tint the transmittance from the eye to it, and its M
/// sigma_s / (4 pi) (see [`ShadingPoint::in_medium`]).
fn scattering_points<'a>(
    medium: &'a Medium,
    portals: &'a Portals,
    eye: &SensorSample,
    tmax: f32,
    seed: u64,
    pixel: u64,
    points: &mut Vec<GatherPoint<'a>>,
) {
    let Some((t0, t1)) = medium.segment(eye.ray.origin, eye.ray.dir, tmax) else {
        return;
    };
    let n = medium.gather_points;
    let mut rng = Rng::new(seed, Stream::Medium, &[pixel, eye.sample as u64]);
    let sigma_t = medium.sigma_t();
    let length = t1 - t0;
    // Placement in transmittance: distances drawn by the density sigma e^(-sigma t) truncated
    // to the segment, sigma the mean extinction over the channels, so that every point
    // carries the same share of the light scattered toward the eye; in distance, uniform.
    let sigma = sigma_t.element_sum() / 3.0;
    let by_transmittance = medium.placement == Placement::Transmittance && sigma * length > 1e-4;
    let total = 1.0 - (-sigma * length).exp();
    for k in 0..n {
        let u = (k as f32 + rng.next_f32()) / n as f32;
        let (t, weight) = if by_transmittance {
            // The inverse of F(t) = (1 - e^(-sigma t)) / total; 1 / pdf = total / (sigma e^(-sigma t)).
            let t = (-(1.0 - u * total).ln() / sigma).min(length);
            (t, total / (sigma * (-sigma * t).exp()))
        } else {
            (u * length, length)
        };
        let p = eye.ray.origin + eye.ray.dir * (t0 + t);
        let tint = (-sigma_t * t).exp();
        points.push(GatherPoint {
            sp: ShadingPoint::in_medium(p, eye.ray.dir, eye.ray.time, tint, medium, portals),
            strength: eye.weight * weight / n as f32,
            sample: eye.sample,
            // Spread over the light trees' representative sets, by pixel, eye ray and point:
            // the points of one eye ray scatter alike (no normal, one phase function), so
            // were they to share their eye ray's set, their pairs with a light cluster would
            // all err the same way, and so would every pixel's (measured on the fog scene
            // without the temple, mdlc at 0.02: every pixel 4.7% too bright with the eye
            // ray's set; with spread sets and 64 of them, -0.04% on average, half the pixels
            // either way).
            set: (Rng::new(seed, Stream::Medium, &[pixel, eye.sample as u64, k as u64]).next_u64()
                >> 40) as u32,
        });
    }
}

/// What every pixel's eye rays share.
struct Sensor {
    camera: Camera,
    /// The render's seed.
    seed: u64,
    /// Whether the eye rays get shutter times (the shutter is open and something moves).
    motion: bool,
}

/// One pixel: its eye rays ([`eye_rays`]) traced, emission and background weighed in
/// directly, the hits handed to the integrator as gather points (in `points`, reused between
/// pixels); with the mean size of its cuts and whether one stopped at `max_cut`.
fn pixel<'a>(
    prepared: &'a Prepared,
    sensor: &Sensor,
    integrator: &dyn PixelIntegrator,
    (x, y): (u32, u32),
    points: &mut Vec<GatherPoint<'a>>,
    counters: &mut Counters,
) -> PixelValue {
    let before = *counters;
    counters.pixels += 1;
    let film = prepared.scene.film;
    points.clear();
    let mut direct = Vec3::ZERO;
    let medium = prepared.scene.medium.as_ref();
    let index = y as u64 * film.width as u64 + x as u64;
    let Sensor {
        camera,
        seed,
        motion,
    } = sensor;
    let seed = *seed;
    for eye in eye_rays(camera, film.width, film.spp, seed, (x, y), *motion) {
        counters.eye_rays += 1;
        let hit = prepared.rays.intersect(&eye.ray);
        if let Some(m) = medium {
            let tmax = hit.map_or(f32::INFINITY, |h| h.t);
            let before = points.len();
            let portals = &prepared.scene.portals;
            scattering_points(m, portals, &eye, tmax, seed, index, points);
            counters.shading_points += (points.len() - before) as u64;
        }
        match hit {
            Some(hit) => {
                let sp = ShadingPoint::new(&prepared.scene, &eye.ray, &hit);
                counters.shading_points += 1;
                direct += sp.emitted() * eye.weight;
                points.push(GatherPoint {
                    sp,
                    strength: eye.weight,
                    sample: eye.sample,
                    set: eye.sample,
                });
            }
            None => {
                let through = medium.map_or(Vec3::ONE, |m| {
                    m.transmittance(eye.ray.origin, eye.ray.dir, f32::INFINITY)
                });
                direct += prepared.scene.background(eye.ray.dir) * through * eye.weight
            }
        }
    }
    let key = PixelKey {
        x,
        y,
        pixel: y as u64 * film.width as u64 + x as u64,
    };
    let reflected = integrator.pixel(
        &Pixel {
            key,
            points,
            direct,
        },
        counters,
    );
    let cuts = counters.cuts - before.cuts;
    let cut = (counters.cut_nodes - before.cut_nodes) as f32 / cuts.max(1) as f32;
    (
        (direct + reflected).to_array(),
        cut,
        counters.at_max_cut > before.at_max_cut,
    )
}
