//! The interface every integrator implements: reflected radiance at one shading point.

use glam::Vec3;

use super::Counters;
use super::shading::ShadingPoint;

/// Computes the light reflected toward the viewer at a shading point.
pub trait Integrator: Sync {
    /// Reflected radiance at `sp` (emission excluded), counting its work in `counters`.
    fn radiance(&self, sp: &ShadingPoint, counters: &mut Counters) -> Vec3;
}
