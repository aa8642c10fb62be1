//! Bottom-up clustering: greedy agglomerative merging under the size metric (Walter et al.
//! 2005, section 4.1), made fast with a kd-tree nearest-neighbour search and a heap of each
//! cluster's nearest neighbour (the approach of Walter et al., "Fast agglomerative clustering
//! for rendering", 2008).
//!
//! With exact nearest neighbours the result is exactly the greedy clustering: the size
//! metric only grows when a cluster grows (more intensity, a larger box, a wider cone), so a
//! cluster's nearest neighbour stays its nearest neighbour until one of the two is merged,
//! and the heap's smallest live entry is always the globally closest pair. Ties are broken
//! by cluster index. `agglomerate_exhaustive` finds each nearest neighbour by scanning every
//! cluster; the tests check that the unbounded kd-tree search gives the same merges.
//!
//! This is the oracle: `Builder::LocallyOrdered` (locally_ordered.rs) is the builder renderings use,
//! and the builders benchmark and tests hold its cuts against this one's. Once oriented
//! clusters have wide cones, the angular term of the metric is about the same for every
//! candidate and the search bound prunes little, so the exact search grows faster than
//! n log n (docs/benchmarks.md, "Tree builders").

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use rayon::prelude::*;

use super::cluster::{ClusterBounds, Clustering};
use crate::math::{Aabb, Cone, angle_between};

const DEAD: u32 = u32::MAX;
const NONE: u32 = u32::MAX;
/// Clusters per kd-tree leaf.
const LEAF_SIZE: usize = 8;

/// A candidate merge: `a`'s nearest neighbour is `b` at metric `size`.
#[derive(Clone, Copy, Debug)]
struct Candidate {
    size: f32,
    a: u32,
    b: u32,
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
    /// Reversed, so that `BinaryHeap` pops the smallest size (then the smallest indices).
    fn cmp(&self, o: &Self) -> Ordering {
        o.size
            .total_cmp(&self.size)
            .then(o.a.cmp(&self.a))
            .then(o.b.cmp(&self.b))
    }
}

/// Whether (size, index) `x` is better than `best`.
fn better(x: (f32, u32), best: (f32, u32)) -> bool {
    x.0 < best.0 || (x.0 == best.0 && x.1 < best.1)
}

/// Exact greedy agglomerative clustering of `leaves`; `c2` is the c^2 of the size metric (0 to
/// ignore cones). The oracle the fast builder is measured against.
pub fn agglomerate(leaves: &[ClusterBounds], c2: f32) -> Clustering {
    greedy(leaves, c2, Search::KdTree)
}

/// The same clustering, each nearest neighbour found by scanning every cluster: quadratic, the
/// reference that `agglomerate` is checked against.
pub fn agglomerate_exhaustive(leaves: &[ClusterBounds], c2: f32) -> Clustering {
    greedy(leaves, c2, Search::Exhaustive)
}

#[derive(Clone, Copy, PartialEq)]
enum Search {
    /// Best-first kd-tree search.
    KdTree,
    /// A scan of every cluster.
    Exhaustive,
}

