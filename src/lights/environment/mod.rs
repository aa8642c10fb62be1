//! Lat-long HDR environment maps as directional lights: a map is cut into regions (median cut,
//! Debevec 2005, "A median cut algorithm for light probe sampling") or sampled by importance,
//! and each region or sample becomes a light at infinity carrying that part of the map's energy.
//! The conventions (map space, directions, solid angles, what a directional light's intensity
//! means) are those of [`Environment`]'s module.
//!
//! One file per concept: `median_cut.rs`, `importance.rs` (the baseline median cut is
//! measured against), and here the lights of an [`Environment`] by either [`Partition`].

mod importance;
mod median_cut;
#[cfg(test)]
mod tests;

use glam::DVec3;

use crate::scene::{DirectionalLight, Environment};

/// One light in map space, before the environment's rotation and scale.
struct MapLight {
    /// Unit direction toward the light's part of the map.
    toward: DVec3,
    /// Its integral of L dOmega, W/m^2 per channel.
    energy: DVec3,
}

/// How a map's energy is split into directional lights.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Partition {
    /// Median cut (Debevec 2005), generalised to any count: repeatedly split the region of
    /// largest luminance energy (luminance(L) dOmega) at its energy median along its longer
    /// side, lengths measured as angles (width times the sine of the region's middle polar
    /// angle, against height). A region with a single non-zero pixel is not split. Each final
    /// region is one light: toward the energy-weighted mean direction of its pixels (or its
    /// centre, if the mean vanishes, as for a whole constant map), intensity its exact
    /// per-channel integral.
    MedianCut,
    /// Plain importance sampling, the baseline median cut is measured against: `count`
    /// pixels picked by stratified sampling of the luminance-energy CDF (one jittered sample
    /// per stratum, keyed by `seed` and the stratum), one light per distinct pixel picked, at
    /// the pixel centre's direction, with the pixel's colour and luminance total / count per
    /// pick. Each channel is then scaled so its total is exact: a common colour correction
    /// of all lights by the sample's per-channel error (a few percent for small counts, less
    /// as the count grows), which shifts each light's colour slightly off its pixel's.
    Importance {
        /// Seed of the stratum jitter.
        seed: u64,
    },
}

impl Environment {
    /// Up to `count` directional lights whose intensities sum per channel to
    /// [`Environment::integral`] (up to f32 rounding). Regions and pixels of zero energy (zero
    /// luminance) make no light, so fewer come back when the map has fewer non-zero pixels
    /// than `count`, and [`Partition::Importance`] returns one light per distinct pixel
    /// picked. `count` 0 gives none.
    pub fn lights(&self, count: usize, partition: Partition) -> Vec<DirectionalLight> {
        let lights = match partition {
            Partition::MedianCut => self.map().median_cut(count),
            Partition::Importance { seed } => self.map().importance(count, seed),
        };
        lights
            .into_iter()
            .map(|l| DirectionalLight {
                direction: -(self.rotation() * l.toward.as_vec3()).normalize(),
                intensity: (l.energy * self.scale() as f64).as_vec3(),
            })
            .collect()
    }
}
