//! Multidimensional lightcuts (Walter et al. 2006): a pixel's gather points clustered into
//! gather trees, and one cut through the product of the gather trees and the light trees per
//! pixel, instead of one lightcut per eye ray.

use glam::Vec3;

use super::Counters;
use super::integrator::{Pixel, PixelIntegrator};
use crate::color::luminance;
use crate::cuts::{CutSettings, PackedTrees, select_product_cut};
use crate::embree::{self, Tracing};
use crate::gather::{GatherForest, GatherNode};
use crate::lights::LightSet;
use crate::lighttree::{LightTrees, TIME_SLOTS};

/// Multidimensional lightcuts over per-type light trees.
pub struct Mdlc<'a> {
    /// The lights the trees index.
    lights: &'a LightSet,
    /// One tree per light type present, packed for the bounds.
    packed: PackedTrees<'a>,
    /// Gather trees per pixel and material: [`TIME_SLOTS`] where lights move (their bounds
    /// are over a gather cluster's times, so clusters split by time), else 1.
    slots: usize,
    /// Answers the shadow rays.
    rays: &'a embree::Scene,
    /// Threshold (relative to the pixel's estimate) and the largest cut, in pairs per pixel.
    settings: CutSettings,
    /// Seed of the gather trees' representatives.
    seed: u64,
    /// How the cut's shadow rays go to Embree.
    tracing: Tracing,
}

impl<'a> Mdlc<'a> {
    /// Multidimensional lightcuts over `trees` (of `lights`), the gather trees'
    /// representatives drawn from `seed`, the shadow rays answered by `rays` as `tracing`
    /// says.
    pub fn new(
        lights: &'a LightSet,
        trees: &'a LightTrees,
        rays: &'a embree::Scene,
        settings: CutSettings,
        seed: u64,
        tracing: Tracing,
    ) -> Mdlc<'a> {
        Mdlc {
            lights,
            // Over the whole shutter: the cut bounds moving lights over each gather
            // cluster's own times instead.
            packed: PackedTrees::new(trees),
            slots: if trees.moves() { TIME_SLOTS } else { 1 },
            rays,
            settings,
            seed,
            tracing,
        }
    }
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
        let forest = GatherForest::build(&leaves, self.seed, pixel.key.pixel, self.slots);
        let (radiance, cut) = select_product_cut(
            &forest,
            &self.packed,
            self.settings,
            // The threshold is relative to the pixel's value: emission seen in the pixel
            // counts, so that a lit emitter is not refined to its last light for the few
            // lights it reflects.
            luminance(pixel.direct),
            points[0].sp.portals,
            // A surface point draws the light representatives its eye ray would in lightcuts.
            |point| points[point as usize].set as usize,
            |point, kind, light| {
                points[point as usize]
                    .sp
                    .cut_term(self.lights, kind, light, None)
            },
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
