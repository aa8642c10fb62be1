//! Cut selection at one shading point (Walter et al. 2005, section 4.3; notes section 4).

use std::cell::RefCell;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

use glam::Vec3;

use super::bounds::{Receiver, cluster_bound};
use crate::color::luminance;
use crate::lighttree::{LightKind, LightTree, LightTrees};

/// The two knobs of cut selection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CutSettings {
    /// Refine while the largest cluster bound exceeds this fraction of the estimate (0.02:
    /// Weber's law).
    pub threshold: f32,
    /// Stop refining at this many clusters in the cut.
    pub max_cut: u32,
}

impl Default for CutSettings {
    fn default() -> Self {
        CutSettings {
            threshold: 0.02,
            max_cut: 1000,
        }
    }
}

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
}

/// A refinable cluster of the cut.
#[derive(Clone, Copy, Debug)]
struct Entry {
    bound: f32,
    estimate: Vec3,
    /// Visible M * G of the node's representative: shared with the child that keeps it.
    rep_value: Vec3,
    /// The luminance of M * G * V that clamping took from the representative.
    rep_clamped: f32,
    tree: u8,
    node: u32,
}

impl Entry {
    /// The estimate of the luminance clamping took from the cluster.
    fn clamped(&self, tree: &LightTree) -> f32 {
        if self.rep_clamped == 0.0 {
            0.0
        } else {
            self.rep_clamped * luminance(tree.nodes[self.node as usize].intensity)
        }
    }
}

impl PartialEq for Entry {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Entry {
    /// Largest bound first; ties by tree and node, so that the cut never depends on the heap.
    fn cmp(&self, o: &Self) -> Ordering {
        self.bound
            .total_cmp(&o.bound)
            .then(o.tree.cmp(&self.tree))
            .then(o.node.cmp(&self.node))
    }
}

thread_local! {
    /// The heap of each rendering thread, kept between shading points so that the steady
    /// state allocates nothing.
    static HEAP: RefCell<BinaryHeap<Entry>> = const { RefCell::new(BinaryHeap::new()) };
}

/// Selects a cut through `trees` for `receiver` and returns its estimate of the reflected
/// radiance, using the trees' representative set `set`. `visible_term(kind, light)` returns
/// M * G * V of one light (tracing its shadow ray) and the luminance of the M * G * V that VPL
/// clamping took from it; it is called once for each representative the cut needs, never for
/// a cluster whose bound is zero.
pub fn select_cut(
    trees: &LightTrees,
    receiver: &Receiver,
    settings: CutSettings,
    set: usize,
    mut visible_term: impl FnMut(LightKind, u32) -> (Vec3, f32),
) -> (Vec3, CutStats) {
    let by_index = [&trees.omni, &trees.oriented, &trees.directional];
    let mut stats = CutStats::default();
    // Radiance of the clusters that are final: leaves (exact) and zero-bound clusters.
    let mut settled = Vec3::ZERO;
    let mut settled_clamped = 0.0;
    let mut total = Vec3::ZERO;
    HEAP.with_borrow_mut(|heap| {
        heap.clear();
        let mut visit = |tree: &LightTree,
                         t: u8,
                         node: u32,
                         rep_value: Option<(Vec3, f32)>,
                         stats: &mut CutStats|
         -> Option<Entry> {
            stats.nodes_visited += 1;
            let n = &tree.nodes[node as usize];
            let bound = if n.children.is_some() {
                cluster_bound(tree.kind, receiver, n)
            } else {
                0.0
            };
            if n.children.is_some() && bound == 0.0 {
                return None;
            }
            stats.size += 1;
            let (rep_value, rep_clamped) = rep_value
                .unwrap_or_else(|| visible_term(tree.kind, tree.representative(node, set)));
            Some(Entry {
                bound,
                estimate: rep_value * n.intensity,
                rep_value,
                rep_clamped,
                tree: t,
                node,
            })
        };
        for (t, tree) in by_index.iter().enumerate() {
            if let Some(tree) = tree
                && let Some(e) = visit(tree, t as u8, tree.root(), None, &mut stats)
            {
                total += e.estimate;
                if e.bound > 0.0 {
                    heap.push(e)
                } else {
                    settled += e.estimate;
                    settled_clamped += e.clamped(tree);
                }
            }
        }
        while let Some(&top) = heap.peek() {
            if top.bound <= settings.threshold * luminance(total) {
                break;
            }
            if stats.size >= settings.max_cut {
                stats.at_max_cut = true;
                break;
            }
            heap.pop();
            stats.size -= 1;
            total -= top.estimate;
            let tree = by_index[top.tree as usize]
                .as_ref()
                .expect("entries come from existing trees");
            let parent = &tree.nodes[top.node as usize];
            let parent_light = tree.representative(top.node, set);
            for child in parent.children.expect("only clusters are refined") {
                let shares = tree.representative(child, set) == parent_light;
                if let Some(e) = visit(
                    tree,
                    top.tree,
                    child,
                    shares.then_some((top.rep_value, top.rep_clamped)),
                    &mut stats,
                ) {
                    total += e.estimate;
                    if e.bound > 0.0 {
                        heap.push(e)
                    } else {
                        settled += e.estimate;
                        settled_clamped += e.clamped(tree);
                    }
                }
            }
        }
        // Summed afresh: `total` has had estimates added and taken away.
        let mut radiance = settled;
        stats.clamped = settled_clamped;
        for e in heap.iter() {
            radiance += e.estimate;
            stats.clamped += e.clamped(by_index[e.tree as usize].as_ref().expect("entry's tree"));
        }
        (radiance, stats)
    })
}
