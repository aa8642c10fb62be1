//! The exact reference integrator: the sum over every point light of M * G * V * I, one
//! shadow ray for each light whose unoccluded contribution is not exactly zero.

use glam::Vec3;

use super::Counters;
use super::integrator::Integrator;
use super::shading::ShadingPoint;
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
        let mut sum = Vec3::ZERO;
        let mut visible = |term: Option<(Vec3, embree::ShadowRay)>| {
            if let Some((value, ray)) = term {
                counters.shadow_rays += 1;
                if !self.rays.occluded(&ray) {
                    sum += value;
                }
            }
        };
        self.lights.omni.iter().for_each(|l| visible(sp.omni(l)));
        self.lights
            .oriented
            .iter()
            .for_each(|l| visible(sp.oriented(l)));
        self.lights
            .directional
            .iter()
            .for_each(|l| visible(sp.directional(l)));
        sum
    }
}
