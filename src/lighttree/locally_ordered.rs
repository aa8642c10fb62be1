//! The tree builder for every light count: parallel locally-ordered agglomerative clustering
//! along a space-filling curve (Walter, Bala, Kulkarni and Pingali, "Fast agglomerative
//! clustering for rendering", 2008, section 3: merging mutual nearest neighbours in any order
//! gives the greedy clustering; Meister and Bittner, "Parallel locally-ordered clustering for
//! bounding volume hierarchy construction", 2017: look for a cluster's nearest neighbour only
//! among its `radius` predecessors and successors along a Morton curve).
//!
//! The clusters are kept in curve order. Each round, every cluster finds its nearest
//! neighbour under the size metric of Walter et al. 2005, section 4.1, within the window, and
//! every pair of mutual nearest neighbours merges into one cluster that takes the first one's
//! place in the order. As clusters merge the window spans ever larger regions, so that what
//! the curve put far apart still meets. The pair with the smallest (size, first position,
//! second position) is always mutual, so each round merges at least once; in practice about a
//! third of the clusters merge per round, and the work is about `radius` metric evaluations
//! per cluster per round, O(n) per round, each round parallel over the clusters.
//!
//! The result is a pure function of the lights: every nearest neighbour is a function of the
//! round's order, and merges are made in order position, whatever the number of threads.

use glam::{BVec4A, Vec4};
use rayon::prelude::*;

use super::cluster::{ClusterBounds, Clustering, LANES, SizeLanes};
use super::hierarchy::PARALLEL;
use crate::math::Aabb;

/// Predecessors and successors along the curve among which a cluster looks for its nearest
/// neighbour (docs/benchmarks.md, "Tree builders", measures 8 to 32).
pub const RADIUS: usize = 16;

/// Positions per parallel task of a round: its pair metrics (BLOCK + RADIUS rows of RADIUS)
/// fit in a core's L2 cache.
const BLOCK: usize = 1024;

/// A chunk's share of a round's outputs: its index, the index of its first merge in the
/// round, and where it writes the next round's clusters and bounds, its merges and their
/// clusters' bounds.
type Output<'a> = (
    usize,
    usize,
    &'a mut [u32],
    &'a mut [ClusterBounds],
    &'a mut [[u32; 2]],
    &'a mut [ClusterBounds],
);

/// Positions per parallel task where a round's merges are made.
const CHUNK: usize = 8 * BLOCK;

/// The share of the curve's unit cube an axis component of the normal spans, against 1 for
/// the positions. Measured with c^2 the whole squared scene diagonal: at 0 (positions only)
/// grand-central's cut stops at `max_cut` at 48% of its shading points, at 0.25, 0.5 and 1 at
/// 17 to 23%, and 0.5 gives the smallest average cuts on the room, the kitchen and
/// grand-central (docs/benchmarks.md, "Tree builders").
const NORMAL_WEIGHT: f32 = 0.5;

