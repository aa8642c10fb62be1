//! Lightcuts proper: conservative error bounds of a light cluster at a receiver, and the
//! cut selection that refines the light trees until every cluster's bound is below a fraction
//! of the estimate (Walter et al. 2005, sections 4.2 and 4.3), and the cut through a pixel's
//! product graph of gather points and lights (multidimensional lightcuts, Walter et al. 2006).

mod bounds;
mod cut;
mod gather_receiver;
mod packed;
mod pending;
mod point;
mod portal_cones;
mod product;
mod reconstruction;

/// The cut's settings live with the other settings of a render, which the scene file holds.
pub use crate::scene::CutSettings;
pub use bounds::{
    ConeFrame, Receiver, cluster_bound, cos_bound, geometric_bound, material_bound, unit_box,
};
pub use cut::{
    CutObserver, CutStats, Fate, Known, Made, Term, TraceAll, select_cut, select_cut_observed,
};
pub use packed::{LEAF, PackedNode, PackedTree, PackedTrees};
pub use point::PointReceiver;
pub use portal_cones::PortalCones;
pub use product::select_product_cut;
pub use reconstruction::{MAX_NEIGHBOURS, NeighbourScratch, Neighbours, SampleCut, SampleRecorder};
