//! `light-bvh`: Monte Carlo with the light trees traversed stochastically by importance, after
//! Conty Estevez and Kulla, "Importance sampling of many lights with adaptive tree splitting"
//! (Proc. ACM Comput. Graph. Interact. Tech. 1(2), 2018), and pbrt-v4's `BVHLightSampler`
//! (Pharr, Jakob and Humphreys, Physically Based Rendering, 4th edition, section 12.6).
//!
//! Each of the N samples of a shading point is one descent of
//! [`BvhLightSampler`](crate::lighttree::BvhLightSampler), whose documentation gives the
//! importance and why every light that can contribute is reached with p > 0; the chosen
//! light gets one shadow ray and the estimate f / (N p), f = M * G * V * I and p the product
//! of the descent's choices' probabilities, in the shared loop of
//! [`super::light_sampling`]. `tests/baselines.rs` checks that the probabilities of the
//! leaves and of the dead ends sum to 1 and that every light with non-zero M * G has p > 0.

use glam::Vec3;

use super::Counters;
use super::integrator::{Integrator, SampleKey};
use super::light_sampling::Gather;
use super::shading::ShadingPoint;
use crate::embree;
use crate::lights::LightSet;
use crate::lighttree::{BvhLightSampler, LightTrees};
use crate::sampling::{Rng, Stream};

/// Monte Carlo by stochastic descents of the light trees.
pub struct LightBvh<'a> {
    lights: &'a LightSet,
    sampler: BvhLightSampler,
    rays: &'a embree::Scene,
    samples: u32,
    seed: u64,
}

impl<'a> LightBvh<'a> {
    /// The integrator drawing `samples` (N >= 1) lights per shading point by descents of
    /// `trees` (over `lights`), seeded by `seed`, its shadow rays answered by `rays`.
    pub fn new(
        lights: &'a LightSet,
        trees: &LightTrees,
        rays: &'a embree::Scene,
        samples: u32,
        seed: u64,
    ) -> LightBvh<'a> {
        LightBvh {
            lights,
            sampler: BvhLightSampler::new(trees),
            rays,
            samples,
            seed,
        }
    }
}

impl Integrator for LightBvh<'_> {
    fn radiance(&self, sp: &ShadingPoint, key: SampleKey, counters: &mut Counters) -> Vec3 {
        let n = self.samples;
        let at = self.sampler.at(sp.p, sp.n);
        let mut rng = Rng::new(self.seed, Stream::LightBvh, &[key.pixel, key.sample as u64]);
        let radiance = Gather::run(sp, self.lights, self.rays, counters, |g| {
            g.sample(&at, n, &mut rng)
        });
        counters.record_cut(n as u64, at.visited(), false);
        radiance
    }
}
