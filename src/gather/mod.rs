//! Gather points of multidimensional lightcuts (Walter et al. 2006): a pixel's eye-ray hits,
//! clustered into gather trees so that a cut can treat many of them at once.

mod tree;

pub use tree::{GATHER_SETS, GatherForest, GatherNode, GatherTree};