/// Locally-ordered clustering of `leaves` with search radius `radius` (at least 1). `c2` is
/// the c^2 of the size metric (0 to ignore cones).
pub fn locally_ordered(leaves: &[ClusterBounds], c2: f32, radius: usize) -> Clustering {
    let n = leaves.len();
    let mut merges = Vec::with_capacity(n.saturating_sub(1));
    let mut merged = Vec::with_capacity(n.saturating_sub(1));
    if n < 2 {
        return Clustering { merges, merged };
    }
    let radius = radius.max(1);
    // The live clusters' ids in curve order, and their bounds beside them, so that a window
    // reads contiguous memory.
    let mut live = curve_order(leaves, c2);
    let gather = |&i: &u32| leaves[i as usize];
    // A gather from all over the leaves, a cache miss each: in parallel where it is long.
    let mut bounds: Vec<ClusterBounds> = if n < PARALLEL {
        live.iter().map(gather).collect()
    } else {
        live.par_iter().map(gather).collect()
    };
    let mut nearest: Vec<u32> = Vec::new();
    let (mut next, mut next_bounds) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let mut scratch = Search::default();
    while live.len() > 1 {
        let len = live.len();
        let r = radius.min(len - 1);
        // Every entry is written below: what an earlier round left needs no clearing.
        fit(&mut nearest, len, 0);
        // Blocks of positions in parallel, each with its own working memory.
        let search = |scratch: &mut Search, (c, out): (usize, &mut [u32])| {
            scratch.block(&bounds, c2, r, c * BLOCK, out);
        };
        // A round of one block (every round of a pixel's gather tree) stays on this thread
        // with this build's buffers.
        if len <= BLOCK {
            search(&mut scratch, (0, &mut nearest));
        } else {
            nearest
                .par_chunks_mut(BLOCK)
                .enumerate()
                .for_each_init(Search::default, search);
        }
        // The round's merges in order position, made in parallel over chunks of positions:
        // a position keeps its cluster (no mutual neighbour) or, the first of a mutual pair,
        // puts the pair's union in its place; counts per chunk say where each chunk writes.
        let chunks = len.div_ceil(CHUNK);
        let fate = |i: usize| {
            let j = nearest[i] as usize;
            let mutual = nearest[j] as usize == i;
            (!mutual || i < j, mutual && i < j)
        };
        let count = |c: usize| {
            (c * CHUNK..len.min((c + 1) * CHUNK)).fold([0, 0], |[kept, made], i| {
                let (keeps, merges) = fate(i);
                [kept + keeps as usize, made + merges as usize]
            })
        };
        let counts: Vec<[usize; 2]> = if chunks == 1 {
            vec![count(0)]
        } else {
            (0..chunks).into_par_iter().map(count).collect()
        };
        let [kept, made] = counts
            .iter()
            .fold([0, 0], |[k, m], &[ck, cm]| [k + ck, m + cm]);
        let first_merge_here = merged.len();
        let first_cluster = n + first_merge_here;
        fit(&mut next, kept, 0);
        fit(&mut next_bounds, kept, bounds[0]);
        merges.resize(merges.len() + made, [0, 0]);
        merged.resize(first_merge_here + made, bounds[0]);
        // Each chunk's share of the four outputs, and the index of its first merge.
        let mut outputs = Vec::with_capacity(chunks);
        let (mut to_next, mut to_bounds) = (&mut next[..], &mut next_bounds[..]);
        let mut to_merges = &mut merges[first_merge_here..];
        let mut to_clusters = &mut merged[first_merge_here..];
        let mut first_merge = 0;
        for (c, &[k, m]) in counts.iter().enumerate() {
            let (a, rest) = std::mem::take(&mut to_next).split_at_mut(k);
            to_next = rest;
            let (b, rest) = std::mem::take(&mut to_bounds).split_at_mut(k);
            to_bounds = rest;
            let (d, rest) = std::mem::take(&mut to_merges).split_at_mut(m);
            to_merges = rest;
            let (e, rest) = std::mem::take(&mut to_clusters).split_at_mut(m);
            to_clusters = rest;
            outputs.push((c, first_merge, a, b, d, e));
            first_merge += m;
        }
        let make = |(c, first_merge, next, next_bounds, merges, clusters): Output| {
            let (mut kept, mut made) = (0, 0);
            for i in c * CHUNK..len.min((c + 1) * CHUNK) {
                match fate(i) {
                    (false, _) => continue,
                    (true, false) => {
                        next[kept] = live[i];
                        next_bounds[kept] = bounds[i];
                    }
                    (true, true) => {
                        let j = nearest[i] as usize;
                        let union = bounds[i].union(&bounds[j]);
                        next[kept] = (first_cluster + first_merge + made) as u32;
                        next_bounds[kept] = union;
                        merges[made] = [live[i], live[j]];
                        clusters[made] = union;
                        made += 1;
                    }
                }
                kept += 1;
            }
        };
        if chunks == 1 {
            outputs.into_iter().for_each(make);
        } else {
            outputs.into_par_iter().for_each(make);
        }
        std::mem::swap(&mut live, &mut next);
        std::mem::swap(&mut bounds, &mut next_bounds);
    }
    Clustering { merges, merged }
}

