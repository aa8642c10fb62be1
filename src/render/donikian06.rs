//! `donikian06`: iterative adaptive sampling, after Donikian, Walter, Bala, Fernandez and
//! Greenberg, "Accurate direct illumination using iterative adaptive sampling" (IEEE TVCG
//! 12(3), 2006): the image is split into 8 x 8 pixel blocks, and in passes each pixel draws
//! a few lights from a pdf built from what the earlier passes measured in the pixel, its
//! block and the neighbouring blocks; the pixel stops once its estimated noise is under a
//! threshold. Lights that are occluded or far lose probability, the few that light a block
//! gain it: visibility and spatial coherence are learnt, not bounded.
//!
//! What is implemented:
//! - Blocks of `BLOCK` x `BLOCK` pixels (the paper's size), grouped in regions of `REGION`
//!   x `REGION` blocks. A region runs all its passes at once, by the first thread that needs
//!   one of its pixels, from the region alone (its pixels' eye rays are those of the pixel
//!   loop, regenerated): no result depends on the thread or the order. A block's neighbours
//!   are the up to 8 blocks around it within its region (not across regions, which would
//!   chain every region to the next).
//! - Pass 0 draws by the light trees' importance at the gather point (light-bvh's sampler,
//!   [`BvhLightSampler`]). From pass 1 on, a gather point draws from the mixture
//!   `DEFENSIVE` x that importance + the rest split evenly between the block pdf (each
//!   light's mean measured contribution, luminance of M * G * V * I, over the samples of the
//!   block and its neighbours in all earlier passes) and the pixel pdf (the same over the
//!   pixel's own samples); a part with no measured light gives its share to the others. A
//!   draw's probability is the mixture's, every part's pdf of that light summed
//!   ([`BvhAt::probability`] walks the light's path up its tree). The importance part keeps
//!   every light that can contribute at p > 0: each pass's estimate sum f / (n p) is
//!   unbiased.
//! - Why the importance and not power as the defensive part (our choice; the paper learns
//!   from whatever the first pass found): power does not see distance, and a dim light close
//!   to a wall, drawn by power with a tiny probability and by the histograms only once it has
//!   been drawn, weighed so much in the pixel that drew it that one pixel decided a render's
//!   RMSE (19% against 2.2% now on the test room, 6.0% against 3.3% on the 20,000-light room,
//!   docs/benchmarks.md). It costs a descent per draw of the importance part and, for
//!   every draw, a walk up the drawn light's tree.
//! - N = `--samples` draws per pixel per pass, shared among its eye rays (each at least
//!   one), each eye ray's stratified over the mixture. Pass 0 only learns; the pixel's value
//!   is the mean of the estimates of passes 1 on, pass k weighted by k (later passes draw
//!   from better pdfs), and it stops after at least `MIN_PASSES` passes once the standard
//!   error of that mean (from the spread of the pass estimates, in luminance) is at most
//!   `NOISE` of the larger of its mean and `FLOOR` of the region's mean, or after
//!   `MAX_PASSES`.
//!
//! Cost: N to `MAX_PASSES` x N shadow rays per pixel, one per draw, plus per pass and block
//! a merge of its neighbourhood's measurements (up to one entry per light) and per pixel
//! and pass one of its own. A subset of pixels (`--pixels`) pays for their whole regions.
//! The stopping rule, which looks at the estimates, leaves a small bias (a pixel whose passes
//! happen to agree stops early); it shrinks as N grows.

use std::collections::BTreeMap;
use std::sync::OnceLock;

use glam::Vec3;

use super::Counters;
use super::integrator::{Pixel, PixelIntegrator};
use super::light_sampling::weigh;
use super::sensor::eye_rays;
use super::shading::{ShadingPoint, intensity};
use crate::color::luminance;
use crate::embree;
use crate::lights::{LightCounts, LightSampler, LightSet};
use crate::lighttree::{BvhAt, BvhLightSampler, LightTrees};
use crate::sampling::{Rng, Stream};
use crate::scene::{Camera, Scene};

