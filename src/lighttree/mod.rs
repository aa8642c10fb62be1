//! Light trees (Walter et al. 2005, section 4): one binary tree per light type, built bottom-up
//! by agglomerative clustering, each node holding its cluster's total intensity, bounds and
//! representative light. The tree itself ([`Hierarchy`]: builder, nodes, representatives) is
//! generic over bounded items, so that the gather trees of multidimensional lightcuts share it.

mod agglomerate;
mod along_line;
mod cluster;
mod hierarchy;
mod locally_ordered;
mod representatives;
mod sampler;
mod tree;

pub use crate::lights::LightKind;
pub use agglomerate::{agglomerate, agglomerate_exhaustive};
pub use along_line::along_line;
pub use cluster::{ClusterBounds, Clustering};
pub use hierarchy::{Clustered, Hierarchy};
pub use locally_ordered::{RADIUS, locally_ordered};
pub use representatives::Representatives;
pub use sampler::{BvhAt, BvhLightSampler};
pub use tree::{
    ANGULAR_WEIGHT, Builder, LightTree, LightTrees, MAX_REPRESENTATIVE_SETS, Node, TIME_SLOTS,
    TreeSizes,
};
