//! Cut selection at one shading point (Walter et al. 2005, section 4.3; notes section 4).

use std::cell::RefCell;
use std::collections::BinaryHeap;

use glam::Vec3;

use super::packed::{PackedNode, PackedTrees};
use super::pending::{
    KNOWN_BLOCKED, KNOWN_VISIBLE, NO_RAY, PendingRays, heap_bound, heap_key, heap_slot,
};
use super::point::PointReceiver;
use crate::color::luminance;
use crate::embree::ShadowRay;
use crate::lighttree::LightKind;
use crate::scene::CutSettings;

/// What one cut cost, and what VPL clamping took from its estimate.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CutStats {
    /// Clusters in the final cut: those dropped for a zero bound take no place in it (they
    /// cost no shadow ray and their contribution is exactly 0).
    pub size: u32,
    /// Nodes whose bound and estimate were computed.
    pub nodes_visited: u32,
    /// The cut's estimate of the luminance that clamping removed.
    pub clamped: f32,
    /// Whether refinement stopped at `max_cut` with a bound still over the threshold.
    pub at_max_cut: bool,
    /// Batches of shadow rays traced.
    pub batches: u32,
}

/// What a representative light gives the cut at a shading point: M * G (per channel), the
/// luminance of the M * G that VPL clamping took from it, and its shadow ray, `None` where
/// the light is known to be blocked without one (a directional light whose ray would pass
/// through none of the scene's portals).
pub type Term = (Vec3, f32, Option<ShadowRay>);

/// What a cut knows of a new cluster's visibility before any shadow ray: reconstruction
/// cuts (Walter et al. 2005, section 5) take it from the cuts of neighbouring image samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Known {
    /// Nothing: its representative's shadow ray decides, as in Lightcuts.
    Unknown,
    /// Visible: its estimate counts without a shadow ray.
    Visible,
    /// Blocked: it contributes nothing and is not refined.
    Blocked,
}

/// The end of a cluster the cut made ([`CutObserver::finished`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fate {
    /// Refined into its children.
    Refined,
    /// In the final cut, its representative visible.
    Visible,
    /// In the final cut, its representative blocked.
    Blocked,
    /// In the final cut with nothing traced: its representative's M * G is exactly zero
    /// (or it was known blocked), so visibility was never asked.
    Untested,
    /// Not made: a directional cluster whose directions meet none of the portals' cones
    /// from the point (bound 0), so that every one of its lights is blocked there. Given
    /// only to an observer that records, after the clusters made.
    Outside,
}

/// A cluster the cut made, in the order made (its index is its slot).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Made {
    /// Which tree, in [`LightKind`] order.
    pub tree: u8,
    /// The node.
    pub node: u32,
    /// The slot of the cluster it was made by refining, `None` for a tree's root.
    pub parent: Option<u32>,
    /// What became of it.
    pub fate: Fate,
}

/// Watches a cut being selected: asked what is known of each cluster as it is made, and
/// told at the end what became of every cluster. [`TraceAll`] knows nothing and keeps
/// nothing: plain Lightcuts.
pub trait CutObserver {
    /// Cluster `slot` (made in this order, from 0), of node `node` of tree `tree`, made by
    /// refining cluster `parent` (`None` for a tree's root): what is known of its
    /// visibility.
    fn known(&mut self, slot: u32, parent: Option<u32>, tree: usize, node: u32) -> Known;

    /// Whether [`CutObserver::finished`] wants the clusters (making the list costs a pass
    /// over them).
    const RECORDS: bool = false;

    /// Every cluster made, in slot order, once the cut is final.
    fn finished(&mut self, _made: &mut dyn Iterator<Item = Made>) {}
}

/// Knows nothing of visibility and records nothing.
pub struct TraceAll;

impl CutObserver for TraceAll {
    #[inline(always)]
    fn known(&mut self, _: u32, _: Option<u32>, _: usize, _: u32) -> Known {
        Known::Unknown
    }
}