/// Side of a block, pixels (the paper's 8 x 8).
pub const BLOCK: u32 = 8;
/// Side of a region, blocks: the neighbourhood a block's pdf can draw on.
pub const REGION: u32 = 4;
/// Passes at most.
pub const MAX_PASSES: u32 = 16;
/// Passes at least: the learning pass and three to estimate the noise from.
pub const MIN_PASSES: u32 = 4;
/// A pixel stops when the standard error of its value is at most this share of it.
pub const NOISE: f64 = 0.01;
/// ... or of this share of the region's mean, for dark pixels.
pub const FLOOR: f64 = 0.1;
/// The share of the light trees' importance in the mixture after the first pass.
pub const DEFENSIVE: f64 = 0.2;

/// Each light's measured contribution: sum of luminance of M * G * V * I and samples.
type Tally = BTreeMap<u32, (f64, u32)>;

fn add(tally: &mut Tally, flat: u32, f: f64) {
    let e = tally.entry(flat).or_insert((0.0, 0));
    e.0 += f;
    e.1 += 1;
}

/// A pdf over the lights with a measured positive mean contribution.
#[derive(Default)]
struct Histogram {
    /// (flat index, weight), ascending by index.
    lights: Vec<(u32, f64)>,
    /// Running sums of the weights.
    cdf: Vec<f64>,
}

impl Histogram {
    /// The histogram of the mean contributions of `tallies`, summed.
    fn new<'t>(tallies: impl Iterator<Item = &'t Tally>) -> Histogram {
        let mut sum: Tally = BTreeMap::new();
        for t in tallies {
            for (&flat, &(f, n)) in t {
                let e = sum.entry(flat).or_insert((0.0, 0));
                e.0 += f;
                e.1 += n;
            }
        }
        let mut h = Histogram::default();
        let mut total = 0.0;
        for (flat, (f, n)) in sum {
            if f > 0.0 {
                total += f / n as f64;
                h.lights.push((flat, f / n as f64));
                h.cdf.push(total);
            }
        }
        h
    }

    fn total(&self) -> f64 {
        self.cdf.last().copied().unwrap_or(0.0)
    }

    /// The light at `u` in [0, 1); the histogram must not be empty.
    fn sample(&self, u: f64) -> u32 {
        let k = self.cdf.partition_point(|&c| c <= u * self.total());
        self.lights[k.min(self.lights.len() - 1)].0
    }

    /// The probability of light `flat`.
    fn pdf(&self, flat: u32) -> f64 {
        match self.lights.binary_search_by_key(&flat, |l| l.0) {
            Ok(i) => self.lights[i].1 / self.total(),
            Err(_) => 0.0,
        }
    }
}

/// The mixture a gather point draws from in a pass: the light trees' importance at the point
/// (light-bvh's sampler, the defensive part) and the learnt histograms, with their shares.
struct Mixture<'h> {
    at: BvhAt<'h>,
    counts: LightCounts,
    parts: [(f64, Option<&'h Histogram>); 3],
}

impl Mixture<'_> {
    /// A light at `u` in [0, 1) and its probability under the whole mixture, or `None` when
    /// this draw gives no light (the trees' descent met a dead end, below which no light can
    /// light the point).
    fn sample(&self, u: f64) -> Option<(u32, f64)> {
        let mut start = 0.0;
        let mut drawn = None;
        for &(share, h) in &self.parts {
            // Rounding may put u past the last part: it then falls to the last one.
            if share > 0.0 {
                let v = ((u - start) / share).clamp(0.0, 1.0 - f64::EPSILON);
                drawn = Some((v, h));
                if u < start + share {
                    break;
                }
            }
            start += share;
        }
        let flat = match drawn? {
            (v, None) => {
                let l = self.at.sample(v)?;
                self.counts.flat(l.kind, l.index)
            }
            (v, Some(h)) => h.sample(v),
        };
        let p = self
            .parts
            .iter()
            .map(|&(share, h)| {
                share
                    * match h {
                        None => {
                            let (kind, index) = self.counts.locate(flat);
                            self.at.probability(kind, index)
                        }
                        Some(h) => h.pdf(flat),
                    }
            })
            .sum();
        Some((flat, p))
    }
}

