//! Multidimensional lightcuts (Walter et al. 2006): a pixel's gather points clustered into
//! gather trees, and one cut through the product of the gather trees and the light trees per
//! pixel, instead of one lightcut per eye ray.

use glam::Vec3;

use super::Counters;
use super::integrator::{Pixel, PixelIntegrator};
use crate::color::luminance;
use crate::cuts::{CutSettings, select_product_cut};
use crate::embree::{self, Tracing};
use crate::gather::{GatherForest, GatherNode};
use crate::lights::LightSet;
use crate::lighttree::{LightTrees, TIME_SLOTS};

/// Multidimensional lightcuts over per-type light trees.
pub struct Mdlc<'a> {
    /// The lights the trees index.
    pub lights: &'a LightSet,
    /// One tree per light type present.
    pub trees: &'a LightTrees,
    /// Answers the shadow rays.
    pub rays: &'a embree::Scene,
    /// Threshold (relative to the pixel's estimate) and the largest cut, in pairs per pixel.
    pub settings: CutSettings,
    /// Seed of the gather trees' representatives.
    pub seed: u64,
    /// How the cut's shadow rays go to Embree.
    pub tracing: Tracing,
}

impl PixelIntegrator for Mdlc<'_> {
    fn pixel(&self, pixel: &Pixel, counters: &mut Counters) -> Vec3 {
        let points = pixel.points;
        if points.is_empty() {
            return Vec3::ZERO;
        }
        let leaves: Vec<_> = points
            .iter()
            .map(|p| {
                let sp = &p.sp;
                let leaf =
                    GatherNode::leaf(p.strength, sp.p, sp.n, sp.wo, sp.kd, sp.volume, sp.time);
                (sp.material, leaf)
            })
            .collect();
        // Moving lights are bounded over a gather cluster's times: clusters split by time.
        let slots = if self.trees.moves() { TIME_SLOTS } else { 1 };
        let forest = GatherForest::build(&leaves, self.seed, pixel.key.pixel, slots);
        let (radiance, cut) = select_product_cut(
            &forest,
            self.trees,
            self.settings,
            // The threshold is relative to the pixel's value: emission seen in the pixel
            // counts, so that a lit emitter is not refined to its last light for the few
            // lights it reflects.
            luminance(pixel.direct),
            // A surface point draws the light representatives its eye ray would in lightcuts.
            |point| points[point as usize].set as usize,
            |point, kind, light| points[point as usize].sp.cut_term(self.lights, kind, light),
            |rays, blocked| {
                counters.shadow_rays += rays.len() as u64;
                self.rays.occluded_by(self.tracing, rays, blocked)
            },
        );
        counters.clamped_luminance += cut.clamped as f64;
        counters.reflected_luminance += luminance(radiance) as f64;
        counters.record_cut(cut.size as u64, cut.nodes_visited as u64, cut.at_max_cut);
        radiance
    }
}
