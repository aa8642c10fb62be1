//! The light trees in the form the cut at one shading point consumes: per node, everything
//! of its bound that does not depend on the receiver (the frame and trigonometry of its
//! normal cone, its box's centre and half-extent, the half-extent rotated into the cone's
//! frame), next to its intensity and children, so that a node's bound reads one record.

use glam::Vec3;

use super::bounds::ConeFrame;
use crate::lighttree::{LightKind, LightTree, LightTrees, Node};
use crate::math::Aabb;

/// `children` of a leaf.
pub const LEAF: [u32; 2] = [u32::MAX; 2];

/// One node of a [`PackedTree`].
#[derive(Clone, Copy, Debug)]
pub struct PackedNode {
    /// Positions (omni, oriented) or travel directions (directional) of its lights.
    pub bbox: Aabb,
    /// The box's centre.
    pub centre: Vec3,
    /// The box's half-extent.
    pub half: Vec3,
    /// Total intensity, per channel.
    pub intensity: Vec3,
    /// Normals of its lights (oriented only).
    pub cone: ConeFrame,
    /// `half` in the frame of `cone`.
    pub cone_half: Vec3,
    /// The smallest squared clamp distance of its lights (oriented only).
    pub clamp_distance_squared: f32,
    /// Children, or [`LEAF`].
    pub children: [u32; 2],
}

impl PackedNode {
    /// The packed form of `n`.
    pub fn new(n: &Node) -> PackedNode {
        let cone = ConeFrame::new(n.cone);
        let half = (n.bbox.max - n.bbox.min) * 0.5;
        PackedNode {
            bbox: n.bbox,
            centre: n.bbox.centre(),
            half,
            intensity: n.intensity,
            cone,
            cone_half: cone.rotate_half(half),
            clamp_distance_squared: n.clamp_distance_squared,
            children: n.children.unwrap_or(LEAF),
        }
    }

    /// Whether the node is a light.
    pub fn is_leaf(&self) -> bool {
        self.children == LEAF
    }
}

/// A light tree's nodes packed for the cut, with the tree (for its representatives).
#[derive(Clone, Debug)]
pub struct PackedTree<'a> {
    /// The tree.
    pub tree: &'a LightTree,
    /// Its nodes, in the tree's order.
    pub nodes: Vec<PackedNode>,
}

impl<'a> PackedTree<'a> {
    /// Packs `tree`.
    pub fn new(tree: &'a LightTree) -> PackedTree<'a> {
        PackedTree {
            tree,
            nodes: tree.nodes.iter().map(PackedNode::new).collect(),
        }
    }

    /// The type of the tree's lights.
    pub fn kind(&self) -> LightKind {
        self.tree.kind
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