/// What a region gives each of its pixels.
#[derive(Clone, Copy, Debug, Default)]
struct PixelResult {
    reflected: Vec3,
    clamped: f64,
    shadow_rays: u64,
    samples: u64,
}

/// A region's pixels, row-major over the part of the region inside the frame.
struct Region {
    x0: u32,
    y0: u32,
    width: u32,
    pixels: Vec<PixelResult>,
}

/// One pixel while its region runs its passes.
struct State<'a> {
    x: u32,
    y: u32,
    block: usize,
    points: Vec<(ShadingPoint<'a>, f32)>,
    tally: Tally,
    /// Sums over the counted passes of the weighted estimate and of the weights, and the
    /// weighted luminance clamping took.
    sum: Vec3,
    weights: f64,
    weights_sq: f64,
    clamped: f64,
    /// The counted passes' estimates, luminance.
    passes: Vec<f64>,
    done: bool,
    result: PixelResult,
}

/// A pending draw: its pixel's gather point weight applied.
struct Draw {
    flat: u32,
    value: Vec3,
    lost: f32,
    f: f64,
}

/// Iterative adaptive sampling per image block.
pub struct Donikian06<'a> {
    lights: &'a LightSet,
    sampler: BvhLightSampler,
    scene: &'a Scene,
    rays: &'a embree::Scene,
    camera: Camera,
    samples: u32,
    seed: u64,
    regions_x: u32,
    regions: Vec<OnceLock<Region>>,
}

