//! `ward91`: adaptive shadow testing after Ward, "Adaptive shadow testing for ray tracing"
//! (Eurographics Workshop on Rendering, 1991), the light-source test of Radiance.
//!
//! At each shading point every light's unoccluded contribution M * G * I is computed; the
//! lights are taken in decreasing order of its luminance and tested with a shadow ray until
//! the untested remainder is at most `fraction` of the unoccluded total (at least one light is
//! tested when any can contribute). The untested remainder is then added times the estimated
//! visibility V = (luminance of the tested lights' visible contribution) / (luminance of their
//! unoccluded contribution), at most 1. With fraction 0 every light is tested and the result
//! is brute force's sum, in another order.
//!
//! Simplification, named: Radiance's estimate (Ward, "The RADIANCE lighting simulation and
//! rendering system", SIGGRAPH 1994) also weighs each untested source by the
//! history of its past shadow tests (the fraction that found it visible), which makes a pixel
//! depend on the order the pixels were shaded in; here V is this shading point's ratio alone,
//! so that every pixel is independent of the others and of the threads.
//!
//! Finding them: the set a sort and scan would test (the k largest, k the fewest whose
//! remainder is at most the fraction) is found by a binary search over k with selection
//! (`select_nth_unstable`) instead of a sort, in expected linear time; the tested lights are
//! then in no particular order, which changes the sum only by float rounding. Each
//! candidate's term and shadow ray are kept for the test, in lists kept per thread, so that
//! the steady state allocates nothing.

use std::cell::RefCell;
use std::cmp::Ordering;

use glam::Vec3;

use super::Counters;
use super::batch::ShadowBatch;
use super::integrator::{Integrator, SampleKey};
use super::shading::ShadingPoint;
use crate::color::luminance;
use crate::embree::{self, ShadowRay};
use crate::lights::LightSet;

/// Ward's adaptive shadow testing.
pub struct Ward91<'a> {
    /// The lights.
    pub lights: &'a LightSet,
    /// Answers the shadow rays.
    pub rays: &'a embree::Scene,
    /// Stop testing once the untested lights sum to at most this fraction of the unoccluded
    /// total, in [0, 1].
    pub fraction: f32,
}

/// A light with a non-zero unoccluded contribution, ordered by its luminance.
#[derive(Clone, Copy, Debug)]
struct Candidate {
    luminance: f32,
    /// Its index in the shading point's list of [`Term`]s (which are in light order).
    slot: u32,
}

/// A candidate's unoccluded contribution, what clamping took from it (luminance), and its
/// shadow ray: kept so that the tested lights need not be evaluated again.
#[derive(Clone, Copy, Debug)]
struct Term {
    value: Vec3,
    lost: f32,
    ray: ShadowRay,
}

