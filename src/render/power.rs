//! `power`: Monte Carlo over the lights, each shading point drawing N lights in proportion to
//! their emitted power and tracing one shadow ray to each: the simplest light selection that
//! scales to many lights (Shirley, Wang and Zimmerman 1996 discuss it; pbrt-v4's
//! `PowerLightSampler` is the same distribution), blind to distance and orientation.
//!
//! A light's power is the luminance of its emitted flux ([`crate::lights::OmniLight::flux`]
//! and its siblings: 4 pi I, pi I, and E pi R^2 for a directional light, R the radius of the
//! scene's bounding sphere), the same definition instant radiosity starts its paths by. The
//! estimator is sum_j f(l_j) / (N p(l_j)), f = M * G * V * I and p the light's share of the
//! total power: unbiased, as every light that can contribute has positive intensity and so
//! positive power. The N draws are stratified: draw j uses (j + xi_j) / N of the power CDF.

use std::ops::Range;

use glam::Vec3;

use super::Counters;
use super::batch::ShadowBatch;
use super::integrator::{Integrator, SampleKey};
use super::shading::{ShadingPoint, intensity, locate};
use crate::color::luminance;
use crate::embree;
use crate::lights::LightSet;
use crate::sampling::{Rng, Stream};

/// The lights' power as a cumulative distribution over the flat light order of
/// [`locate`] (omni, then oriented, then directional), built once per scene.
#[derive(Clone, Debug)]
pub struct PowerDistribution {
    /// cdf[i]: the summed power (luminance of flux, W) of lights 0 to i.
    cdf: Vec<f64>,
}

impl PowerDistribution {
    /// The distribution of `lights`' power, directional lights' flux counted over a sphere
    /// of `radius` (scene units).
    pub fn new(lights: &LightSet, radius: f32) -> PowerDistribution {
        let mut cdf = Vec::with_capacity(lights.len());
        let mut total = 0.0f64;
        let mut push = |flux: Vec3| {
            total += luminance(flux).max(0.0) as f64;
            cdf.push(total);
        };
        lights.omni.iter().for_each(|l| push(l.flux()));
        lights.oriented.iter().for_each(|l| push(l.flux()));
        lights.directional.iter().for_each(|l| push(l.flux(radius)));
        PowerDistribution { cdf }
    }

    /// The total power, W.
    pub fn total(&self) -> f64 {
        self.cdf.last().copied().unwrap_or(0.0)
    }

    /// The power of the lights before light `flat`.
    pub fn before(&self, flat: u32) -> f64 {
        match flat {
            0 => 0.0,
            i => self.cdf[i as usize - 1],
        }
    }

    /// The power of light `flat`, W.
    pub fn weight(&self, flat: u32) -> f64 {
        self.cdf[flat as usize] - self.before(flat)
    }

    /// The light of `range` whose interval of the CDF holds `target`: the first with
    /// cdf > target, kept inside `range` and on a light of positive power should rounding put
    /// `target` at an end. `range` must hold a light of positive power.
    pub fn find(&self, target: f64, range: Range<u32>) -> u32 {
        let (start, end) = (range.start, range.end);
        let slice = &self.cdf[start as usize..end as usize];
        let mut k = (start + slice.partition_point(|&c| c <= target) as u32).min(end - 1);
        while k > start && self.weight(k) <= 0.0 {
            k -= 1;
        }
        while self.weight(k) <= 0.0 && k + 1 < end {
            k += 1;
        }
        k
    }

    /// The light at `u` in [0, 1) of the power CDF and its probability, or `None` when no
    /// light has power.
    pub fn sample(&self, u: f64) -> Option<(u32, f64)> {
        let total = self.total();
        if total <= 0.0 {
            return None;
        }
        let k = self.find(u * total, 0..self.cdf.len() as u32);
        Some((k, self.weight(k) / total))
    }
}

/// A sampled light's contribution if visible and the luminance clamping took from it, both
/// divided by `n_p` (the sample count times the light's probability), in f64 so that a
/// light of tiny probability does not overflow before the division.
pub(super) fn weigh(mg: Vec3, clamped: Vec3, intensity: Vec3, n_p: f64) -> (Vec3, f32) {
    let scale = intensity.as_dvec3() / n_p;
    let value = (mg.as_dvec3() * scale).as_vec3();
    let lost = luminance((clamped.as_dvec3() * scale).as_vec3());
    (value, lost)
}

/// Lights drawn in proportion to power.
pub struct Power<'a> {
    /// The lights.
    pub lights: &'a LightSet,
    /// Their power distribution.
    pub power: &'a PowerDistribution,
    /// Answers the shadow rays.
    pub rays: &'a embree::Scene,
    /// Lights drawn per shading point, N >= 1.
    pub samples: u32,
    /// The seed of the draws.
    pub seed: u64,
}

impl Integrator for Power<'_> {
    fn radiance(&self, sp: &ShadingPoint, key: SampleKey, counters: &mut Counters) -> Vec3 {
        let n = self.samples;
        counters.record_cut(n as u64, n as u64, false);
        let mut rng = Rng::new(
            self.seed,
            Stream::PowerSampling,
            &[key.pixel, key.sample as u64],
        );
        ShadowBatch::with(|batch| {
            for j in 0..n {
                let u = (j as f64 + rng.next_f64()) / n as f64;
                let Some((flat, p)) = self.power.sample(u) else {
                    break;
                };
                let (kind, index) = locate(self.lights, flat);
                if let Some(t) = sp.term(self.lights, kind, index) {
                    counters.shadow_rays += 1;
                    let i = intensity(self.lights, kind, index);
                    let (value, clamped) = weigh(t.mg, t.clamped, i, n as f64 * p);
                    batch.push(self.rays, value, clamped, t.ray);
                }
            }
            let (sum, clamped) = batch.finish(self.rays);
            counters.clamped_luminance += clamped;
            sum
        })
    }
}
