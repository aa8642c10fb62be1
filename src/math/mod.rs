//! Geometric primitives shared by the light trees and the bounds: boxes and cones.

mod aabb;
mod cone;

pub use aabb::Aabb;
pub use cone::{Cone, angle_between};
