//! Median cut (Debevec 2005, "A median cut algorithm for light probe sampling"), generalised
//! to any count: the regions, the summed-area tables that split them at their energy median,
//! and each final region's light (see [`Partition::MedianCut`](super::Partition::MedianCut)).

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::f64::consts::{PI, TAU};

use glam::DVec3;

use super::MapLight;
use crate::color::luminance;
use crate::scene::LatLong;
use crate::scene::latlong::direction_f64;

impl LatLong {
    /// Median cut into at most `count` regions (see [`Partition::MedianCut`]).
    pub(super) fn median_cut(&self, count: usize) -> Vec<MapLight> {
        if count == 0 {
            return Vec::new();
        }
        let tables = Tables::new(self);
        let mut heap = BinaryHeap::new();
        let mut done = Vec::new();
        tables.place(
            Rect {
                y0: 0,
                x0: 0,
                y1: self.height,
                x1: self.width,
            },
            &mut heap,
            &mut done,
        );
        // Every region kept holds a non-zero pixel, and each split of a region with two or
        // more makes two such regions: one more light per split.
        while heap.len() + done.len() < count {
            let Some(Region { rect, .. }) = heap.pop() else {
                break;
            };
            let (a, b) = tables.split(rect);
            tables.place(a, &mut heap, &mut done);
            tables.place(b, &mut heap, &mut done);
        }
        done.extend(heap.into_iter().map(|r| r.rect));
        done.sort_unstable();
        done.iter().map(|&rect| self.region_light(rect)).collect()
    }

    /// The light of a median-cut region, summed pixel by pixel (no prefix-sum cancellation;
    /// the regions are disjoint, so all of them together cost one pass over the map).
    fn region_light(&self, rect: Rect) -> MapLight {
        let mut energy = DVec3::ZERO;
        let mut weighted = DVec3::ZERO;
        let mut weight = 0.0;
        for j in rect.y0..rect.y1 {
            let d_omega = self.solid_angle(j);
            let mut row_energy = DVec3::ZERO;
            for i in rect.x0..rect.x1 {
                let l = self.texel(i, j);
                row_energy += l.as_dvec3();
                let w = luminance(l) as f64 * d_omega;
                weighted += w * self.pixel_direction(i, j);
                weight += w;
            }
            energy += row_energy * d_omega;
        }
        // A region whose energy surrounds it evenly (a whole constant map) has no mean
        // direction: any is as good, so the region's centre.
        let toward = if weighted.length() > 1e-9 * weight {
            weighted.normalize()
        } else {
            direction_f64(
                (rect.x0 + rect.x1) as f64 / (2 * self.width) as f64,
                (rect.y0 + rect.y1) as f64 / (2 * self.height) as f64,
            )
        };
        MapLight { toward, energy }
    }
}

/// A rectangle of pixels, columns x0..x1 and rows y0..y1 (half-open). The field order is the
/// tie-break order of equal-energy regions and the order of the final lights.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Rect {
    y0: usize,
    x0: usize,
    y1: usize,
    x1: usize,
}

impl Rect {
    /// The two halves of a cut `k` pixels into the rectangle, across columns or rows.
    fn cut(self, along_x: bool, k: usize) -> (Rect, Rect) {
        if along_x {
            let m = self.x0 + k;
            (Rect { x1: m, ..self }, Rect { x0: m, ..self })
        } else {
            let m = self.y0 + k;
            (Rect { y1: m, ..self }, Rect { y0: m, ..self })
        }
    }
}

/// A region waiting to be split, ordered by luminance energy, ties to the lower rectangle.
struct Region {
    energy: f64,
    rect: Rect,
}

impl Ord for Region {
    fn cmp(&self, other: &Self) -> Ordering {
        self.energy
            .total_cmp(&other.energy)
            .then_with(|| other.rect.cmp(&self.rect))
    }
}

