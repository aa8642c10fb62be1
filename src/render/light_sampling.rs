//! The one light-sampling loop of the Monte Carlo baselines (`power`, `light-bvh`, `swz94`):
//! N draws from a [`LightSampler`] (the sampler chooses, as in pbrt-v4), each chosen light's
//! unoccluded M * G * I weighed by 1 / (N p) here and its shadow ray put in the batch that
//! decides V. The estimator sum_j f(l_j) / (N p(l_j)) is unbiased for every sampler that
//! reaches each light that can contribute with p > 0. The N numbers are stratified: draw j
//! uses (j + xi_j) / N.

use glam::Vec3;

use super::Counters;
use super::batch::ShadowBatch;
use super::shading::{ShadingPoint, intensity};
use crate::color::luminance;
use crate::embree;
use crate::lights::{LightKind, LightSampler, LightSet};
use crate::sampling::Rng;

/// A light's contribution if visible and the luminance clamping took from it, both divided
/// by `n_p` (the sample count times the light's probability; 1 for a light summed exactly),
/// in f64 so that a light of tiny probability does not overflow before the division. With
/// `n_p` = 1 these are the f32 products' bits: the f64 product of two f32 is exact.
pub(super) fn weigh(mg: Vec3, clamped: Vec3, intensity: Vec3, n_p: f64) -> (Vec3, f32) {
    let scale = intensity.as_dvec3() / n_p;
    let value = (mg.as_dvec3() * scale).as_vec3();
    let lost = luminance((clamped.as_dvec3() * scale).as_vec3());
    (value, lost)
}

/// One shading point's gathering of lights: what it is lit by, the rays that decide
/// visibility, the batch its shadow rays go into and the counters they are counted in.
pub(super) struct Gather<'s, 'a> {
    sp: &'s ShadingPoint<'a>,
    lights: &'s LightSet,
    rays: &'s embree::Scene,
    batch: &'s mut ShadowBatch,
    counters: &'s mut Counters,
}

impl Gather<'_, '_> {
    /// Runs `f` on the gathering at `sp` and returns the radiance of what it added, its
    /// shadow rays traced; counts the clamped luminance.
    pub fn run(
        sp: &ShadingPoint,
        lights: &LightSet,
        rays: &embree::Scene,
        counters: &mut Counters,
        f: impl FnOnce(&mut Gather),
    ) -> Vec3 {
        ShadowBatch::with(|batch| {
            let mut gather = Gather {
                sp,
                lights,
                rays,
                batch,
                counters,
            };
            f(&mut gather);
            let (sum, clamped) = gather.batch.finish(rays);
            gather.counters.clamped_luminance += clamped;
            sum
        })
    }

    /// Adds light `index` of `kind` divided by `n_p` (see [`weigh`]) if it can light the
    /// point, counting its shadow ray.
    pub fn add(&mut self, kind: LightKind, index: u32, n_p: f64) {
        if let Some(t) = self.sp.term(self.lights, kind, index) {
            self.counters.shadow_rays += 1;
            let i = intensity(self.lights, kind, index);
            let (value, clamped) = weigh(t.mg, t.clamped, i, n_p);
            self.batch.push(self.rays, value, clamped, t.ray);
        }
    }

    /// `n` stratified draws from `sampler` with numbers from `rng`, each light added with
    /// weight 1 / (n p). A draw that gives no light adds nothing.
    pub fn sample(&mut self, sampler: &impl LightSampler, n: u32, rng: &mut Rng) {
        for j in 0..n {
            let u = (j as f64 + rng.next_f64()) / n as f64;
            if let Some(l) = sampler.sample(u) {
                self.add(l.kind, l.index, n as f64 * l.p);
            }
        }
    }
}
