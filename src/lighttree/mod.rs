//! Light trees (Walter et al. 2005, section 4): one binary tree per light type, built bottom-up
//! by agglomerative clustering, each node holding its cluster's total intensity, bounds and
//! representative light.

mod agglomerate;
mod cluster;
mod locally_ordered;
mod representatives;
mod tree;

pub use crate::lights::LightKind;
pub use agglomerate::{agglomerate, agglomerate_exhaustive};
pub use cluster::{ClusterBounds, Clustering};
pub use locally_ordered::{RADIUS, locally_ordered};
pub use representatives::Representatives;
pub use tree::{
    ANGULAR_WEIGHT, Builder, LightTree, LightTrees, MAX_REPRESENTATIVE_SETS, Node, TreeSizes,
};
