//! `swz94`: important lights per region, the rest sampled, after Shirley, Wang and Zimmerman,
//! "Monte Carlo techniques for direct lighting calculations" (1994; ACM Transactions on
//! Graphics 15(1), 1996): the lights that matter in a part of the scene are each given a
//! shadow ray, and the many dim ones are estimated together from a few drawn at random.
//!
//! What is implemented:
//! - Regions are image tiles of `TILE` x `TILE` pixels (the paper subdivides the scene into
//!   cells in space; for eye rays an image tile is a region of coherent shading points,
//!   simpler and with no world-space resolution to tune).
//! - A region's important lights come from `POINTS` x `POINTS` sample points: eye rays through
//!   jittered strata of the tile, seeded by the region's index alone. At each point that is
//!   lit, every light's share of the unoccluded total (luminance of M * G * I) is computed;
//!   a light is important when its mean share over those points exceeds 1 / N, N the
//!   samples: at most N important lights per region. Each region is estimated once, by the
//!   first thread that needs it, with a result that does not depend on which thread it is.
//! - At each shading point every important light gets a shadow ray (its exact M * G * V * I),
//!   and N lights are drawn among the unimportant ones in proportion to their power (the
//!   luminance of flux, as `power` draws them), stratified, each estimated by f / (N p) with p
//!   the light's share of the unimportant power. This draws from the region's light list with
//!   no per-region table over all lights (a region's table is its important lights and the
//!   runs of lights between them), so that memory stays O(N) per region for any light count.
//!
//! Unbiased: the important lights are summed exactly, and every unimportant light that can
//! contribute has positive intensity, so positive power and p > 0. Not counted in the stats:
//! the regions' sample eye rays (one per `TILE^2 / POINTS^2` pixels), which trace no shadow
//! rays but evaluate every light.

use std::cell::RefCell;
use std::sync::OnceLock;

use glam::{Vec2, Vec3};

use super::Counters;
use super::integrator::{Integrator, SampleKey};
use super::light_sampling::Gather;
use super::shading::ShadingPoint;
use crate::color::luminance;
use crate::embree;
use crate::lights::{LightSampler, LightSet, PowerDistribution, SampledLight};
use crate::sampling::{Rng, Stream};
use crate::scene::{Camera, Scene};

/// Side of a region, pixels.
pub const TILE: u32 = 8;

/// Sample points per side of a region that estimate the lights' contributions.
pub const POINTS: u32 = 2;

/// A run of unimportant lights with positive power: flat indices `start..end`, whose power
/// starts at `offset` of the region's unimportant power.
#[derive(Clone, Copy, Debug)]
struct Run {
    offset: f64,
    start: u32,
    end: u32,
}

/// What a region knows: its important lights and how to draw among the others.
#[derive(Clone, Debug, Default)]
struct Region {
    /// Flat indices of the important lights, ascending.
    important: Vec<u32>,
    /// The runs of unimportant lights between them, in light order.
    runs: Vec<Run>,
    /// The unimportant lights' power, W.
    power: f64,
}

impl Region {
    /// The region with `important` lights (ascending), the rest drawn by `power`.
    fn new(important: Vec<u32>, power: &PowerDistribution, lights: u32) -> Region {
        let (mut runs, mut total, mut start) = (Vec::new(), 0.0, 0);
        for end in important.iter().copied().chain([lights]) {
            let p = power.before(end) - power.before(start);
            if end > start && p > 0.0 {
                runs.push(Run {
                    offset: total,
                    start,
                    end,
                });
                total += p;
            }
            start = end + 1;
        }
        Region {
            important,
            runs,
            power: total,
        }
    }
}

/// Draws among a region's unimportant lights in proportion to their power.
struct Unimportant<'r> {
    region: &'r Region,
    power: &'r PowerDistribution,
}

impl LightSampler for Unimportant<'_> {
    /// The unimportant light at `u` in [0, 1) of their power and its probability; `None`
    /// when they have no power.
    fn sample(&self, u: f64) -> Option<SampledLight> {
        let (region, power) = (self.region, self.power);
        if region.power <= 0.0 {
            return None;
        }
        let target = u * region.power;
        let run = region.runs[region.runs.partition_point(|r| r.offset <= target).max(1) - 1];
        let k = power.find(
            power.before(run.start) + (target - run.offset),
            run.start..run.end,
        );
        let (kind, index) = power.locate(k);
        Some(SampledLight {
            kind,
            index,
            p: power.weight(k) / region.power,
        })
    }
}

