//! Lat-long HDR environment maps as directional lights: a map is cut into regions (median cut,
//! Debevec 2005, "A median cut algorithm for light probe sampling") or sampled by importance,
//! and each region or sample becomes a light at infinity carrying that part of the map's energy.
//!
//! Conventions (fixed for the project):
//!
//! - Map space has +Y up. Pixel (column i, row j) of a W x H map covers u in [i/W, (i+1)/W] and
//!   v in [j/H, (j+1)/H]; row 0 is the top (toward +Y).
//! - theta = pi v is the polar angle from +Y, phi = 2 pi u, and the direction is
//!   (sin theta sin phi, cos theta, sin theta cos phi): the map's centre (u = 0.5) looks toward
//!   -Z, u = 0.25 toward +X, the left and right edges toward +Z. Inverse: theta =
//!   acos(clamp(y, -1, 1)), phi = atan2(x, z) wrapped into [0, 2 pi).
//! - Texels are radiance, W/(m^2 sr) per linear RGB channel, non-negative.
//! - Row j's pixels each subtend dOmega_j = (2 pi / W) (cos(pi j / H) - cos(pi (j + 1) / H))
//!   steradians: the sin theta of the lat-long cell integrated exactly, so a constant map of
//!   radiance 1 integrates to exactly 4 pi. Computed in f64.
//! - The map's integral is the sum over pixels of L dOmega per channel (f64), W/m^2: the
//!   irradiance the whole map would deliver to a surface if all of it arrived head-on.
//! - A directional light's `direction` is the direction the light travels (minus the direction
//!   toward its part of the map) and its `intensity` is the irradiance on a surface facing it,
//!   W/m^2 per channel: the integral of L dOmega over its part of the map.
//! - An [`Environment`] places a map in the world with a rotation about +Y and a unitless
//!   radiance scale.
//!
//! One file per concept: `map.rs` (the map, its loading and its geometry), `median_cut.rs`,
//! `importance.rs` (the baseline median cut is measured against), and here [`Environment`],
//! which places a map in the world and makes its lights by either [`Partition`].

mod importance;
mod map;
mod median_cut;
#[cfg(test)]
mod tests;

use glam::{DVec3, Mat3, Vec3};

pub use map::LatLong;

use super::point::DirectionalLight;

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

/// An environment placed in the scene: a map, a radiance scale and a rotation about +Y.
#[derive(Clone, Debug)]
pub struct Environment {
    map: LatLong,
    /// Unitless multiplier of the map's radiance.
    scale: f32,
    /// World from map space.
    rotation: Mat3,
}

impl Environment {
    /// The map scaled by `scale` and turned by `rotate_y_deg` degrees about +Y
    /// (right-handed: +90 takes map +Z to world +X).
    ///
    /// Panics if `scale` is negative or not finite: a programming error.
    pub fn new(map: LatLong, scale: f32, rotate_y_deg: f32) -> Environment {
        assert!(
            scale.is_finite() && scale >= 0.0,
            "environment scale {scale} must be finite and not negative"
        );
        Environment {
            map,
            scale,
            rotation: Mat3::from_rotation_y(rotate_y_deg.to_radians()),
        }
    }

    /// The map.
    pub fn map(&self) -> &LatLong {
        &self.map
    }

    /// The radiance arriving from unit world direction `dir` (what a camera ray that escapes
    /// the scene sees), W/(m^2 sr) per channel.
    pub fn radiance(&self, dir: Vec3) -> Vec3 {
        self.scale * self.map.radiance(self.rotation.transpose() * dir)
    }

    /// Up to `count` directional lights whose intensities sum per channel to
    /// [`Environment::integral`] (up to f32 rounding). Regions and pixels of zero energy (zero
    /// luminance) make no light, so fewer come back when the map has fewer non-zero pixels
    /// than `count`, and [`Partition::Importance`] returns one light per distinct pixel
    /// picked. `count` 0 gives none.
    pub fn lights(&self, count: usize, partition: Partition) -> Vec<DirectionalLight> {
        let lights = match partition {
            Partition::MedianCut => self.map.median_cut(count),
            Partition::Importance { seed } => self.map.importance(count, seed),
        };
        lights
            .into_iter()
            .map(|l| DirectionalLight {
                direction: -(self.rotation * l.toward.as_vec3()).normalize(),
                intensity: (l.energy * self.scale as f64).as_vec3(),
            })
            .collect()
    }

    /// The scaled map's integral of L dOmega per channel, W/m^2.
    pub fn integral(&self) -> [f64; 3] {
        self.map.integral().map(|c| c * self.scale as f64)
    }
}