/// A cluster of the cut.
#[derive(Clone, Copy, Debug)]
struct Cluster {
    /// M * G of its representative (unshadowed): shared with the child that keeps it.
    rep_mg: Vec3,
    /// `rep_mg` times the cluster's intensity: its estimate if the representative is visible.
    estimate: Vec3,
    /// The luminance of M * G that clamping took from the representative.
    rep_clamped: f32,
    /// `rep_clamped` times the luminance of the cluster's intensity: the estimate of what
    /// clamping took from the cluster, if the representative is visible.
    clamped: f32,
    /// The representative's shadow ray (an index into the cut's rays), or [`NO_RAY`].
    ray: u32,
    /// Which tree, in [`LightKind`] order.
    tree: u8,
    /// The node.
    node: u32,
    /// Its children ([`LEAF`](super::LEAF) for a light).
    children: [u32; 2],
    /// Where their records are ([`PackedNode::pair`]).
    pair: u32,
    /// The slot of the cluster it refines, [`NO_PARENT`] for a root.
    parent: u32,
}

/// [`Cluster::parent`] of a tree's root.
const NO_PARENT: u32 = u32::MAX;

/// A cut's working memory, kept per thread between shading points so that the steady state
/// allocates nothing.
#[derive(Default)]
struct Scratch {
    /// Refinable clusters by [`heap_key`]: their bound, then the order they were made in.
    heap: BinaryHeap<u64>,
    /// Every cluster made, refined or not; heap keys and `settled` index it.
    clusters: Vec<Cluster>,
    /// Clusters that are final: leaves (exact) and clusters of bound zero.
    settled: Vec<u32>,
    /// The representatives' shadow rays.
    rays: PendingRays,
    /// The clusters left out for passing through no portal, for an observer that records.
    outside: Vec<Made>,
}

impl Scratch {
    /// The cluster's estimate: 0 when its representative is known to be blocked, and for a
    /// pending shadow ray the estimate as if it were visible (an upper estimate).
    fn value(&self, c: &Cluster) -> Vec3 {
        self.rays.value(c.ray, c.estimate)
    }

    /// Makes the cluster of `node` (tree `t`, its packed record `n` and bound `bound`),
    /// refining the cluster in slot `parent` ([`NO_PARENT`] for a root), with the
    /// representative of its parent when it keeps it (`shared`), else the representative of
    /// set `set` that `term` evaluates, asking `observer` what is known of it; adds its
    /// estimate to `total`. Inlined: it runs twice per refinement, and a call passes a
    /// dozen arguments.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn visit<O: CutObserver>(
        &mut self,
        trees: &PackedTrees,
        observer: &mut O,
        term: &mut impl FnMut(LightKind, u32) -> Option<Term>,
        set: usize,
        (t, node, n): (usize, u32, &PackedNode),
        bound: f32,
        shared: Option<(Vec3, f32, u32)>,
        parent: u32,
        total: &mut Vec3,
    ) {
        let tree = trees.tree(t);
        let slot = self.clusters.len() as u32;
        let known = observer.known(slot, (parent != NO_PARENT).then_some(parent), t, node);
        let (rep_mg, rep_clamped, ray) = match shared {
            _ if known == Known::Blocked => (Vec3::ZERO, 0.0, NO_RAY),
            // Known visible, its parent's ray not yet traced: that ray is left to no one,
            // and not traced.
            Some((mg, clamped, ray)) if known == Known::Visible && self.rays.pending(ray) => {
                (mg, clamped, KNOWN_VISIBLE)
            }
            Some(shared) => {
                self.rays.hand_over(shared.2, slot);
                shared
            }
            None => match term(tree.kind(), tree.tree.representative(node, set)) {
                // What the point itself knows outweighs what its neighbours say.
                Some((mg, clamped, None)) => (mg, clamped, KNOWN_BLOCKED),
                Some((mg, clamped, Some(r))) => match known {
                    Known::Visible => (mg, clamped, KNOWN_VISIBLE),
                    _ => (mg, clamped, self.rays.push(r, slot)),
                },
                None => (Vec3::ZERO, 0.0, NO_RAY),
            },
        };
        let c = Cluster {
            rep_mg,
            estimate: rep_mg * Vec3::from(n.intensity),
            rep_clamped,
            clamped: if rep_clamped == 0.0 {
                0.0
            } else {
                rep_clamped * luminance(n.intensity.into())
            },
            ray,
            tree: t as u8,
            node,
            children: n.children,
            pair: n.pair,
            parent,
        };
        *total += self.value(&c);
        self.clusters.push(c);
        if bound > 0.0 && known != Known::Blocked {
            self.heap.push(heap_key(bound, slot));
        } else {
            self.settled.push(slot);
        }
    }

    /// The sum of the cut's estimates (settled, then the heap in its array order: the same
    /// order for the same refinements, so the same bits), summed afresh.
    fn total(&self) -> Vec3 {
        let mut total = Vec3::ZERO;
        for &i in &self.settled {
            total += self.value(&self.clusters[i as usize]);
        }
        for &k in self.heap.iter() {
            total += self.value(&self.clusters[heap_slot(k) as usize]);
        }
        total
    }
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

