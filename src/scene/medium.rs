//! A homogeneous participating medium in a box: absorption, isotropic single scattering and
//! the transmittance of any segment through it (Pharr, Jakob and Humphreys, PBRT 3rd ed.,
//! sections 11.1-11.3: T = exp(-sigma_t d) for a path of length d inside the medium).

use std::f32::consts::PI;

use glam::Vec3;

use super::material::{Lobe, Material};
use crate::math::Aabb;

/// The isotropic phase function, 1 / (4 pi) per steradian (PBRT section 11.2).
pub const ISOTROPIC_PHASE: f32 = 1.0 / (4.0 * PI);

/// The material of every scattering point in a medium: diffuse, so that the receivers'
/// bounds treat it as a surface whose cosine is bounded by 1 (see
/// `ShadingPoint::in_medium`); its reflectance is the point's own.
pub static VOLUME_MATERIAL: Material = Material {
    name: String::new(),
    kd: Vec3::ONE,
    kd_texture: None,
    lobe: Lobe::None,
    emission: Vec3::ZERO,
    emission_texture: None,
};

/// A homogeneous medium filling an axis-aligned box.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Medium {
    /// Absorption coefficient, per scene unit, per channel.
    pub sigma_a: Vec3,
    /// Scattering coefficient, per scene unit, per channel.
    pub sigma_s: Vec3,
    /// The box, min < max on every axis.
    pub bounds: Aabb,
    /// Scattering (gather) points per eye ray along its path through the box.
    pub gather_points: u32,
    /// How the scattering points are spread along an eye ray's path through the box.
    pub placement: Placement,
}

/// Where along an eye ray's path through the medium its scattering points go: one per
/// stratum of distance, or of the transmittance from the eye (denser where more of the
/// scattered light reaches the eye).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Placement {
    /// Strata of equal length.
    Distance,
    /// Strata of equal share of the extinction, 1 - e^(-sigma t) (sigma the mean of the
    /// channels' extinction).
    Transmittance,
}

impl Medium {
    /// Extinction, sigma_a + sigma_s, per scene unit.
    pub fn sigma_t(&self) -> Vec3 {
        self.sigma_a + self.sigma_s
    }

    /// The distances `(t0, t1)`, 0 <= t0 < t1 <= `tmax`, over which `origin + t dir` (unit
    /// `dir`) is inside the box; `None` if it never is. The slab method: the ray's entry is
    /// the last of its six plane crossings' entries, its exit the first exit; a direction
    /// component of 0 gives infinite slab distances of the right signs (IEEE division), and a
    /// NaN from 0 * inf (origin on a slab plane, ray in it) is dropped by `max`/`min`.
    pub fn segment(&self, origin: Vec3, dir: Vec3, tmax: f32) -> Option<(f32, f32)> {
        let inv = dir.recip();
        let a = (self.bounds.min - origin) * inv;
        let b = (self.bounds.max - origin) * inv;
        let near = a.min(b);
        let far = a.max(b);
        let t0 = near.max_element().max(0.0);
        let t1 = far.min_element().min(tmax);
        (t0 < t1).then_some((t0, t1))
    }

    /// The length of `origin + t dir`, t in [0, `tmax`], inside the box, scene units.
    pub fn length_inside(&self, origin: Vec3, dir: Vec3, tmax: f32) -> f32 {
        self.segment(origin, dir, tmax)
            .map_or(0.0, |(t0, t1)| t1 - t0)
    }

    /// The transmittance of `origin + t dir`, t in [0, `tmax`], per channel: exp(-sigma_t d)
    /// for the length d of it inside the box.
    pub fn transmittance(&self, origin: Vec3, dir: Vec3, tmax: f32) -> Vec3 {
        let d = self.length_inside(origin, dir, tmax);
        if d == 0.0 {
            return Vec3::ONE;
        }
        (-self.sigma_t() * d).exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_fog() -> Medium {
        Medium {
            sigma_a: Vec3::splat(0.1),
            sigma_s: Vec3::new(0.2, 0.3, 0.4),
            bounds: Aabb {
                min: Vec3::ZERO,
                max: Vec3::ONE,
            },
            gather_points: 4,
            placement: Placement::Distance,
        }
    }

    #[test]
    fn segments_through_the_box() {
        let m = unit_fog();
        // Along x through the middle: inside for x in [0, 1], from t = 2 to 3.
        let (t0, t1) = m
            .segment(Vec3::new(-2.0, 0.5, 0.5), Vec3::X, f32::INFINITY)
            .unwrap();
        assert!((t0 - 2.0).abs() < 1e-6 && (t1 - 3.0).abs() < 1e-6);
        // Stopped at t = 2.5 by a surface.
        assert!((m.length_inside(Vec3::new(-2.0, 0.5, 0.5), Vec3::X, 2.5) - 0.5).abs() < 1e-6);
        // Starting inside.
        assert!((m.length_inside(Vec3::splat(0.5), Vec3::Y, 10.0) - 0.5).abs() < 1e-6);
        // Missing it, pointing away, and parallel to a face outside it.
        assert_eq!(m.segment(Vec3::new(-2.0, 2.0, 0.5), Vec3::X, 10.0), None);
        assert_eq!(m.segment(Vec3::new(-2.0, 0.5, 0.5), -Vec3::X, 10.0), None);
        assert_eq!(m.segment(Vec3::new(0.5, 1.5, 0.5), Vec3::Z, 10.0), None);
        // A diagonal: sqrt(3) inside.
        let d = Vec3::ONE.normalize();
        let len = m.length_inside(Vec3::splat(-1.0), d, f32::INFINITY);
        assert!((len - 3f32.sqrt()).abs() < 1e-5, "{len}");
    }

    #[test]
    fn transmittance_is_beer_lambert() {
        let m = unit_fog();
        let t = m.transmittance(Vec3::new(-2.0, 0.5, 0.5), Vec3::X, f32::INFINITY);
        let expected = (-m.sigma_t()).exp();
        assert!((t - expected).abs().max_element() < 1e-6, "{t} {expected}");
        assert_eq!(
            m.transmittance(Vec3::new(-2.0, 0.5, 0.5), Vec3::X, 1.0),
            Vec3::ONE
        );
    }
}