fn greedy(leaves: &[ClusterBounds], c2: f32, search: Search) -> Clustering {
    let n = leaves.len();
    let mut merges = Vec::with_capacity(n.saturating_sub(1));
    let mut clusters = Vec::with_capacity((2 * n).saturating_sub(1));
    clusters.extend_from_slice(leaves);
    if n < 2 {
        return Clustering::of_all(n, merges, clusters);
    }
    let mut alive = vec![true; n];
    alive.reserve(n - 1);
    let alive_ids: Vec<u32> = (0..n as u32).collect();
    let mut kd = KdTree::build(&clusters, &alive_ids, c2);

    let initial: Vec<Candidate> = match search {
        Search::KdTree => (0..n as u32)
            .into_par_iter()
            .map_init(BinaryHeap::new, |stack, a| {
                kd.nearest(&clusters, a, c2, stack)
            })
            .flatten()
            .collect(),
        Search::Exhaustive => (0..n as u32)
            .into_par_iter()
            .filter_map(|a| nearest_exhaustive(&clusters, &alive, a, c2))
            .collect(),
    };
    let mut heap = BinaryHeap::from(initial);
    let mut stack = BinaryHeap::new();
    let mut live = n;
    let mut live_at_build = n;
    while let Some(Candidate { a, b, .. }) = heap.pop() {
        if !alive[a as usize] {
            continue;
        }
        let next = |clusters: &[ClusterBounds],
                    alive: &[bool],
                    kd: &KdTree,
                    stack: &mut BinaryHeap<Visit>,
                    a: u32| match search {
            Search::KdTree => kd.nearest(clusters, a, c2, stack),
            Search::Exhaustive => nearest_exhaustive(clusters, alive, a, c2),
        };
        if !alive[b as usize] {
            if let Some(c) = next(&clusters, &alive, &kd, &mut stack, a) {
                heap.push(c);
            }
            continue;
        }
        let m = clusters.len() as u32;
        clusters.push(clusters[a as usize].union(&clusters[b as usize]));
        alive[a as usize] = false;
        alive[b as usize] = false;
        alive.push(true);
        merges.push([a, b]);
        live -= 1;
        if live == 1 {
            break;
        }
        if search == Search::KdTree {
            if 2 * live < live_at_build && live > LEAF_SIZE {
                // Merged boxes have grown the kd-tree's bounds and left dead slots: rebuild it
                // over the live clusters (amortised O(n log n) over the whole build).
                let ids: Vec<u32> = (0..clusters.len() as u32)
                    .filter(|&i| alive[i as usize])
                    .collect();
                kd = KdTree::build(&clusters, &ids, c2);
                live_at_build = live;
            } else {
                kd.replace(a, m, &clusters[m as usize]);
                kd.remove(b);
            }
        }
        if let Some(c) = next(&clusters, &alive, &kd, &mut stack, m) {
            heap.push(c);
        }
    }
    Clustering::of_all(n, merges, clusters)
}

/// A kd-tree node waiting in a best-first search, smallest bound first.
struct Visit {
    bound: f32,
    node: u32,
}

impl PartialEq for Visit {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for Visit {}
impl PartialOrd for Visit {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Visit {
    fn cmp(&self, o: &Self) -> Ordering {
        o.bound.total_cmp(&self.bound).then(o.node.cmp(&self.node))
    }
}

fn nearest_exhaustive(
    clusters: &[ClusterBounds],
    alive: &[bool],
    a: u32,
    c2: f32,
) -> Option<Candidate> {
    let ca = &clusters[a as usize];
    let mut best = (f32::INFINITY, NONE);
    for (x, c) in clusters.iter().enumerate() {
        let x = x as u32;
        if x != a && alive[x as usize] {
            let size = ca.union(c).size(c2);
            if better((size, x), best) {
                best = (size, x);
            }
        }
    }
    (best.1 != NONE).then_some(Candidate {
        size: best.0,
        a,
        b: best.1,
    })
}

/// A kd-tree over cluster centres, and for oriented lights (c2 > 0) over their cone axes too,
/// scaled by c: the space in which the size metric measures distance. Each node bounds the
/// boxes and the cones of the clusters below it and keeps their smallest intensity, so that
/// its lower bound on the metric against any cluster is cheap.
struct KdTree {
    nodes: Vec<KdNode>,
    /// Cluster id in each slot, or DEAD.
    slots: Vec<u32>,
    /// The leaf of each slot.
    slot_leaf: Vec<u32>,
    /// The slot of each cluster id (NONE when not in the tree).
    cluster_slot: Vec<u32>,
}

struct KdNode {
    bbox: Aabb,
    cone: Cone,
    min_intensity: f32,
    live: u32,
    parent: u32,
    /// Children, or NONE for a leaf.
    left: u32,
    right: u32,
    /// Slot range of a leaf.
    start: u32,
    end: u32,
}

impl KdTree {
    fn build(clusters: &[ClusterBounds], ids: &[u32], c2: f32) -> KdTree {
        let mut slots = ids.to_vec();
        let mut tree = KdTree {
            nodes: Vec::new(),
            slots: Vec::new(),
            slot_leaf: vec![0; ids.len()],
            cluster_slot: vec![NONE; clusters.len() + ids.len()],
        };
        tree.split(clusters, &mut slots, 0, NONE, c2.sqrt());
        tree.slots = slots;
        for (slot, &id) in tree.slots.iter().enumerate() {
            tree.cluster_slot[id as usize] = slot as u32;
        }
        tree
    }