/// Selects a cut through `trees` for the shading point `receiver` and returns its estimate
/// of the reflected radiance, using the trees' representative set `set` (Walter et al. 2005,
/// section 4.3). `term(kind, light)` gives a representative's M * G and shadow ray, `None`
/// where M * G is exactly zero; `trace(rays, blocked)` traces a batch of those shadow rays.
///
/// The shadow rays go to `trace` in batches, and the cut is the one the sequential algorithm
/// makes: clusters are refined in the order of their bounds (which do not depend on
/// visibility) while the largest bound exceeds the threshold times an upper estimate of the
/// total that counts every untraced representative as visible. The stop that upper estimate
/// allows comes no later than the true stop; the pending rays are then traced, the total
/// made exact, and refinement goes on if the exact total asks for more. Every stop is at or
/// before the sequential algorithm's, and the last is the first where the exact total
/// agrees: the same refinements, with their shadow rays in a few large batches (all of them
/// in one where nothing is blocked). Which batches the rays form depends on the cut only,
/// so that any packet width gives the same bits.
pub fn select_cut(
    trees: &PackedTrees,
    receiver: &PointReceiver,
    settings: CutSettings,
    set: usize,
    term: impl FnMut(LightKind, u32) -> Option<Term>,
    trace: impl FnMut(&[ShadowRay], &mut [bool]),
) -> (Vec3, CutStats) {
    select_cut_observed(trees, receiver, settings, set, term, trace, &mut TraceAll)
}

