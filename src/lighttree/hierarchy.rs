//! A binary tree over bounded items, built bottom-up: what the light trees and the gather
//! trees of multidimensional lightcuts share. An item type says what the builder sees of it
//! ([`ClusterBounds`]), how two nodes make their parent, and what weight its representative
//! is drawn by; the builder ([`Builder`]) clusters, and [`Representatives`] draws.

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
        let bounds: Vec<ClusterBounds> = leaves.iter().map(Clustered::bounds).collect();
        let Clustering { merges, clusters } = match builder {
            Builder::LocallyOrdered(radius) => locally_ordered(&bounds, c2, radius),
            Builder::Greedy => agglomerate(&bounds, c2),
            Builder::AlongLine => along_line(&bounds),
        };
        let n = leaves.len();
        let mut nodes = leaves;
        nodes.reserve(merges.len());
        for (&[a, b], union) in merges.iter().zip(&clusters[n..]) {
            let parent = N::parent(&nodes[a as usize], &nodes[b as usize], union, [a, b]);
            nodes.push(parent);
        }
        let representatives =
            Representatives::draw(n, &merges, sets, |node| nodes[node as usize].weight(), rng);
        Hierarchy {
            nodes,
            representatives,
        }
    }
}
