//! The exact reference integrator: the sum over every point light of M * G * V * I, one
//! shadow ray for each light whose unoccluded contribution is not exactly zero. The shadow
//! rays of a shading point go to Embree in batches, which share their origin.

use glam::Vec3;

use super::Counters;
use super::batch::ShadowBatch;
use super::integrator::{Integrator, SampleKey};
use super::shading::ShadingPoint;
use crate::color::luminance;
use crate::embree;
use crate::lights::LightSet;

/// Brute force over all lights.
pub struct Brute<'a> {
    /// The lights.
    pub lights: &'a LightSet,
    /// Answers the shadow rays.
    pub rays: &'a embree::Scene,
}

impl Integrator for Brute<'_> {
    fn radiance(&self, sp: &ShadingPoint, _key: SampleKey, counters: &mut Counters) -> Vec3 {
        let n = self.lights.len() as u64;
        counters.record_cut(n, n, false);
        ShadowBatch::with(|batch| {
            sp.for_each_term(self.lights, |_, t, intensity| {
                counters.shadow_rays += 1;
                batch.push(
                    self.rays,
                    t.mg * intensity,
                    luminance(t.clamped * intensity),
                    t.ray,
                );
            });
            let (sum, clamped) = batch.finish(self.rays);
            counters.clamped_luminance += clamped;
            sum
        })
    }
}
