//! The two interfaces an integrator can implement: reflected radiance at one shading point
//! ([`Integrator`]), or a whole pixel's reflected radiance from all its gather points at once
//! ([`PixelIntegrator`], which multidimensional lightcuts needs). [`PerPoint`] adapts the
//! first to the second, so that the pixel loop knows only pixels.

use glam::Vec3;

use super::Counters;
use super::shading::ShadingPoint;
use crate::color::luminance;

/// Which eye ray a shading point belongs to: the key of every random number an integrator
/// draws there, so that a pixel's value depends on the seed and the pixel only, never on the
/// thread that shades it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SampleKey {
    /// Column of the pixel.
    pub x: u32,
    /// Row of the pixel.
    pub y: u32,
    /// Index of the pixel in the frame, row-major (y * width + x).
    pub pixel: u64,
    /// Index of the eye ray within the pixel, 0 to spp - 1.
    pub sample: u32,
}

/// A pixel: its place in the frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PixelKey {
    /// Column.
    pub x: u32,
    /// Row.
    pub y: u32,
    /// Index in the frame, row-major (y * width + x).
    pub pixel: u64,
}

impl PixelKey {
    /// The key of eye ray `sample` of this pixel.
    pub fn sample(self, sample: u32) -> SampleKey {
        SampleKey {
            x: self.x,
            y: self.y,
            pixel: self.pixel,
            sample,
        }
    }
}

/// Where an eye ray of a pixel hit a surface, and how much that point weighs in the pixel
/// (Walter et al. 2006, section 3: a gather point and its strength).
#[derive(Clone, Copy, Debug)]
pub struct GatherPoint<'a> {
    /// The surface point.
    pub sp: ShadingPoint<'a>,
    /// Its weight in the pixel: the filter weight of its eye ray (box filter: 1 / spp).
    pub strength: f32,
    /// Index of its eye ray within the pixel.
    pub sample: u32,
    /// The light trees' representative set its pairs draw light representatives from in
    /// multidimensional lightcuts (taken modulo the number of sets): its eye ray's index
    /// for a surface point (the set lightcuts uses for that eye ray), spread by a hash for
    /// the scattering points of a medium.
    pub set: u32,
}

/// Computes the light reflected toward the viewer at a shading point.
pub trait Integrator: Sync {
    /// Reflected radiance at `sp` (emission excluded) of the eye ray `key`, counting its work
    /// in `counters`.
    fn radiance(&self, sp: &ShadingPoint, key: SampleKey, counters: &mut Counters) -> Vec3;
}

/// What an integrator gets of a pixel: its gather points and the light its eye rays
/// already carry.
#[derive(Clone, Copy, Debug)]
pub struct Pixel<'p, 'a> {
    /// Which pixel.
    pub key: PixelKey,
    /// The hits of its eye rays.
    pub points: &'p [GatherPoint<'a>],
    /// Emission seen at the hits and background where the eye rays missed, weighted by
    /// the filter: the pixel's value but for the reflected light.
    pub direct: Vec3,
}

/// Computes a pixel's reflected light from its gather points.
pub trait PixelIntegrator: Sync {
    /// The sum over the pixel's gather points of strength times reflected radiance
    /// (emission excluded), counting the work in `counters`, the luminance of what it
    /// returns in `counters.reflected_luminance` and what VPL clamping took from it, weighted
    /// alike, in `counters.clamped_luminance`.
    fn pixel(&self, pixel: &Pixel, counters: &mut Counters) -> Vec3;
}

/// A per-point integrator run at every gather point of a pixel.
pub struct PerPoint<I>(pub I);

impl<I: Integrator> PixelIntegrator for PerPoint<I> {
    fn pixel(&self, pixel: &Pixel, counters: &mut Counters) -> Vec3 {
        let mut sum = Vec3::ZERO;
        for p in pixel.points {
            let clamped_before = counters.clamped_luminance;
            let reflected = self.0.radiance(&p.sp, pixel.key.sample(p.sample), counters);
            // The point's integrator counts what clamping took at full weight.
            counters.clamped_luminance =
                clamped_before + (counters.clamped_luminance - clamped_before) * p.strength as f64;
            counters.reflected_luminance += (luminance(reflected) * p.strength) as f64;
            sum += reflected * p.strength;
        }
        sum
    }
}
