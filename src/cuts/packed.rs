//! The light trees in the form the cut at one shading point consumes: per node, everything
//! of its bound that does not depend on the receiver (the frame and trigonometry of its
//! normal cone, its box's centre and half-extent, the half-extent rotated into the cone's
//! frame), next to its intensity and children, so that a node's bound reads one record.

use glam::Vec3A;
use rayon::prelude::*;

use super::bounds::ConeFrame;
use crate::lighttree::{LightKind, LightTree, LightTrees, Node};
use crate::math::Aabb;

/// `children` of a leaf.
pub const LEAF: [u32; 2] = [u32::MAX; 2];

/// One node of a [`PackedTree`].
#[derive(Clone, Copy, Debug)]
pub struct PackedNode {
    /// Positions (omni, oriented) or travel directions (directional) of its lights: the
    /// smallest corner.
    pub min: Vec3A,
    /// The largest corner.
    pub max: Vec3A,
    /// The box's centre.
    pub centre: Vec3A,
    /// The box's half-extent.
    pub half: Vec3A,
    /// Total intensity, per channel.
    pub intensity: Vec3A,
    /// Normals of its lights (oriented only).
    pub cone: ConeFrame,
    /// `half` in the frame of `cone`.
    pub cone_half: Vec3A,
    /// The smallest squared clamp distance of its lights (oriented only).
    pub clamp_distance_squared: f32,
    /// Children (tree indices), or [`LEAF`].
    pub children: [u32; 2],
    /// Where the children's records are in [`PackedTree::pair`] (`u32::MAX` for a leaf).
    pub pair: u32,
}

impl PackedNode {
    /// The packed form of `n`.
    pub fn new(n: &Node) -> PackedNode {
        let cone = ConeFrame::new(n.cone);
        let half = Vec3A::from((n.bbox.max - n.bbox.min) * 0.5);
        PackedNode {
            min: n.bbox.min.into(),
            max: n.bbox.max.into(),
            centre: n.bbox.centre().into(),
            half,
            intensity: n.intensity.into(),
            cone,
            cone_half: cone.rotate_half(half),
            clamp_distance_squared: n.clamp_distance_squared,
            children: n.children.unwrap_or(LEAF),
            pair: u32::MAX,
        }
    }

    /// The box of positions or travel directions.
    pub fn bbox(&self) -> Aabb {
        Aabb {
            min: self.min.into(),
            max: self.max.into(),
        }
    }

    /// Whether `p` is in or on the box.
    pub fn contains(&self, p: Vec3A) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }

    /// Squared distance from `p` to the box (0 in or on it).
    pub fn distance_squared(&self, p: Vec3A) -> f32 {
        (self.min - p)
            .max(p - self.max)
            .max(Vec3A::ZERO)
            .length_squared()
    }

    /// Whether the node is a light.
    pub fn is_leaf(&self) -> bool {
        self.children == LEAF
    }
}

/// A light tree packed for the cut: the two children of every cluster side by side, so that
/// refining a cluster reads one contiguous record of both (the tree's own order scatters
/// siblings over the whole arena), the pairs in depth-first order, so that the clusters a
/// region of the image refines (one subtree) lie together in memory; and the tree itself,
/// for its representatives.
#[derive(Clone, Debug)]
pub struct PackedTree<'a> {
    /// The tree.
    pub tree: &'a LightTree,
    /// The root's index in the tree.
    pub root_id: u32,
    /// The root.
    pub root: PackedNode,
    /// The children of every cluster, in depth-first order.
    pairs: Vec<[PackedNode; 2]>,
    /// Per cluster, in the order of `pairs`: bit s set where its representative in set s is
    /// its first child's (else it is its second's), so that a refinement knows which child
    /// keeps its representative without looking up three representatives.
    firsts: Vec<u64>,
}