    /// Builds the subtree over `slots[..]` (which start at slot `offset`), returns its index.
    fn split(
        &mut self,
        clusters: &[ClusterBounds],
        slots: &mut [u32],
        offset: usize,
        parent: u32,
        c: f32,
    ) -> u32 {
        let index = self.nodes.len() as u32;
        let (mut bbox, mut centres, mut axes, mut min_intensity) =
            (Aabb::EMPTY, Aabb::EMPTY, Aabb::EMPTY, f32::INFINITY);
        let mut cone: Option<Cone> = None;
        for &id in slots.iter() {
            let k = &clusters[id as usize];
            bbox = bbox.union(k.bbox);
            centres = centres.union(Aabb::point(k.bbox.centre()));
            axes = axes.union(Aabb::point(k.cone.axis * c));
            min_intensity = min_intensity.min(k.intensity);
            cone = Some(cone.map_or(k.cone, |u| u.union(k.cone)));
        }
        let cone = cone.unwrap_or(Cone {
            axis: glam::Vec3::Z,
            half_angle: std::f32::consts::PI,
        });
        self.nodes.push(KdNode {
            bbox,
            cone,
            min_intensity,
            live: slots.len() as u32,
            parent,
            left: NONE,
            right: NONE,
            start: offset as u32,
            end: (offset + slots.len()) as u32,
        });
        if slots.len() <= LEAF_SIZE {
            for s in offset..offset + slots.len() {
                self.slot_leaf[s] = index;
            }
            return index;
        }
        // The widest of the six key dimensions (centre, and axis times c), at the median.
        let (ec, ea) = (centres.extent(), axes.extent());
        let widths = [ec.x, ec.y, ec.z, ea.x, ea.y, ea.z];
        let dim = (0..6).fold(0, |best, d| if widths[d] > widths[best] { d } else { best });
        let key = |id: u32| {
            let k = &clusters[id as usize];
            if dim < 3 {
                k.bbox.centre()[dim]
            } else {
                k.cone.axis[dim - 3]
            }
        };
        let mid = slots.len() / 2;
        slots.select_nth_unstable_by(mid, |&p, &q| key(p).total_cmp(&key(q)).then(p.cmp(&q)));
        let (lo, hi) = slots.split_at_mut(mid);
        let left = self.split(clusters, lo, offset, index, c);
        let right = self.split(clusters, hi, offset + mid, index, c);
        let node = &mut self.nodes[index as usize];
        (node.left, node.right) = (left, right);
        index
    }

    /// Puts cluster `m` in the slot of `a` (its child), growing the bounds up the tree.
    fn replace(&mut self, a: u32, m: u32, bounds: &ClusterBounds) {
        let slot = self.cluster_slot[a as usize];
        self.cluster_slot[a as usize] = NONE;
        if self.cluster_slot.len() <= m as usize {
            self.cluster_slot.resize(m as usize + 1, NONE);
        }
        self.cluster_slot[m as usize] = slot;
        self.slots[slot as usize] = m;
        let mut node = self.slot_leaf[slot as usize];
        while node != NONE {
            let n = &mut self.nodes[node as usize];
            n.bbox = n.bbox.union(bounds.bbox);
            n.cone = n.cone.union(bounds.cone);
            node = n.parent;
        }
    }

    /// Takes cluster `b` out of the tree.
    fn remove(&mut self, b: u32) {
        let slot = self.cluster_slot[b as usize];
        self.cluster_slot[b as usize] = NONE;
        self.slots[slot as usize] = DEAD;
        let mut node = self.slot_leaf[slot as usize];
        while node != NONE {
            let n = &mut self.nodes[node as usize];
            n.live -= 1;
            node = n.parent;
        }
    }

    /// A lower bound on the metric of `a` merged with any cluster under `node`: the merged box
    /// spans at least a's extent plus the gap to the node's box on each axis; the merged cone
    /// is at least a's, and at least half of a's angle plus the angular gap from a's axis to
    /// the node's cone (the smallest cone of two has half-angle (beta_a + theta + beta_x) / 2);
    /// the intensity is at least a's plus the node's smallest.
    fn lower_bound(&self, a: &ClusterBounds, node: &KdNode, c2: f32) -> f32 {
        let gap = (node.bbox.min - a.bbox.max)
            .max(a.bbox.min - node.bbox.max)
            .max(glam::Vec3::ZERO);
        let span = a.bbox.extent().max(glam::Vec3::ZERO) + gap;
        let angular = if c2 > 0.0 {
            let theta =
                (angle_between(a.cone.axis, node.cone.axis) - node.cone.half_angle).max(0.0);
            let beta = a
                .cone
                .half_angle
                .max(0.5 * (a.cone.half_angle + theta))
                .min(std::f32::consts::PI);
            1.0 - beta.cos()
        } else {
            0.0
        };
        // Shaved by a few ulps so that float rounding never prunes an exact tie.
        (a.intensity + node.min_intensity)
            * (span.length_squared() + c2 * angular * angular)
            * (1.0 - 1e-5)
    }