/// `v` at length `len`, entries past its old length set to `fill`: a buffer every entry of
/// which is about to be written. After the first round a round's buffers are those of the
/// round before, which was longer, so that they are only cut (a round's live clusters'
/// bounds, filled afresh, were a sequential pass over 56 bytes a cluster).
fn fit<T: Copy>(v: &mut Vec<T>, len: usize, fill: T) {
    if v.len() >= len {
        v.truncate(len);
    } else {
        v.resize(len, fill);
    }
}

/// A block's working memory for the nearest-neighbour search of a round.
#[derive(Default)]
struct Search {
    /// The bounds of the block's positions and of the `radius` on either side, in lanes.
    lanes: SizeLanes,
    /// One position's union sizes with its successors in the window (`row[k]` with the
    /// successor k + 1 places on).
    row: Vec<f32>,
    /// For each position from the block's first row on: the smallest union size with a
    /// predecessor seen so far (NaN before the first), and that predecessor's position,
    /// its bits carried in an `f32` lane so that both update by one lane select.
    before: Vec<f32>,
    before_at: Vec<f32>,
}

impl Search {
    /// The nearest neighbour of each position `start..start + out.len()` of `bounds` (the
    /// round's live clusters in curve order, at least 2) among its `r` (at least 1, less
    /// than `bounds.len()`) predecessors and successors: the smallest (size, position), so
    /// that the globally smallest pair is mutual. Rows are evaluated once each, from the
    /// block's first position less `r` on: a row's smallest entry is its position's
    /// nearest successor, and each entry is offered to the successor it pairs with as a
    /// predecessor, in row order, so that a tie keeps the earlier one. Rows of at least
    /// [`LANES`] pairs are computed and offered [`LANES`] at a time (the lanes padded, so
    /// that a row may run past the last cluster: what it computes there reaches no
    /// position of the block); shorter ones (the gather trees' radius 2) one pair at a time.
    fn block(
        &mut self,
        bounds: &[ClusterBounds],
        c2: f32,
        r: usize,
        start: usize,
        out: &mut [u32],
    ) {
        let len = bounds.len();
        let end = start + out.len();
        let first = start.saturating_sub(r);
        let rows = end - first;
        let lanes_wide = r >= LANES;
        let stride = if lanes_wide {
            r.next_multiple_of(LANES)
        } else {
            r
        };
        if lanes_wide {
            self.lanes
                .fill(&bounds[first..len.min(end + r)], rows + stride);
        }
        self.row.clear();
        self.row.resize(stride, f32::INFINITY);
        self.before.clear();
        self.before.resize(rows + stride, f32::NAN);
        self.before_at.clear();
        self.before_at.resize(rows + stride, 0.0);
        // The lanes of a row's last chunk that lie in the window (all of them unless the
        // radius is not a multiple of LANES).
        let last_chunk = stride / LANES;
        let in_window = BVec4A::from_array(std::array::from_fn(|l| stride + l < r + LANES));
        for (li, i) in (first..end).enumerate() {
            // Successors that exist in the window.
            let after = r.min(len - 1 - i);
            if lanes_wide {
                self.lanes.row(li, c2, &mut self.row);
                for (q, chunk) in self.row.chunks_exact_mut(LANES).enumerate() {
                    let x = comparable(Vec4::from_slice(chunk));
                    x.write_to_slice(chunk);
                    let at = li + 1 + q * LANES;
                    let b = Vec4::from_slice(&self.before[at..at + LANES]);
                    let mut offer = !b.cmple(x);
                    if q + 1 == last_chunk {
                        offer &= in_window;
                    }
                    Vec4::select(offer, x, b).write_to_slice(&mut self.before[at..at + LANES]);
                    let from = Vec4::from_slice(&self.before_at[at..at + LANES]);
                    let me = Vec4::splat(f32::from_bits(i as u32));
                    Vec4::select(offer, me, from)
                        .write_to_slice(&mut self.before_at[at..at + LANES]);
                }
            } else {
                let a = &bounds[i];
                for (k, b) in bounds[i + 1..i + 1 + after].iter().enumerate() {
                    let x = comparable_one(a.union_size(b, c2));
                    self.row[k] = x;
                    let at = li + 1 + k;
                    // NaN (no predecessor yet) takes any size.
                    if self.before[at].is_nan() || x < self.before[at] {
                        self.before[at] = x;
                        self.before_at[at] = f32::from_bits(i as u32);
                    }
                }
            }
            if i < start {
                continue;
            }
            // The nearest successor: the first of the row's smallest.
            let row = &self.row[..after];
            let smallest = if after == stride && lanes_wide {
                row.chunks_exact(LANES)
                    .map(Vec4::from_slice)
                    .fold(Vec4::INFINITY, Vec4::min)
                    .min_element()
            } else {
                row.iter().copied().fold(f32::INFINITY, f32::min)
            };
            let successor = row.iter().position(|&x| x == smallest);
            let before = self.before[li];
            // A predecessor comes before every successor: it wins a tie.
            out[i - start] = match successor {
                Some(k) if before.is_nan() || smallest < before => (i + 1 + k) as u32,
                _ => self.before_at[li].to_bits(),
            };
        }
    }
}

