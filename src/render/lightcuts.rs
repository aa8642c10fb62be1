//! The Lightcuts integrator (Walter et al. 2005): at each shading point, a cut through the
//! light trees refined until every cluster's error bound is below the threshold times the
//! estimate, its shadow rays traced in batches.

use glam::Vec3;

use super::Counters;
use super::integrator::{Integrator, SampleKey};
use super::shading::ShadingPoint;
use crate::cuts::{CutObserver, CutSettings, PackedTrees, TraceAll, select_cut_observed};
use crate::embree::{self, Tracing};
use crate::lights::LightSet;
use crate::lighttree::{LightTrees, TIME_SLOTS};

/// Lightcuts over per-type light trees.
pub struct Lightcuts<'a> {
    /// The lights the trees index.
    lights: &'a LightSet,
    /// One tree per light type present, in the form the cut reads: packed once, or where
    /// lights move once per eighth of the shutter ([`TIME_SLOTS`]), each bounding the lights
    /// over its interval only, so that a shading point's bounds follow a moving emitter.
    packed: Vec<PackedTrees<'a>>,
    /// Answers the shadow rays.
    rays: &'a embree::Scene,
    /// Threshold and maximum cut size.
    settings: CutSettings,
    /// How the cut's shadow rays go to Embree.
    tracing: Tracing,
}

impl<'a> Lightcuts<'a> {
    /// Lightcuts over `trees` (of `lights`), its shadow rays answered by `rays` as `tracing`
    /// says.
    pub fn new(
        lights: &'a LightSet,
        trees: &'a LightTrees,
        rays: &'a embree::Scene,
        settings: CutSettings,
        tracing: Tracing,
    ) -> Lightcuts<'a> {
        Lightcuts {
            lights,
            packed: if trees.moves() {
                (0..TIME_SLOTS)
                    .map(|k| {
                        let slots = TIME_SLOTS as f32;
                        PackedTrees::over(trees, [k as f32 / slots, (k + 1) as f32 / slots])
                    })
                    .collect()
            } else {
                vec![PackedTrees::new(trees)]
            },
            rays,
            settings,
            tracing,
        }
    }
}

impl Lightcuts<'_> {
    /// The cut at `sp` with the trees' representative set `set`, `observer` watching it
    /// ([`select_cut_observed`]), its work counted in `counters`.
    pub fn cut(
        &self,
        sp: &ShadingPoint,
        set: usize,
        observer: &mut impl CutObserver,
        counters: &mut Counters,
    ) -> Vec3 {
        let slot = ((sp.time * self.packed.len() as f32) as usize).min(self.packed.len() - 1);
        let receiver = sp.point_receiver();
        let cones = receiver.portal_cones();
        let (radiance, cut) = select_cut_observed(
            &self.packed[slot],
            &receiver,
            self.settings,
            set,
            |kind, light| sp.cut_term(self.lights, kind, light, cones),
            |rays, blocked| {
                counters.shadow_rays += rays.len() as u64;
                self.rays.occluded_by(self.tracing, rays, blocked)
            },
            observer,
        );
        counters.clamped_luminance += cut.clamped as f64;
        counters.record_cut(cut.size as u64, cut.nodes_visited as u64, cut.at_max_cut);
        radiance
    }
}

impl Integrator for Lightcuts<'_> {
    fn radiance(&self, sp: &ShadingPoint, key: SampleKey, counters: &mut Counters) -> Vec3 {
        // Each eye ray of a pixel has its own representatives, so that their errors average.
        self.cut(sp, key.sample as usize, &mut TraceAll, counters)
    }
}
