//! `power`: Monte Carlo over the lights, each shading point drawing N lights in proportion to
//! their emitted power and tracing one shadow ray to each: the simplest light selection that
//! scales to many lights (Shirley, Wang and Zimmerman 1996 discuss it; pbrt-v4's
//! `PowerLightSampler` is the same distribution), blind to distance and orientation.
//!
//! The distribution is [`PowerDistribution`] (a light's power is the luminance of its emitted
//! flux, the same definition instant radiosity starts its paths by) and the loop the shared
//! one of [`super::light_sampling`]: sum_j f(l_j) / (N p(l_j)), f = M * G * V * I and p the
//! light's share of the total power, unbiased as every light that can contribute has positive
//! power.

use glam::Vec3;

use super::Counters;
use super::integrator::{Integrator, SampleKey};
use super::light_sampling::Gather;
use super::shading::ShadingPoint;
use crate::embree;
use crate::lights::{LightSet, PowerDistribution};
use crate::sampling::{Rng, Stream};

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
        Gather::run(sp, self.lights, self.rays, counters, |g| {
            g.sample(self.power, n, &mut rng)
        })
    }
}