/// A thread's scratch for estimating a region, kept between regions.
#[derive(Default)]
struct Scratch {
    /// Every light's share of the total, summed over the sample points.
    shares: Vec<f64>,
    /// One sample point's non-zero contributions (flat index, luminance).
    point: Vec<(u32, f32)>,
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

/// Important lights per image tile plus draws among the rest.
pub struct Swz94<'a> {
    lights: &'a LightSet,
    power: &'a PowerDistribution,
    scene: &'a Scene,
    rays: &'a embree::Scene,
    camera: Camera,
    samples: u32,
    seed: u64,
    tiles_x: u32,
    regions: Vec<OnceLock<Region>>,
}

impl<'a> Swz94<'a> {
    /// The integrator for `scene`'s film, with `samples` draws per shading point (and a share
    /// of 1 / `samples` making a light important), seeded by `seed`.
    pub fn new(
        scene: &'a Scene,
        lights: &'a LightSet,
        power: &'a PowerDistribution,
        rays: &'a embree::Scene,
        samples: u32,
        seed: u64,
    ) -> Swz94<'a> {
        let tiles_x = scene.film.width.div_ceil(TILE);
        let tiles = tiles_x as usize * scene.film.height.div_ceil(TILE) as usize;
        Swz94 {
            lights,
            power,
            scene,
            rays,
            camera: scene.camera(),
            samples,
            seed,
            tiles_x,
            regions: (0..tiles).map(|_| OnceLock::new()).collect(),
        }
    }

    fn region(&self, key: SampleKey) -> &Region {
        let (tx, ty) = (key.x / TILE, key.y / TILE);
        let id = ty * self.tiles_x + tx;
        self.regions[id as usize].get_or_init(|| self.estimate(tx, ty, id))
    }

    /// The important lights of tile (`tx`, `ty`), index `id`: from its sample points only.
    fn estimate(&self, tx: u32, ty: u32, id: u32) -> Region {
        let film = self.scene.film;
        let (x0, y0) = (tx * TILE, ty * TILE);
        let size = Vec2::new(
            ((x0 + TILE).min(film.width) - x0) as f32,
            ((y0 + TILE).min(film.height) - y0) as f32,
        );
        let mut rng = Rng::new(self.seed, Stream::Regions, &[id as u64]);
        let important = SCRATCH.with_borrow_mut(|Scratch { shares, point }| {
            shares.clear();
            shares.resize(self.lights.len(), 0.0);
            let mut lit = 0u32;
            for s in 0..POINTS * POINTS {
                let stratum = Vec2::new((s % POINTS) as f32, (s / POINTS) as f32);
                let jitter = Vec2::new(rng.next_f32(), rng.next_f32());
                let film_point =
                    Vec2::new(x0 as f32, y0 as f32) + (stratum + jitter) / POINTS as f32 * size;
                let ray = self.camera.ray(film_point);
                let Some(hit) = self.rays.intersect(&ray) else {
                    continue;
                };
                let sp = ShadingPoint::new(self.scene, &ray, &hit);
                point.clear();
                let mut total = 0.0f64;
                sp.for_each_term(self.lights, |flat, t, i| {
                    let c = luminance(t.mg * i);
                    if c > 0.0 {
                        point.push((flat, c));
                        total += c as f64;
                    }
                });
                if total > 0.0 {
                    lit += 1;
                    for &(flat, c) in point.iter() {
                        shares[flat as usize] += c as f64 / total;
                    }
                }
            }
            // Mean share over the lit points > 1 / N.
            let cut = lit as f64 / self.samples as f64;
            (0..shares.len() as u32)
                .filter(|&f| shares[f as usize] > cut)
                .collect()
        });
        Region::new(important, self.power, self.lights.len() as u32)
    }
}

impl Integrator for Swz94<'_> {
    fn radiance(&self, sp: &ShadingPoint, key: SampleKey, counters: &mut Counters) -> Vec3 {
        let region = self.region(key);
        let n = self.samples;
        let size = region.important.len() as u64 + n as u64;
        counters.record_cut(size, size, false);
        let mut rng = Rng::new(
            self.seed,
            Stream::Unimportant,
            &[key.pixel, key.sample as u64],
        );
        Gather::run(sp, self.lights, self.rays, counters, |g| {
            for &flat in &region.important {
                let (kind, index) = self.lights.locate(flat);
                g.add(kind, index, 1.0);
            }
            let unimportant = Unimportant {
                region,
                power: self.power,
            };
            g.sample(&unimportant, n, &mut rng);
        })
    }
}
