//! Plain importance sampling of a map's pixels: the baseline median cut is measured against
//! (see [`Partition::Importance`](super::Partition::Importance)).

use glam::DVec3;

use super::MapLight;
use crate::color::luminance;
use crate::sampling::{Rng, Stream};
use crate::scene::LatLong;

impl LatLong {
    /// Stratified importance sampling of `count` pixels (see [`Partition::Importance`]).
    pub(super) fn importance(&self, count: usize, seed: u64) -> Vec<MapLight> {
        let energy = self.luminance_energy();
        let Some(last) = energy.iter().rposition(|&e| e > 0.0) else {
            return Vec::new();
        };
        if count == 0 {
            return Vec::new();
        }
        let mut cdf = Vec::with_capacity(energy.len());
        let mut total = 0.0f64;
        for e in energy {
            total += e;
            cdf.push(total);
        }
        // The strata increase with k, so equal picks are adjacent: one light per run.
        let mut picks: Vec<(usize, usize)> = Vec::new();
        for k in 0..count {
            let xi = Rng::new(seed, Stream::Environment, &[k as u64]).next_f32() as f64;
            let target = (k as f64 + xi) / count as f64 * total;
            // The first pixel whose CDF passes the target has non-zero energy (a zero pixel
            // repeats its predecessor's CDF); rounding may push the target past the end.
            let p = cdf.partition_point(|&c| c <= target).min(last);
            match picks.last_mut() {
                Some((q, m)) if *q == p => *m += 1,
                _ => picks.push((p, 1)),
            }
        }
        // Each pick has the colour of its pixel and luminance total / count.
        let share = total / count as f64;
        let mut lights: Vec<MapLight> = picks
            .iter()
            .map(|&(p, m)| {
                let (i, j) = (p % self.width, p / self.width);
                let l = self.texel(i, j);
                MapLight {
                    toward: self.pixel_direction(i, j),
                    energy: l.as_dvec3() * (m as f64 * share / luminance(l) as f64),
                }
            })
            .collect();
        // Make each channel's total exact.
        let exact = self.integral();
        let sampled: DVec3 = lights.iter().map(|l| l.energy).sum();
        for c in 0..3 {
            if sampled[c] > 0.0 {
                let s = exact[c] / sampled[c];
                lights.iter_mut().for_each(|l| l.energy[c] *= s);
            } else if exact[c] > 0.0 {
                // No picked pixel has this channel (a dim pixel of a colour found nowhere
                // else): spread it over the picks so the energy is still all there.
                for (l, &(_, m)) in lights.iter_mut().zip(&picks) {
                    l.energy[c] = exact[c] * m as f64 / count as f64;
                }
            }
        }
        lights
    }
}