/// Union sizes as the search compares them: never negative, so -0 is made +0 (which
/// compares equal, and `f32::total_cmp` orders after) and anything not at least 0 (a NaN
/// from damaged bounds) +infinity, so that the lanes' comparisons order them as
/// `f32::total_cmp` orders the sizes that occur.
#[inline(always)]
fn comparable(x: Vec4) -> Vec4 {
    Vec4::select(x.cmpge(Vec4::ZERO), x + Vec4::ZERO, Vec4::INFINITY)
}

/// [`comparable`] of one size.
#[inline(always)]
fn comparable_one(x: f32) -> f32 {
    if x >= 0.0 { x + 0.0 } else { f32::INFINITY }
}

/// The leaves' indices along a Morton curve through their box centres, normalised to the
/// lights' bounding box, and for oriented lights (c2 > 0) their cone axes as well (scaled by
/// `NORMAL_WEIGHT`): a six-dimensional curve, so that lights facing apart start apart.
fn curve_order(leaves: &[ClusterBounds], c2: f32) -> Vec<u32> {
    let frame = leaves
        .iter()
        .fold(Aabb::EMPTY, |b, l| b.union(Aabb::point(l.bbox.centre())));
    let scale = frame.extent().max_element();
    let scale = if scale > 0.0 && scale.is_finite() {
        1.0 / scale
    } else {
        0.0
    };
    let oriented = c2 > 0.0;
    let mut keyed: Vec<(u64, u32)> = leaves
        .par_iter()
        .enumerate()
        .map(|(i, l)| {
            let p = (l.bbox.centre() - frame.min) * scale;
            let key = if oriented {
                let d = (l.cone.axis + 1.0) * (0.5 * NORMAL_WEIGHT);
                morton([p.x, p.y, p.z, d.x, d.y, d.z])
            } else {
                morton([p.x, p.y, p.z])
            };
            (key, i as u32)
        })
        .collect();
    keyed.par_sort_unstable();
    keyed.into_iter().map(|(_, i)| i).collect()
}