/// [`select_cut`], asking `observer` what is known of each cluster's visibility as it is
/// made and telling it what became of them.
///
/// A cluster known visible counts its estimate without a shadow ray; one known blocked
/// counts nothing and is not refined. A child that keeps its parent's representative
/// keeps its shadow ray too (the answer for that light, once traced) unless it is known
/// blocked, or known visible while the ray is pending. With nothing known, this is
/// [`select_cut`], bit for bit.
pub fn select_cut_observed<O: CutObserver>(
    trees: &PackedTrees,
    receiver: &PointReceiver,
    settings: CutSettings,
    set: usize,
    mut term: impl FnMut(LightKind, u32) -> Option<Term>,
    mut trace: impl FnMut(&[ShadowRay], &mut [bool]),
    observer: &mut O,
) -> (Vec3, CutStats) {
    let mut stats = CutStats::default();
    SCRATCH.with_borrow_mut(|s| {
        s.heap.clear();
        s.clusters.clear();
        s.settled.clear();
        s.rays.clear();
        s.outside.clear();
        // Each tree's bit of the set in `PackedTree::keeps_first`.
        let bits = trees
            .by_kind
            .each_ref()
            .map(|t| t.as_ref().map_or(0, |t| t.set_bit(set)));
        let mut total = Vec3::ZERO;
        // Notes the node of bound zero (tree `t`, its packed record `n`) that `parent`
        // ([`NO_PARENT`] for a root) would have made, if it is zero for passing through
        // no portal: all its lights are known blocked, which a record must say.
        let left_out = |s: &mut Scratch, t: usize, node: u32, n: &PackedNode, parent: u32| {
            let kind = trees.tree(t).kind();
            if receiver.outside_portals(kind, n) {
                s.outside.push(Made {
                    tree: t as u8,
                    node,
                    parent: (parent != NO_PARENT).then_some(parent),
                    fate: Fate::Outside,
                });
            }
        };
        // The bound of a node given its bound `b` as a cluster (0 for a light, which is
        // exact); `None` when the cluster cannot contribute, so that it takes no place in the
        // cut and no shadow ray.
        let settle = |n: &PackedNode, b: f32, stats: &mut CutStats| {
            stats.nodes_visited += 1;
            if n.is_leaf() {
                stats.size += 1;
                return Some(0.0);
            }
            (b > 0.0).then(|| {
                stats.size += 1;
                b
            })
        };
        for (t, tree) in trees.by_kind.iter().enumerate() {
            if let Some(tree) = tree {
                let b = receiver.bound(tree.kind(), &tree.root);
                match settle(&tree.root, b, &mut stats) {
                    Some(bound) => s.visit(
                        trees,
                        observer,
                        &mut term,
                        set,
                        (t, tree.root_id, &tree.root),
                        bound,
                        None,
                        NO_PARENT,
                        &mut total,
                    ),
                    None if O::RECORDS => {
                        left_out(s, t, tree.root_id, &tree.root, NO_PARENT);
                    }
                    None => {}
                }
            }
        }
        loop {
            while let Some(&top) = s.heap.peek() {
                if heap_bound(top) <= settings.threshold * luminance(total)
                    || stats.size >= settings.max_cut
                {
                    break;
                }
                s.heap.pop();
                stats.size -= 1;
                let parent = s.clusters[heap_slot(top) as usize];
                total -= s.value(&parent);
                s.rays.release(parent.ray);
                let t = parent.tree as usize;
                let tree = trees.tree(t);
                let pair = tree.pair(parent.pair);
                let b = if pair[0].is_leaf() && pair[1].is_leaf() {
                    [0.0; 2]
                } else {
                    receiver.bound_pair(tree.kind(), pair)
                };
                let bounds = [
                    settle(&pair[0], b[0], &mut stats),
                    settle(&pair[1], b[1], &mut stats),
                ];
                // The child that keeps the parent's representative keeps its M * G and ray.
                let first = tree.keeps_first(parent.pair, bits[t]);
                let keeps = [first, !first];
                for k in 0..2 {
                    let (child, n) = (parent.children[k], &pair[k]);
                    let Some(bound) = bounds[k] else {
                        if O::RECORDS {
                            left_out(s, t, child, n, heap_slot(top));
                        }
                        continue;
                    };
                    let shared =
                        keeps[k].then_some((parent.rep_mg, parent.rep_clamped, parent.ray));
                    s.visit(
                        trees,
                        observer,
                        &mut term,
                        set,
                        (t, child, n),
                        bound,
                        shared,
                        heap_slot(top),
                        &mut total,
                    );
                }
            }
            // The estimates the blocked rays decide were counted as visible: take them out.
            let (clusters, rays) = (&s.clusters, &mut s.rays);
            if !rays.trace(&mut trace, |owner| {
                total -= clusters[owner as usize].estimate
            }) {
                // Every estimate exact: the stop is final.
                break;
            }
            stats.batches += 1;
        }
        stats.at_max_cut = s
            .heap
            .peek()
            .is_some_and(|&top| heap_bound(top) > settings.threshold * luminance(total));
        // Summed afresh: `total` has had estimates added and taken away.
        let radiance = s.total();
        for slot in s
            .settled
            .iter()
            .copied()
            .chain(s.heap.iter().map(|&k| heap_slot(k)))
        {
            let c = &s.clusters[slot as usize];
            if c.clamped != 0.0 && s.rays.visible(c.ray) {
                stats.clamped += c.clamped;
            }
        }
        if O::RECORDS {
            let mut in_cut = vec![false; s.clusters.len()];
            for slot in s
                .settled
                .iter()
                .copied()
                .chain(s.heap.iter().map(|&k| heap_slot(k)))
            {
                in_cut[slot as usize] = true;
            }
            let rays = &s.rays;
            let made = s.clusters.iter().zip(in_cut).map(|(c, in_cut)| Made {
                tree: c.tree,
                node: c.node,
                parent: (c.parent != NO_PARENT).then_some(c.parent),
                fate: match () {
                    _ if !in_cut => Fate::Refined,
                    _ if c.ray == NO_RAY => Fate::Untested,
                    _ if rays.visible(c.ray) => Fate::Visible,
                    _ => Fate::Blocked,
                },
            });
            observer.finished(&mut made.chain(s.outside.iter().copied()));
        }
        (radiance, stats)
    })
}
