//! The exact reference integrator: the sum over every point light of M * G * V * I, one
//! shadow ray for each light whose unoccluded contribution is not exactly zero.

use glam::Vec3;

use super::Counters;
use super::integrator::Integrator;
use super::shading::{LightTerm, ShadingPoint};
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
    fn radiance(&self, sp: &ShadingPoint, counters: &mut Counters) -> Vec3 {
        let n = self.lights.len() as u64;
        counters.record_cut(n, n);
        let mut sum = Vec3::ZERO;
        let mut visible = |term: LightTerm, intensity: Vec3| {
            if let Some((mg, ray)) = term {
                counters.shadow_rays += 1;
                if !self.rays.occluded(&ray) {
                    sum += mg * intensity;
                }
            }
        };
        for l in &self.lights.omni {
            visible(sp.omni(l), l.intensity);
        }
        for l in &self.lights.oriented {
            visible(sp.oriented(l), l.intensity);
        }
        for l in &self.lights.directional {
            visible(sp.directional(l), l.intensity);
        }
        sum
    }
}