/// The Morton code of a point of the unit cube of D dimensions (D = 3 or 6): 63 / D bits per
/// coordinate, interleaved, the first coordinate's bit highest.
fn morton<const D: usize>(p: [f32; D]) -> u64 {
    let bits = 63 / D as u32;
    let cells = (1u64 << bits) as f32;
    let q = p.map(|x| {
        // NaN and out-of-range values clamp to the cube (a cast saturates and maps NaN to 0).
        ((x * cells) as u64).min((1 << bits) - 1)
    });
    let mut code = 0u64;
    for bit in (0..bits).rev() {
        for &c in &q {
            code = (code << 1) | ((c >> bit) & 1);
        }
    }
    code
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Cone;
    use glam::Vec3;

    #[test]
    fn morton_codes_interleave_the_coordinates() {
        // x = 0b10, y = 0b01, z = 0 on a 4-cell axis (of 2^21): bits x1 y1 z1 x0 y0 z0 at the
        // bottom of the code are 1 0 0 0 1 0.
        let cell = 1.0 / (1u64 << 21) as f32;
        let code = morton([2.5 * cell, 1.5 * cell, 0.5 * cell]);
        assert_eq!(code, 0b100_010);
        assert_eq!(morton([1.0f32; 3]), (1u64 << 63) - 1);
        assert_eq!(morton([f32::NAN; 6]), 0);
    }

    /// Lights of random positions (a few coincident), normals (`oriented`) and intensities
    /// over six orders of magnitude, from proptest's choices.
    fn lights(raw: &[(f32, f32, f32, f32, f32, f32)], oriented: bool) -> Vec<ClusterBounds> {
        raw.iter()
            .enumerate()
            .map(|(i, &(x, y, z, u, v, e))| {
                let p = if i % 17 == 3 {
                    Vec3::splat(5.0)
                } else {
                    Vec3::new(x, y, z)
                };
                let normal = if oriented {
                    let (cos_t, phi) = (2.0 * u - 1.0, std::f32::consts::TAU * v);
                    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
                    Vec3::new(sin_t * phi.cos(), sin_t * phi.sin(), cos_t)
                } else {
                    Vec3::Z
                };
                ClusterBounds::new(Aabb::point(p), Cone::of(normal), 10f32.powf(6.0 * e - 3.0))
            })
            .collect()
    }

    /// The clusters the merges make, leaves first.
    fn clusters(leaves: &[ClusterBounds], merges: &[[u32; 2]]) -> Vec<ClusterBounds> {
        let mut c = leaves.to_vec();
        for &[a, b] in merges {
            c.push(c[a as usize].union(&c[b as usize]));
        }
        c
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        #[test]
        fn every_light_is_in_exactly_one_leaf_and_clusters_hold_their_children(
            raw in proptest::collection::vec(
                (0f32..100.0, 0f32..100.0, 0f32..100.0, 0f32..1.0, 0f32..1.0, 0f32..1.0),
                1..600,
            ),
            oriented: bool,
            radius in 1usize..24,
        ) {
            let leaves = lights(&raw, oriented);
            let c2 = if oriented { 3e4 } else { 0.0 };
            let n = leaves.len();
            let Clustering { merges, merged: made } = locally_ordered(&leaves, c2, radius);
            // n - 1 merges, each of two clusters that already exist and were not merged
            // before: a binary tree whose leaves are the lights, each once.
            proptest::prop_assert_eq!(merges.len(), n - 1);
            let mut used = vec![false; 2 * n - 1];
            for (k, &[a, b]) in merges.iter().enumerate() {
                for x in [a, b] {
                    proptest::prop_assert!((x as usize) < n + k);
                    proptest::prop_assert!(!used[x as usize], "cluster {} merged twice", x);
                    used[x as usize] = true;
                }
            }
            proptest::prop_assert_eq!(used.iter().filter(|&&u| !u).count(), 1);
            let all = clusters(&leaves, &merges);
            proptest::prop_assert_eq!(&all[n..], &made[..]);
            for (k, &[a, b]) in merges.iter().enumerate() {
                let (p, ca, cb) = (&all[n + k], &all[a as usize], &all[b as usize]);
                // Intensity the exact sum (f32 addition of the two children).
                proptest::prop_assert_eq!(p.intensity, ca.intensity + cb.intensity);
                for child in [ca, cb] {
                    proptest::prop_assert!(p.bbox.union(child.bbox) == p.bbox);
                    let theta = crate::math::angle_between(p.cone.axis, child.cone.axis);
                    // A cone of half-angle pi holds every direction.
                    proptest::prop_assert!(
                        p.cone.half_angle >= std::f32::consts::PI
                            || theta + child.cone.half_angle <= p.cone.half_angle + 1e-4,
                        "cone {:?} does not hold {:?}", p.cone, child.cone
                    );
                }
            }
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]
        /// The search gives each position the smallest (size, position) of its window, as
        /// a plain search of every pair by `f32::total_cmp` does: lanes or not, any radius,
        /// any block, ties (copies of one light, zero intensities) included.
        #[test]
        fn the_search_finds_each_windows_smallest_pair(
            raw in proptest::collection::vec(
                (0f32..100.0, 0f32..100.0, 0f32..100.0, 0f32..1.0, 0f32..1.0, 0f32..1.0),
                2..300,
            ),
            oriented: bool,
            radius in 1usize..24,
            zeros in 0usize..4,
            block in 1usize..200,
        ) {
            let mut leaves = lights(&raw, oriented);
            for l in leaves.iter_mut().step_by(zeros + 2).take(zeros * 10) {
                *l = ClusterBounds::new(l.bbox, l.cone, 0.0);
            }
            let c2 = if oriented { 3e4 } else { 0.0 };
            let len = leaves.len();
            let r = radius.min(len - 1);
            let mut search = Search::default();
            let mut start = 0;
            while start < len {
                let mut out = vec![0; block.min(len - start)];
                search.block(&leaves, c2, r, start, &mut out);
                for (i, &got) in (start..).zip(&out) {
                    let window = i.saturating_sub(r)..len.min(i + r + 1);
                    let want = window
                        .filter(|&j| j != i)
                        .min_by(|&a, &b| {
                            let size = |j: usize| leaves[i].union_size(&leaves[j], c2);
                            size(a).total_cmp(&size(b)).then(a.cmp(&b))
                        })
                        .expect("a window holds a neighbour");
                    proptest::prop_assert_eq!(got as usize, want, "position {} of {}", i, len);
                }
                start += out.len();
            }
        }
    }

    #[test]
    fn one_thread_and_two_give_the_same_merges() {
        let mut rng = crate::sampling::Rng::new(9, crate::sampling::Stream::Camera, &[]);
        let raw: Vec<_> = (0..20_000)
            .map(|_| {
                let mut f = || rng.next_f32();
                (100.0 * f(), 100.0 * f(), 100.0 * f(), f(), f(), f())
            })
            .collect();
        let leaves = lights(&raw, true);
        let on = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| locally_ordered(&leaves, 3e4, RADIUS).merges)
        };
        assert_eq!(on(1), on(2));
    }

    #[test]
    fn two_groups_far_apart_meet_only_at_the_root() {
        let leaves: Vec<ClusterBounds> = (0..64)
            .map(|i| {
                let x = if i % 2 == 0 { 0.0 } else { 1000.0 } + (i / 2) as f32 * 0.01;
                ClusterBounds::new(Aabb::point(Vec3::new(x, 0.0, 0.0)), Cone::of(Vec3::Z), 1.0)
            })
            .collect();
        let Clustering { merges, merged } = locally_ordered(&leaves, 0.0, 4);
        let clusters = [&leaves[..], &merged[..]].concat();
        let root = merges.len() + leaves.len() - 1;
        let [a, b] = merges[merges.len() - 1];
        for child in [a, b] {
            let d = clusters[child as usize].bbox.diagonal_squared();
            assert!(d < 1.0, "child of the root spans {d}");
        }
        assert_eq!(clusters.len() - 1, root);
    }
}
