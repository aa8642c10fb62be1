//! What the tree builder sees of a light or a cluster: its bounds and its luminous intensity,
//! and the size metric that decides which two clusters merge first.

use crate::math::{Aabb, Cone};

/// The bounds of a cluster.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClusterBounds {
    /// Positions (omni, oriented) or travel directions (directional).
    pub bbox: Aabb,
    /// Normals (oriented lights); a zero-angle cone for other types.
    pub cone: Cone,
    /// Luminance of the total intensity; never negative.
    pub intensity: f32,
    /// (1 - cos beta)^2 of the cone, kept so that the metric needs no trigonometry.
    angular: f32,
}

impl ClusterBounds {
    /// The bounds of a cluster with these positions, normals and luminous intensity.
    pub fn new(bbox: Aabb, cone: Cone, intensity: f32) -> ClusterBounds {
        let a = 1.0 - cone.half_angle.cos();
        ClusterBounds {
            bbox,
            cone,
            intensity,
            angular: a * a,
        }
    }

    /// The bounds of the union of two clusters.
    pub fn union(&self, o: &ClusterBounds) -> ClusterBounds {
        ClusterBounds::new(
            self.bbox.union(o.bbox),
            self.cone.union(o.cone),
            self.intensity + o.intensity,
        )
    }

    /// The size metric of Walter et al. 2005, section 4.1:
    /// I * (alpha^2 + c^2 (1 - cos beta)^2), alpha the box diagonal, beta the cone half-angle,
    /// `c2` = c^2 (the squared scene diagonal for oriented lights, 0 otherwise).
    pub fn size(&self, c2: f32) -> f32 {
        self.intensity * (self.bbox.diagonal_squared() + c2 * self.angular)
    }

    /// `self.union(o).size(c2)`, without building the union's cone: its half-angle is all the
    /// metric needs, and with `c2` = 0 not even that.
    pub fn union_size(&self, o: &ClusterBounds, c2: f32) -> f32 {
        let angular = if c2 > 0.0 {
            let a = 1.0 - self.cone.union_half_angle(o.cone).cos();
            c2 * a * a
        } else {
            0.0
        };
        (self.intensity + o.intensity) * (self.bbox.union(o.bbox).diagonal_squared() + angular)
    }

    /// A lower bound of `self.union(o).size(c2)` that needs no cone union: the merged cone is
    /// at least as wide as either.
    pub fn union_size_lower_bound(&self, o: &ClusterBounds, c2: f32) -> f32 {
        (self.intensity + o.intensity)
            * (self.bbox.union(o.bbox).diagonal_squared() + c2 * self.angular.max(o.angular))
    }
}