impl<'a> Donikian06<'a> {
    /// The integrator for `scene`'s film, `samples` draws per pixel per pass, seeded by
    /// `seed`, its defensive pdf the importance in `trees` (over `lights`).
    pub fn new(
        scene: &'a Scene,
        lights: &'a LightSet,
        trees: &LightTrees,
        rays: &'a embree::Scene,
        samples: u32,
        seed: u64,
    ) -> Donikian06<'a> {
        let side = BLOCK * REGION;
        let regions_x = scene.film.width.div_ceil(side);
        let regions = regions_x as usize * scene.film.height.div_ceil(side) as usize;
        Donikian06 {
            lights,
            sampler: BvhLightSampler::new(trees),
            scene,
            rays,
            camera: scene.camera(),
            samples,
            seed,
            regions_x,
            regions: (0..regions).map(|_| OnceLock::new()).collect(),
        }
    }

    /// Runs every pass of region (`rx`, `ry`).
    fn run(&self, rx: u32, ry: u32) -> Region {
        let film = self.scene.film;
        let side = BLOCK * REGION;
        let (x0, y0) = (rx * side, ry * side);
        let (x1, y1) = ((x0 + side).min(film.width), (y0 + side).min(film.height));
        let mut states: Vec<State> = Vec::with_capacity(((x1 - x0) * (y1 - y0)) as usize);
        for y in y0..y1 {
            for x in x0..x1 {
                let mut points = Vec::new();
                for eye in eye_rays(&self.camera, film.width, film.spp, self.seed, (x, y), false) {
                    if let Some(hit) = self.rays.intersect(&eye.ray) {
                        points.push((ShadingPoint::new(self.scene, &eye.ray, &hit), eye.weight));
                    }
                }
                let block = ((y - y0) / BLOCK * REGION + (x - x0) / BLOCK) as usize;
                states.push(State {
                    x,
                    y,
                    block,
                    points,
                    tally: Tally::new(),
                    sum: Vec3::ZERO,
                    weights: 0.0,
                    weights_sq: 0.0,
                    clamped: 0.0,
                    passes: Vec::new(),
                    done: false,
                    result: PixelResult::default(),
                });
            }
        }
        let blocks = (REGION * REGION) as usize;
        let mut tallies: Vec<Tally> = vec![Tally::new(); blocks];
        let mut region_mean = 0.0;
        let mut rays = Vec::new();
        let mut blocked = Vec::new();
        let mut draws = Vec::new();
        for pass in 0..MAX_PASSES {
            let histograms: Vec<Histogram> = (0..blocks)
                .map(|b| Histogram::new(neighbourhood(b).map(|n| &tallies[n])))
                .collect();
            let mut measured: Vec<Tally> = vec![Tally::new(); blocks];
            let mut pass_luminance = 0.0;
            for s in states.iter_mut().filter(|s| !s.done) {
                let own = if pass > 0 {
                    Histogram::new(std::iter::once(&s.tally))
                } else {
                    Histogram::default()
                };
                let pixel = s.y as u64 * film.width as u64 + s.x as u64;
                let mut rng = Rng::new(self.seed, Stream::Adaptive, &[pixel, pass as u64]);
                draws.clear();
                rays.clear();
                let h = s.points.len() as u32;
                for (g, (sp, strength)) in s.points.iter().enumerate() {
                    let g = g as u32;
                    let n = (self.samples / h + (g < self.samples % h) as u32).max(1);
                    let mixture = self.mixture(sp, pass, &histograms[s.block], &own);
                    // Stratified per gather point: each draws from the whole mixture.
                    for k in 0..n {
                        let u = (k as f64 + rng.next_f64()) / n as f64;
                        s.result.samples += 1;
                        let Some((flat, p)) = mixture.sample(u) else {
                            continue;
                        };
                        let (kind, index) = self.lights.locate(flat);
                        let i = intensity(self.lights, kind, index);
                        match sp.term(self.lights, kind, index) {
                            Some(t) => {
                                let (value, lost) = weigh(t.mg, t.clamped, i, n as f64 * p);
                                draws.push(Draw {
                                    flat,
                                    value: value * *strength,
                                    lost: lost * strength,
                                    f: luminance(t.mg * i) as f64,
                                });
                                rays.push(t.ray);
                            }
                            // Measured: this light gives nothing here.
                            None => add(&mut s.tally, flat, 0.0),
                        }
                    }
                }
                blocked.resize(rays.len(), false);
                self.rays.occluded_batch(&rays, &mut blocked[..rays.len()]);
                s.result.shadow_rays += rays.len() as u64;
                let (mut estimate, mut lost) = (Vec3::ZERO, 0.0f64);
                for (d, &b) in draws.iter().zip(&blocked) {
                    let f = if b { 0.0 } else { d.f };
                    add(&mut s.tally, d.flat, f);
                    add(&mut measured[s.block], d.flat, f);
                    if !b {
                        estimate += d.value;
                        lost += d.lost as f64;
                    }
                }
                let l = luminance(estimate) as f64;
                pass_luminance += l;
                if pass == 0 {
                    continue;
                }
                // Later passes draw from better pdfs: weighted by the pass number, fixed in
                // advance so that the weighted mean stays unbiased.
                let w = pass as f64;
                s.passes.push(l);
                s.sum += estimate * w as f32;
                s.weights += w;
                s.weights_sq += w * w;
                s.clamped += lost * w;
                s.done = s.points.is_empty() || converged(s, pass, region_mean);
            }
            if pass == 0 {
                region_mean = pass_luminance / states.len().max(1) as f64;
            }
            for (t, m) in tallies.iter_mut().zip(measured) {
                for (flat, (f, n)) in m {
                    let e = t.entry(flat).or_insert((0.0, 0));
                    e.0 += f;
                    e.1 += n;
                }
            }
            if states.iter().all(|s| s.done) {
                break;
            }
        }
        Region {
            x0,
            y0,
            width: x1 - x0,
            pixels: states
                .into_iter()
                .map(|s| {
                    let w = s.weights.max(1.0);
                    PixelResult {
                        reflected: s.sum / w as f32,
                        clamped: s.clamped / w,
                        ..s.result
                    }
                })
                .collect(),
        }
    }

    /// The pdf of `pass` at gather point `sp` of a pixel of a block with neighbourhood
    /// histogram `block` and its own histogram `own`.
    fn mixture<'h>(
        &'h self,
        sp: &ShadingPoint,
        pass: u32,
        block: &'h Histogram,
        own: &'h Histogram,
    ) -> Mixture<'h> {
        let (has_block, has_own) = (block.total() > 0.0, own.total() > 0.0);
        let rest = 1.0 - DEFENSIVE;
        let parts = match (pass > 0, has_block, has_own) {
            (true, true, true) => [
                (DEFENSIVE, None),
                (rest / 2.0, Some(block)),
                (rest / 2.0, Some(own)),
            ],
            (true, true, false) => [(DEFENSIVE, None), (rest, Some(block)), (0.0, None)],
            (true, false, true) => [(DEFENSIVE, None), (rest, Some(own)), (0.0, None)],
            _ => [(1.0, None), (0.0, None), (0.0, None)],
        };
        Mixture {
            at: self.sampler.at(sp.p, sp.n),
            counts: self.lights.counts(),
            parts,
        }
    }
}