    /// `a`'s nearest live neighbour by best-first branch and bound; `queue` is scratch space.
    fn nearest(
        &self,
        clusters: &[ClusterBounds],
        a: u32,
        c2: f32,
        queue: &mut BinaryHeap<Visit>,
    ) -> Option<Candidate> {
        let ca = &clusters[a as usize];
        let mut best = (f32::INFINITY, NONE);
        queue.clear();
        queue.push(Visit {
            bound: 0.0,
            node: 0,
        });
        while let Some(Visit { bound, node: index }) = queue.pop() {
            let node = &self.nodes[index as usize];
            if bound > best.0 {
                // Every node still queued has a bound at least this large.
                break;
            }
            if node.live == 0 {
                continue;
            }
            if node.left == NONE {
                for &x in &self.slots[node.start as usize..node.end as usize] {
                    if x == DEAD || x == a {
                        continue;
                    }
                    let cx = &clusters[x as usize];
                    // The merged cone is at least as wide as either: a bound without
                    // trigonometry that spares most candidates the exact cone union.
                    let lower = ca.union_size_lower_bound(cx, c2);
                    if lower * (1.0 - 1e-5) > best.0 {
                        continue;
                    }
                    let size = ca.union(cx).size(c2);
                    if better((size, x), best) {
                        best = (size, x);
                    }
                }
                continue;
            }
            let (l, r) = (
                &self.nodes[node.left as usize],
                &self.nodes[node.right as usize],
            );
            if l.live > 0 {
                queue.push(Visit {
                    bound: self.lower_bound(ca, l, c2),
                    node: node.left,
                });
            }
            if r.live > 0 {
                queue.push(Visit {
                    bound: self.lower_bound(ca, r, c2),
                    node: node.right,
                });
            }
        }
        (best.1 != NONE).then_some(Candidate {
            size: best.0,
            a,
            b: best.1,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::{Rng, Stream};
    use glam::Vec3;

    fn random_lights(n: usize, oriented: bool, seed: u64) -> Vec<ClusterBounds> {
        let mut rng = Rng::new(seed, Stream::Camera, &[]);
        (0..n)
            .map(|_| {
                let p = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 100.0;
                let normal = if oriented {
                    Vec3::new(
                        rng.next_f32() - 0.5,
                        rng.next_f32() - 0.5,
                        rng.next_f32() - 0.5,
                    )
                    .normalize()
                } else {
                    Vec3::Z
                };
                // Intensities over six orders of magnitude, and some coincident lights.
                let p = if rng.next_f32() < 0.05 {
                    Vec3::splat(50.0)
                } else {
                    p
                };
                ClusterBounds::new(
                    Aabb::point(p),
                    Cone::of(normal),
                    10f32.powf(rng.next_f32() * 6.0 - 3.0),
                )
            })
            .collect()
    }

    #[test]
    fn kd_tree_search_gives_exactly_the_exhaustive_greedy_merges() {
        for (n, oriented) in [
            (1, false),
            (2, false),
            (9, true),
            (500, false),
            (1500, true),
        ] {
            let leaves = random_lights(n, oriented, n as u64);
            let c2 = if oriented { 3.0 * 100.0 * 100.0 } else { 0.0 };
            let exact = agglomerate(&leaves, c2).merges;
            assert_eq!(exact.len(), n.saturating_sub(1));
            assert_eq!(
                exact,
                agglomerate_exhaustive(&leaves, c2).merges,
                "{n} lights"
            );
        }
    }

    #[test]
    fn every_cluster_is_merged_exactly_once() {
        let n = 3000;
        check_merges(n, &agglomerate(&random_lights(n, true, 7), 1e4).merges);
    }

    fn check_merges(n: usize, merges: &[[u32; 2]]) {
        assert_eq!(merges.len(), n - 1);
        let mut used = vec![false; 2 * n - 1];
        for (k, [a, b]) in merges.iter().enumerate() {
            for c in [*a, *b] {
                assert!(
                    (c as usize) < n + k,
                    "merge {k} uses cluster {c} before it exists"
                );
                assert!(!used[c as usize], "cluster {c} merged twice");
                used[c as usize] = true;
            }
        }
        assert_eq!(
            used.iter().filter(|&&u| !u).count(),
            1,
            "only the root is never merged"
        );
    }
}