impl PartialOrd for Region {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl PartialEq for Region {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Region {}

/// Summed-area tables of a map, (W + 1) x (H + 1), entry (x, y) summing pixels [0, x) x
/// [0, y): any rectangle's sum in O(1).
struct Tables {
    width: usize,
    height: usize,
    /// Luminance energy, luminance(L) dOmega (W/m^2), f64.
    energy: Vec<f64>,
    /// Pixels of non-zero luminance: exact, so a region's emptiness is never a rounding
    /// question.
    nonzero: Vec<u32>,
}

impl Tables {
    fn new(map: &LatLong) -> Tables {
        let (w, h) = (map.width, map.height);
        let pixel_energy = map.luminance_energy();
        let mut energy = vec![0.0f64; (w + 1) * (h + 1)];
        let mut nonzero = vec![0u32; (w + 1) * (h + 1)];
        for y in 0..h {
            let (mut row_energy, mut row_nonzero) = (0.0, 0);
            for x in 0..w {
                let e = pixel_energy[y * w + x];
                row_energy += e;
                row_nonzero += u32::from(e > 0.0);
                energy[(y + 1) * (w + 1) + x + 1] = energy[y * (w + 1) + x + 1] + row_energy;
                nonzero[(y + 1) * (w + 1) + x + 1] = nonzero[y * (w + 1) + x + 1] + row_nonzero;
            }
        }
        Tables {
            width: w,
            height: h,
            energy,
            nonzero,
        }
    }

    /// Luminance energy of `r`, W/m^2 (clamped at 0 against the tables' rounding).
    fn energy(&self, r: Rect) -> f64 {
        let at = |x: usize, y: usize| self.energy[y * (self.width + 1) + x];
        (at(r.x1, r.y1) - at(r.x0, r.y1) - at(r.x1, r.y0) + at(r.x0, r.y0)).max(0.0)
    }

    /// Pixels of `r` with non-zero luminance.
    fn nonzero(&self, r: Rect) -> u32 {
        let at = |x: usize, y: usize| self.nonzero[y * (self.width + 1) + x];
        // The partial sums can pass below zero; the total cannot, so modular arithmetic is
        // exact.
        at(r.x1, r.y1)
            .wrapping_sub(at(r.x0, r.y1))
            .wrapping_sub(at(r.x1, r.y0))
            .wrapping_add(at(r.x0, r.y0))
    }

    /// Files `r`: dropped if it has no energy, final if it has one non-zero pixel (it cannot
    /// be split into two lights), else onto the heap.
    fn place(&self, r: Rect, heap: &mut BinaryHeap<Region>, done: &mut Vec<Rect>) {
        match self.nonzero(r) {
            0 => {}
            1 => done.push(r),
            _ => heap.push(Region {
                energy: self.energy(r),
                rect: r,
            }),
        }
    }

    /// Splits a region with at least two non-zero pixels at its energy median along its
    /// longer side (angular lengths: the width at the region's middle polar angle against the
    /// height), or along the other side if the longer one has all the non-zero pixels in one
    /// column or row. Both halves keep a non-zero pixel.
    fn split(&self, r: Rect) -> (Rect, Rect) {
        let middle = PI * (r.y0 + r.y1) as f64 / (2 * self.height) as f64;
        let across = (r.x1 - r.x0) as f64 * TAU / self.width as f64 * middle.sin();
        let down = (r.y1 - r.y0) as f64 * PI / self.height as f64;
        let wide = across >= down;
        [wide, !wide]
            .into_iter()
            .find_map(|along_x| self.median(r, along_x).map(|k| r.cut(along_x, k)))
            .expect("two non-zero pixels differ in column or in row")
    }

    /// The cut k (pixels from the rectangle's start, across columns if `along_x`) closest to
    /// halving the energy among the cuts leaving a non-zero pixel on both sides; None if there
    /// is no such cut.
    fn median(&self, r: Rect, along_x: bool) -> Option<usize> {
        let n = if along_x { r.x1 - r.x0 } else { r.y1 - r.y0 };
        let first = |k: usize| r.cut(along_x, k).0;
        let total = self.nonzero(r);
        // The lowest cut with a non-zero pixel before it, the highest with one after it.
        let low = first_true(1, n, |k| self.nonzero(first(k)) > 0);
        let high = first_true(1, n, |k| self.nonzero(first(k)) == total) - 1;
        if low > high {
            return None;
        }
        let half = self.energy(r) / 2.0;
        let k = first_true(low, high, |k| self.energy(first(k)) >= half).min(high);
        let off = |k: usize| (self.energy(first(k)) - half).abs();
        Some(if k > low && off(k - 1) < off(k) {
            k - 1
        } else {
            k
        })
    }
}

/// The smallest k in [lo, hi] with `pred(k)` (`pred` false then true over the range), or
/// hi + 1 if there is none.
fn first_true(mut lo: usize, hi: usize, pred: impl Fn(usize) -> bool) -> usize {
    let mut end = hi + 1;
    while lo < end {
        let mid = lo + (end - lo) / 2;
        if pred(mid) {
            end = mid;
        } else {
            lo = mid + 1;
        }
    }
    lo
}