/// Whether pixel `s`, after `pass`, has its value's standard error under the threshold.
fn converged(s: &State, pass: u32, region_mean: f64) -> bool {
    if pass + 1 < MIN_PASSES {
        return false;
    }
    let k = s.passes.len() as f64;
    let mean = luminance(s.sum) as f64 / s.weights;
    // The passes' spread about their plain mean (an over-estimate for the later, better
    // passes), and the weighted mean's standard error had every pass that spread.
    let plain = s.passes.iter().sum::<f64>() / k;
    let var = s.passes.iter().map(|l| (l - plain).powi(2)).sum::<f64>() / (k - 1.0);
    let standard_error = (var * s.weights_sq).sqrt() / s.weights;
    standard_error <= NOISE * mean.max(FLOOR * region_mean)
}

/// Block `b` of a region and the up to 8 blocks around it inside the region.
fn neighbourhood(b: usize) -> impl Iterator<Item = usize> {
    let r = REGION as i64;
    let (bx, by) = (b as i64 % r, b as i64 / r);
    (-1..=1i64).flat_map(move |dy| {
        (-1..=1i64).filter_map(move |dx| {
            let (x, y) = (bx + dx, by + dy);
            ((0..r).contains(&x) && (0..r).contains(&y)).then_some((y * r + x) as usize)
        })
    })
}

impl PixelIntegrator for Donikian06<'_> {
    fn pixel(&self, pixel: &Pixel, counters: &mut Counters) -> Vec3 {
        let side = BLOCK * REGION;
        let (rx, ry) = (pixel.key.x / side, pixel.key.y / side);
        let region =
            self.regions[(ry * self.regions_x + rx) as usize].get_or_init(|| self.run(rx, ry));
        let i = (pixel.key.y - region.y0) * region.width + (pixel.key.x - region.x0);
        let r = region.pixels[i as usize];
        counters.shadow_rays += r.shadow_rays;
        counters.record_cut(r.samples, r.samples, false);
        counters.clamped_luminance += r.clamped;
        counters.reflected_luminance += luminance(r.reflected) as f64;
        r.reflected
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_block_has_its_neighbours_inside_the_region_only() {
        let corner: Vec<usize> = neighbourhood(0).collect();
        assert_eq!(corner, vec![0, 1, 4, 5]);
        assert_eq!(neighbourhood(5).count(), 9);
        assert_eq!(neighbourhood(15).count(), 4);
    }

    #[test]
    fn a_histogram_draws_in_proportion_to_mean_contributions() {
        let mut t = Tally::new();
        add(&mut t, 3, 1.0);
        add(&mut t, 3, 3.0);
        add(&mut t, 7, 6.0);
        add(&mut t, 9, 0.0);
        let h = Histogram::new(std::iter::once(&t));
        assert_eq!(h.lights, vec![(3, 2.0), (7, 6.0)]);
        assert!((h.pdf(3) - 0.25).abs() < 1e-12 && h.pdf(9) == 0.0);
        assert_eq!((h.sample(0.2), h.sample(0.3)), (3, 7));
    }
}
