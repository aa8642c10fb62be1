//! The Lightcuts integrator (Walter et al. 2005): at each shading point, a cut through the
//! light trees refined until every cluster's error bound is below the threshold times the
//! estimate.

use glam::Vec3;

use super::Counters;
use super::integrator::{Integrator, SampleKey};
use super::shading::ShadingPoint;
use crate::cuts::{CutSettings, select_cut};
use crate::embree;
use crate::lights::LightSet;
use crate::lighttree::LightTrees;

/// Lightcuts over per-type light trees.
pub struct Lightcuts<'a> {
    /// The lights the trees index.
    pub lights: &'a LightSet,
    /// One tree per light type present.
    pub trees: &'a LightTrees,
    /// Answers the shadow rays.
    pub rays: &'a embree::Scene,
    /// Threshold and maximum cut size.
    pub settings: CutSettings,
}

impl Integrator for Lightcuts<'_> {
    fn radiance(&self, sp: &ShadingPoint, key: SampleKey, counters: &mut Counters) -> Vec3 {
        let mut shadow_rays = 0;
        // Each eye ray of a pixel has its own representatives, so that their errors average.
        let (radiance, cut) = select_cut(
            self.trees,
            &sp.receiver(),
            self.settings,
            key.sample as usize,
            |kind, light| sp.visible_term(self.lights, self.rays, kind, light, &mut shadow_rays),
        );
        counters.shadow_rays += shadow_rays;
        counters.clamped_luminance += cut.clamped as f64;
        counters.record_cut(cut.size as u64, cut.nodes_visited as u64, cut.at_max_cut);
        radiance
    }
}
