//! Choosing one light: the interface every light-sampling method shares, after pbrt-v4's
//! `LightSampler` (Pharr, Jakob and Humphreys, Physically Based Rendering, 4th edition,
//! section 12.6): a sampler maps a number u in [0, 1) to a light and the probability it
//! chose that light with, and the caller weighs what the light gives by 1 / p. A sampler that
//! depends on the receiver (the light trees' descent) is made for one receiver first, so that
//! what its draws share is computed once.
//!
//! The power distribution here ([`PowerDistribution`], pbrt-v4's `PowerLightSampler`) is the
//! one both the `power` and `swz94` baselines and instant radiosity's choice of emitters draw
//! from; the light trees' sampler is [`crate::lighttree::BvhLightSampler`].

use std::ops::Range;

use glam::Vec3;

use crate::color::luminance;
use crate::scene::{LightCounts, LightKind, LightSet};

/// A light a [`LightSampler`] chose: its type, its index within its type, and the probability
/// of the choice.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampledLight {
    /// The light's type.
    pub kind: LightKind,
    /// Its index in its type's list.
    pub index: u32,
    /// The probability it was chosen with, in (0, 1].
    pub p: f64,
}

/// Chooses one light from a random number.
pub trait LightSampler {
    /// The light at `u` in [0, 1) and its probability; `None` when this draw gives no light
    /// (no light has power, or a descent found that no light below it can contribute).
    fn sample(&self, u: f64) -> Option<SampledLight>;
}

/// The lights' power as a cumulative distribution over the flat light order of
/// [`LightSet::locate`] (omni, then oriented, then directional), built once per scene.
///
/// A light's power is the luminance of its emitted flux ([`crate::lights::OmniLight::flux`]
/// and its siblings: 4 pi I, pi I, and E pi R^2 for a directional light, R the radius of the
/// scene's bounding sphere). Every light that can contribute has positive intensity and so
/// positive power: drawing by it reaches every such light.
#[derive(Clone, Debug)]
pub struct PowerDistribution {
    /// cdf[i]: the summed power (luminance of flux, W) of lights 0 to i.
    cdf: Vec<f64>,
    /// The set's counts, to turn a flat index into a type and an index.
    counts: LightCounts,
}

impl PowerDistribution {
    /// The distribution of `lights`' power, directional lights' flux counted over a sphere
    /// of `radius` (scene units).
    pub fn new(lights: &LightSet, radius: f32) -> PowerDistribution {
        let mut cdf = Vec::with_capacity(lights.len());
        let mut total = 0.0f64;
        let mut push = |flux: Vec3| {
            total += luminance(flux).max(0.0) as f64;
            cdf.push(total);
        };
        lights.omni.iter().for_each(|l| push(l.flux()));
        lights.oriented.iter().for_each(|l| push(l.flux()));
        lights.directional.iter().for_each(|l| push(l.flux(radius)));
        PowerDistribution {
            cdf,
            counts: lights.counts(),
        }
    }

    /// The total power, W.
    pub fn total(&self) -> f64 {
        self.cdf.last().copied().unwrap_or(0.0)
    }

    /// The power of the lights before light `flat`.
    pub fn before(&self, flat: u32) -> f64 {
        match flat {
            0 => 0.0,
            i => self.cdf[i as usize - 1],
        }
    }

    /// The power of light `flat`, W.
    pub fn weight(&self, flat: u32) -> f64 {
        self.cdf[flat as usize] - self.before(flat)
    }

    /// The light of `range` whose interval of the CDF holds `target`: the first with
    /// cdf > target, kept inside `range` and on a light of positive power should rounding put
    /// `target` at an end. `range` must hold a light of positive power.
    pub fn find(&self, target: f64, range: Range<u32>) -> u32 {
        let (start, end) = (range.start, range.end);
        let slice = &self.cdf[start as usize..end as usize];
        let mut k = (start + slice.partition_point(|&c| c <= target) as u32).min(end - 1);
        while k > start && self.weight(k) <= 0.0 {
            k -= 1;
        }
        while self.weight(k) <= 0.0 && k + 1 < end {
            k += 1;
        }
        k
    }

    /// The light at `u` in [0, 1) of the power CDF as a flat index, and its probability, or
    /// `None` when no light has power.
    pub fn sample_flat(&self, u: f64) -> Option<(u32, f64)> {
        let total = self.total();
        if total <= 0.0 {
            return None;
        }
        let k = self.find(u * total, 0..self.cdf.len() as u32);
        Some((k, self.weight(k) / total))
    }

    /// The type and the index within its type of light `flat`.
    pub fn locate(&self, flat: u32) -> (LightKind, u32) {
        self.counts.locate(flat)
    }
}

impl LightSampler for PowerDistribution {
    fn sample(&self, u: f64) -> Option<SampledLight> {
        let (flat, p) = self.sample_flat(u)?;
        let (kind, index) = self.locate(flat);
        Some(SampledLight { kind, index, p })
    }
}
