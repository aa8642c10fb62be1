//! The light trees in the form the cut at one shading point consumes: per node, everything
//! of its bound that does not depend on the receiver (the frame and trigonometry of its
//! normal cone, its box's centre and half-extent, the half-extent rotated into the cone's
//! frame), next to its intensity and children, so that a node's bound reads one record.

use glam::Vec3A;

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
    /// Children, or [`LEAF`].
    pub children: [u32; 2],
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
/// siblings over the whole arena), and the tree itself for its representatives.
#[derive(Clone, Debug)]
pub struct PackedTree<'a> {
    /// The tree.
    pub tree: &'a LightTree,
    /// The root's index in the tree.
    pub root_id: u32,
    /// The root.
    pub root: PackedNode,
    /// The children of cluster `c` (tree index, at least `leaves`) at `pairs[c - leaves]`.
    pairs: Vec<[PackedNode; 2]>,
    /// The tree's leaves (lights): node i < leaves is light i.
    leaves: u32,
}

impl<'a> PackedTree<'a> {
    /// Packs `tree`.
    pub fn new(tree: &'a LightTree) -> PackedTree<'a> {
        let leaves = tree.nodes.iter().filter(|n| n.children.is_none()).count() as u32;
        let pairs = tree.nodes[leaves as usize..]
            .iter()
            .map(|n| {
                let [a, b] = n.children.expect("clusters follow the leaves");
                [
                    PackedNode::new(&tree.nodes[a as usize]),
                    PackedNode::new(&tree.nodes[b as usize]),
                ]
            })
            .collect();
        PackedTree {
            tree,
            root_id: tree.root(),
            root: PackedNode::new(&tree.nodes[tree.root() as usize]),
            pairs,
            leaves,
        }
    }

    /// The type of the tree's lights.
    pub fn kind(&self) -> LightKind {
        self.tree.kind
    }

    /// The two children of cluster `cluster` (a tree index), in the order of its `children`.
    pub fn children(&self, cluster: u32) -> &[PackedNode; 2] {
        &self.pairs[(cluster - self.leaves) as usize]
    }
}
/// The packed trees of a scene, indexed by [`LightKind`]; a type without lights has none.
#[derive(Clone, Debug)]
pub struct PackedTrees<'a> {
    /// Omni, oriented and directional, in [`LightKind`] order.
    pub by_kind: [Option<PackedTree<'a>>; 3],
}

impl<'a> PackedTrees<'a> {
    /// Packs every tree of `trees`.
    pub fn new(trees: &'a LightTrees) -> PackedTrees<'a> {
        let pack = |t: &'a Option<LightTree>| t.as_ref().map(PackedTree::new);
        PackedTrees {
            by_kind: [
                pack(&trees.omni),
                pack(&trees.oriented),
                pack(&trees.directional),
            ],
        }
    }
}