impl<'a> PackedTree<'a> {
    /// Packs `tree` for receivers at shutter times in `times` (fractions of the shutter):
    /// each node's box around where its lights are over those times
    /// ([`LightTree::bbox_over`]; the node's own box where nothing moves).
    pub fn new(tree: &'a LightTree, times: [f32; 2]) -> PackedTree<'a> {
        let root_id = tree.root();
        // Depth-first (pre-order) slots of the clusters: a cluster's first child's subtree
        // follows it, then its second's.
        let mut slot = vec![u32::MAX; tree.nodes.len()];
        let mut order = Vec::new();
        let mut stack = vec![root_id];
        while let Some(c) = stack.pop() {
            if let Some([a, b]) = tree.nodes[c as usize].children {
                slot[c as usize] = order.len() as u32;
                order.push(c);
                stack.push(b);
                stack.push(a);
            }
        }
        let pack = |i: u32| {
            let node = Node {
                bbox: tree.bbox_over(i, times),
                ..tree.nodes[i as usize]
            };
            PackedNode {
                pair: slot[i as usize],
                ..PackedNode::new(&node)
            }
        };
        let sets = tree.sets();
        // In parallel: packing Grand Central's 286,930 nodes (55 MB, most of it the page
        // faults of fresh memory) is a fixed cost of every tile of a render.
        let (pairs, firsts) = order
            .par_iter()
            .map(|&c| {
                let [a, b] = tree.nodes[c as usize]
                    .children
                    .expect("clusters have children");
                let firsts = (0..sets).fold(0u64, |bits, s| {
                    let first = tree.representative(c, s) == tree.representative(a, s);
                    bits | (first as u64) << s
                });
                ([pack(a), pack(b)], firsts)
            })
            .unzip();
        PackedTree {
            tree,
            root_id,
            root: pack(root_id),
            pairs,
            firsts,
        }
    }

    /// The bit of representative set `set` (taken modulo the number of sets, as
    /// [`LightTree::representative`] takes it) for [`keeps_first`](Self::keeps_first).
    pub fn set_bit(&self, set: usize) -> u32 {
        (set % self.tree.sets()) as u32
    }

    /// Whether the cluster whose children's records are at `pair` has the representative of
    /// its first child in the set of bit `bit` ([`set_bit`](Self::set_bit)); else that of
    /// its second. (The children split its lights, so exactly one of them keeps it.)
    pub fn keeps_first(&self, pair: u32, bit: u32) -> bool {
        self.firsts[pair as usize] >> bit & 1 == 1
    }

    /// The type of the tree's lights.
    pub fn kind(&self) -> LightKind {
        self.tree.kind
    }

    /// The two children of a cluster whose record has `pair` (see [`PackedNode::pair`]), in
    /// the order of its `children`.
    pub fn pair(&self, pair: u32) -> &[PackedNode; 2] {
        &self.pairs[pair as usize]
    }
}

/// The packed trees of a scene, indexed by [`LightKind`]; a type without lights has none.
#[derive(Clone, Debug)]
pub struct PackedTrees<'a> {
    /// Omni, oriented and directional, in [`LightKind`] order.
    pub by_kind: [Option<PackedTree<'a>>; 3],
}

impl<'a> PackedTrees<'a> {
    /// Packs every tree of `trees` for receivers at any time.
    pub fn new(trees: &'a LightTrees) -> PackedTrees<'a> {
        Self::over(trees, [0.0, 1.0])
    }

    /// Packs every tree of `trees` for receivers at shutter times in `times`
    /// ([`PackedTree::new`]).
    pub fn over(trees: &'a LightTrees, times: [f32; 2]) -> PackedTrees<'a> {
        let pack = |t: &'a Option<LightTree>| t.as_ref().map(|t| PackedTree::new(t, times));
        PackedTrees {
            by_kind: [
                pack(&trees.omni),
                pack(&trees.oriented),
                pack(&trees.directional),
            ],
        }
    }

    /// The tree at `t` in [`LightKind`] order, which a cut's nodes come from: a cut makes
    /// nodes only of the trees that exist.
    pub fn tree(&self, t: usize) -> &PackedTree<'a> {
        self.by_kind[t]
            .as_ref()
            .expect("a cut's nodes come from existing trees")
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;
    use crate::lights::{LightSet, OmniLight};
    use crate::sampling::{Rng, Stream};

    #[test]
    fn keeps_first_names_the_child_with_the_clusters_representative_in_every_set() {
        let mut rng = Rng::new(5, Stream::Camera, &[]);
        let mut v = || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
        let mut lights = LightSet::default();
        for _ in 0..300 {
            lights.omni.push(OmniLight {
                position: v() * 10.0,
                intensity: v() * 1e3,
            });
        }
        let trees = LightTrees::build(&lights, 1, 5);
        let tree = trees.omni.as_ref().expect("an omni tree");
        let packed = PackedTree::new(tree, [0.0, 1.0]);
        let (mut clusters, mut firsts) = (0, 0);
        let mut stack = vec![(packed.root_id, packed.root)];
        while let Some((node, record)) = stack.pop() {
            let Some([a, b]) = tree.nodes[node as usize].children else {
                continue;
            };
            clusters += 1;
            // Sets past the fifth are taken modulo 5, as the representatives take them.
            for set in 0..12 {
                let rep = tree.representative(node, set);
                let first = packed.keeps_first(record.pair, packed.set_bit(set));
                let keeper = if first { a } else { b };
                assert_eq!(
                    rep,
                    tree.representative(keeper, set),
                    "node {node}, set {set}"
                );
                firsts += first as usize;
            }
            let pair = packed.pair(record.pair);
            stack.extend([(a, pair[0]), (b, pair[1])]);
        }
        assert_eq!(clusters, 299);
        // Both children keep it in some sets: the bits are not all one way.
        assert!(
            firsts > 0 && firsts < clusters * 12,
            "{firsts} of {}",
            clusters * 12
        );
    }
}
