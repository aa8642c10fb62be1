//! A binary tree over bounded items, built bottom-up: what the light trees and the gather
//! trees of multidimensional lightcuts share. An item type says what the builder sees of it
//! ([`ClusterBounds`]), how two nodes make their parent, and what weight its representative
//! is drawn by; the builder ([`Builder`]) clusters, and [`Representatives`] draws.

use std::ops::Range;

use rayon::prelude::*;

use super::agglomerate::agglomerate;
use super::along_line::along_line;
use super::cluster::{ClusterBounds, Clustering};
use super::locally_ordered::locally_ordered;
use super::representatives::Representatives;
use super::tree::Builder;
use crate::sampling::Rng;

/// A node of a tree over bounded items.
pub trait Clustered: Copy + Send + Sync {
    /// What the builder sees of a leaf: its bounds and (in `intensity`) its weight.
    fn bounds(&self) -> ClusterBounds;
    /// The parent of `a` and `b` (node indices `children`), whose box and cone the builder
    /// has already united in `union`.
    fn parent(a: &Self, b: &Self, union: &ClusterBounds, children: [u32; 2]) -> Self;
    /// The weight a parent draws its representative from this child by (>= 0).
    fn weight(&self) -> f32;
}

/// The nodes of a tree, leaves first (node i < n is leaf i) then the clusters in merge order
/// (the root last), and their representatives.
#[derive(Clone, Debug)]
pub struct Hierarchy<N> {
    /// The nodes.
    pub nodes: Vec<N>,
    /// Independent sets of representative leaves of each node.
    pub representatives: Representatives,
}

impl<N: Clustered> Hierarchy<N> {
    /// Clusters `leaves` (not empty) by `builder` under the size metric with angular weight
    /// `c2`, and draws `sets` sets of representatives, cluster `c` from `rng(c)`.
    pub fn build(
        leaves: Vec<N>,
        c2: f32,
        builder: Builder,
        sets: usize,
        rng: impl Fn(u32) -> Rng + Sync,
    ) -> Hierarchy<N> {
        let n = leaves.len();
        let bounds: Vec<ClusterBounds> = if n < PARALLEL {
            leaves.iter().map(Clustered::bounds).collect()
        } else {
            leaves.par_iter().map(Clustered::bounds).collect()
        };
        let Clustering {
            merges,
            merged: made_bounds,
        } = match builder {
            Builder::LocallyOrdered(radius) => locally_ordered(&bounds, c2, radius),
            Builder::Greedy => agglomerate(&bounds, c2),
            Builder::AlongLine => along_line(&bounds),
        };
        let rounds = rounds(n, &merges);
        let sets = sets.max(1);
        let mut nodes = leaves;
        nodes.reserve(merges.len());
        // Which child each set's representative comes from, drawn where the children are
        // read for their parent (a second pass over them would miss the cache again).
        let mut choices = vec![0u64; merges.len()];
        for round in &rounds {
            // The round's parents from nodes already made: in parallel when it is large.
            let made = nodes.len();
            nodes.resize(n + round.end, nodes[0]);
            let (done, todo) = nodes.split_at_mut(made);
            let make = |(k, ((out, bits), (&[a, b], union))): Job<N>| {
                let (na, nb) = (&done[a as usize], &done[b as usize]);
                *out = N::parent(na, nb, union, [a, b]);
                let cluster = (n + round.start + k) as u32;
                *bits = Representatives::choose(na.weight(), nb.weight(), sets, rng(cluster));
            };
            let (merged, chosen) = (&merges[round.clone()], &mut choices[round.clone()]);
            let unions = &made_bounds[round.clone()];
            if round.len() < PARALLEL {
                todo.iter_mut()
                    .zip(chosen.iter_mut())
                    .zip(merged.iter().zip(unions))
                    .enumerate()
                    .for_each(make);
            } else {
                todo.par_iter_mut()
                    .zip(chosen.par_iter_mut())
                    .zip(merged.par_iter().zip(unions))
                    .enumerate()
                    .for_each(make);
            }
        }
        let representatives = Representatives::from_choices(n, &merges, &rounds, sets, &choices);
        Hierarchy {
            nodes,
            representatives,
        }
    }
}

/// One parent to make: its index in the round, where it and its representatives' choice
/// go, and its children and their union.
type Job<'a, N> = (
    usize,
    ((&'a mut N, &'a mut u64), (&'a [u32; 2], &'a ClusterBounds)),
);

/// Leaves, and merges of a round, below which the work is done on one thread: a pixel's
/// gather tree is small and built on a thread already busy rendering.
pub const PARALLEL: usize = 4096;

/// The merges of a tree over `leaves` leaves (merge k making cluster `leaves + k`) in
/// rounds: consecutive runs, each as long as none of its merges joins a cluster made in the
/// run, so that a round's clusters can be made at once from those before it. For the
/// builders that merge in rounds (locally ordered, along a line) these are their rounds;
/// exact greedy clustering gives short runs.
pub fn rounds(leaves: usize, merges: &[[u32; 2]]) -> Vec<Range<usize>> {
    let mut rounds = Vec::new();
    let mut start = 0;
    for (k, &[a, b]) in merges.iter().enumerate() {
        let first_new = (leaves + start) as u32;
        if a >= first_new || b >= first_new {
            rounds.push(start..k);
            start = k;
        }
    }
    if start < merges.len() {
        rounds.push(start..merges.len());
    }
    rounds
}

#[cfg(test)]
mod tests {
    use super::rounds;

    #[test]
    fn rounds_end_where_a_merge_joins_a_cluster_of_its_own_round() {
        // Leaves 0 to 4; clusters 5, 6, ... in merge order.
        assert_eq!(
            rounds(5, &[[0, 1], [2, 3], [5, 4], [6, 7]]),
            vec![0..2, 2..3, 3..4]
        );
        // A chain (greedy clustering of points on a line): one merge per round.
        assert_eq!(rounds(3, &[[0, 1], [3, 2]]), vec![0..1, 1..2]);
        // Merges of clusters made in earlier rounds only, in any order: one round.
        assert_eq!(rounds(4, &[[3, 0], [1, 2]]), vec![0..2]);
        assert!(rounds(1, &[]).is_empty());
    }
}
