//! Environments: a lat-long HDR map placed in the scene, what camera rays that escape it see
//! (the conversion to directional lights is in `lights/environment/`).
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
//! The map itself, its loading and its geometry are in `latlong.rs`.

use glam::{Mat3, Vec3};

use super::latlong::LatLong;

/// An environment placed in the scene: a map, a radiance scale and a rotation about +Y.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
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

    /// The unitless multiplier of the map's radiance.
    pub fn scale(&self) -> f32 {
        self.scale
    }

    /// World from map space: the rotation about +Y.
    pub fn rotation(&self) -> Mat3 {
        self.rotation
    }

    /// The scaled map's integral of L dOmega per channel, W/m^2.
    pub fn integral(&self) -> [f64; 3] {
        self.map.integral().map(|c| c * self.scale as f64)
    }
}