impl PartialEq for Candidate {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for Candidate {}
impl PartialOrd for Candidate {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Candidate {
    /// By contribution; ties by light order (the earlier light is the larger), so that the
    /// order is total and the lights tested never depend on the selection algorithm.
    fn cmp(&self, o: &Self) -> Ordering {
        self.luminance
            .total_cmp(&o.luminance)
            .then(o.slot.cmp(&self.slot))
    }
}

/// The number k of the largest candidates to test: the fewest, and at least 1 if there is
/// any, whose untested remainder (the luminance of the others) is at most `stop` >= 0; moves
/// them to the front of `list`, in no particular order.
fn tested_count(list: &mut [Candidate], stop: f64) -> usize {
    let sum = |c: &[Candidate]| c.iter().map(|c| c.luminance as f64).sum::<f64>();
    // Invariants: list[..lo] holds the lo largest, list[hi..] the smallest, `tail` their sum;
    // the remainder after testing the hi largest is at most `stop`, and (when lo >= 1) after
    // testing the lo largest more than `stop`; so k is in lo + 1 ..= hi.
    let (mut lo, mut hi, mut tail) = (0, list.len(), 0.0);
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        list[lo..hi].select_nth_unstable_by(mid - lo, |a, b| b.cmp(a));
        // The remainder after testing the mid + 1 largest, and after testing mid of them.
        let after = sum(&list[mid + 1..hi]) + tail;
        if after > stop {
            lo = mid + 1;
            continue;
        }
        let before = after + list[mid].luminance as f64;
        if before > stop || mid == lo {
            return mid + 1;
        }
        (hi, tail) = (mid, before);
    }
    hi
}

/// A rendering thread's candidates and their terms, kept between shading points.
#[derive(Default)]
struct Scratch {
    candidates: Vec<Candidate>,
    terms: Vec<Term>,
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

impl Integrator for Ward91<'_> {
    fn radiance(&self, sp: &ShadingPoint, _key: SampleKey, counters: &mut Counters) -> Vec3 {
        let n = self.lights.len() as u64;
        counters.record_cut(n, n, false);
        SCRATCH.with_borrow_mut(|Scratch { candidates, terms }| {
            candidates.clear();
            terms.clear();
            let mut total_lum = 0.0f64;
            sp.for_each_term(self.lights, |_, t, i| {
                let value = t.mg * i;
                let lum = luminance(value);
                candidates.push(Candidate {
                    luminance: lum,
                    slot: terms.len() as u32,
                });
                terms.push(Term {
                    value,
                    lost: luminance(t.clamped * i),
                    ray: t.ray,
                });
                total_lum += lum as f64;
            });
            let k = tested_count(candidates, self.fraction as f64 * total_lum);
            let (tested, rest) = candidates.split_at(k);
            let tested_lum: f64 = tested.iter().map(|c| c.luminance as f64).sum();
            let (visible, visible_clamped) = ShadowBatch::with(|batch| {
                for c in tested {
                    let t = &terms[c.slot as usize];
                    counters.shadow_rays += 1;
                    batch.push(self.rays, t.value, t.lost, t.ray);
                }
                batch.finish(self.rays)
            });
            let v = if tested_lum > 0.0 {
                (luminance(visible) as f64 / tested_lum).min(1.0)
            } else {
                1.0
            };
            let (mut untested, mut untested_clamped) = (Vec3::ZERO, 0.0f64);
            for c in rest {
                let t = &terms[c.slot as usize];
                untested += t.value;
                untested_clamped += t.lost as f64;
            }
            counters.clamped_luminance += visible_clamped + untested_clamped * v;
            visible + untested * v as f32
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::{Rng, Stream};

    #[test]
    fn tested_count_matches_a_sort_and_scan() {
        let mut rng = Rng::new(5, Stream::Camera, &[0x3a]);
        for case in 0..2000u64 {
            let n = rng.below(40) as usize;
            // Repeated values and zeros now and then: ties and lights of no luminance.
            let mut list: Vec<Candidate> = (0..n as u32)
                .map(|slot| Candidate {
                    luminance: match rng.below(4) {
                        0 => 0.0,
                        1 => 1.0,
                        _ => rng.next_f32() * 10f32.powi(rng.below(6) as i32),
                    },
                    slot,
                })
                .collect();
            let fraction = [0.0, 0.05, 0.1, 0.5, 1.0][case as usize % 5];
            let total: f64 = list.iter().map(|c| c.luminance as f64).sum();
            let stop = fraction * total;
            let mut sorted = list.clone();
            sorted.sort_by(|a, b| b.cmp(a));
            let mut expected = n.min(1);
            let mut remainder = total - sorted.first().map_or(0.0, |c| c.luminance as f64);
            while expected < n && remainder > stop {
                remainder -= sorted[expected].luminance as f64;
                expected += 1;
            }
            let k = tested_count(&mut list, stop);
            let (mut got, mut want): (Vec<u32>, Vec<u32>) = (
                list[..k].iter().map(|c| c.slot).collect(),
                sorted[..expected].iter().map(|c| c.slot).collect(),
            );
            got.sort_unstable();
            want.sort_unstable();
            // The scan's running remainder rounds differently from the selection's sums: allow
            // the count to differ where the remainder is within rounding of the stop.
            if got != want {
                let rest: f64 = sorted[k.min(expected)..]
                    .iter()
                    .map(|c| c.luminance as f64)
                    .sum();
                assert!(
                    (rest - stop).abs() <= 1e-9 * total.max(1e-30),
                    "case {case}: tested {got:?}, a sort and scan tests {want:?}"
                );
            }
        }
    }
}
