//! What the tree builder sees of a light or a cluster: its bounds and its luminous intensity,
//! and the size metric that decides which two clusters merge first.

use crate::math::{Aabb, Cone};

/// What a tree builder makes: the merges, entry k making cluster `n + k` (n the number of
/// leaves) from the two clusters it names, and the bounds of every cluster, the leaves first.
#[derive(Clone, Debug, Default)]
pub struct Clustering {
    /// The two clusters each merge joins.
    pub merges: Vec<[u32; 2]>,
    /// Bounds of the leaves, then of each merge's cluster.
    pub clusters: Vec<ClusterBounds>,
}

impl Clustering {
    /// No merges yet: the leaves alone, with room for every merge of a binary tree over them.
    pub fn of_leaves(leaves: &[ClusterBounds]) -> Clustering {
        let n = leaves.len();
        let mut clusters = Vec::with_capacity((2 * n).saturating_sub(1));
        clusters.extend_from_slice(leaves);
        Clustering {
            merges: Vec::with_capacity(n.saturating_sub(1)),
            clusters,
        }
    }
}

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
    /// cos and sin of beta / 2, from which [`union_size`](Self::union_size) composes the
    /// merged cone's angle by angle-addition formulas instead of trigonometric functions.
    half: (f32, f32),
}

impl ClusterBounds {
    /// The bounds of a cluster with these positions, normals and luminous intensity.
    pub fn new(bbox: Aabb, cone: Cone, intensity: f32) -> ClusterBounds {
        let a = 1.0 - cone.half_angle.cos();
        let (sin, cos) = (0.5 * cone.half_angle).sin_cos();
        ClusterBounds {
            bbox,
            cone,
            intensity,
            angular: a * a,
            half: (cos, sin),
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
    /// `c2` = c^2 ([`ANGULAR_WEIGHT`](super::ANGULAR_WEIGHT) times the squared scene diagonal
    /// for oriented lights, 0 otherwise).
    pub fn size(&self, c2: f32) -> f32 {
        self.intensity * (self.bbox.diagonal_squared() + c2 * self.angular)
    }

    /// `self.union(o).size(c2)` to float rounding, without building the union's cone and
    /// without trigonometric functions: the locally-ordered builder evaluates it about
    /// `RADIUS` times per cluster per round. It leaves out what the union adds for safety: the
    /// 1e-6 padding, and for axes within 1e-3 rad of one line the widening of at most 2e-3 rad
    /// that stands in for their lost plane; a search heuristic needs neither.
    #[inline]
    pub fn union_size(&self, o: &ClusterBounds, c2: f32) -> f32 {
        let angular = if c2 > 0.0 {
            let a = 1.0 - self.union_cos(o);
            c2 * a * a
        } else {
            0.0
        };
        (self.intensity + o.intensity) * (self.bbox.union(o.bbox).diagonal_squared() + angular)
    }

    /// cos of the half-angle of the smallest cone holding both cones (the construction of
    /// [`Cone::union`]): with theta the angle between the axes and a the wider cone, a itself
    /// when theta + beta_b <= beta_a, else (beta_a + theta + beta_b) / 2, at most pi. Each
    /// cone keeps the cos and sin of half its angle, and theta / 2 = atan2(|a - b|, |a + b|)
    /// for unit axes, so the sum is composed by angle addition.
    #[inline]
    fn union_cos(&self, o: &ClusterBounds) -> f32 {
        let (a, b) = if self.cone.half_angle >= o.cone.half_angle {
            (self, o)
        } else {
            (o, self)
        };
        let (ca, sa) = a.half;
        let (cb, sb) = b.half;
        if a.cone.axis == b.cone.axis {
            // The same axis (lights on one flat surface): the wider cone holds the other.
            return 1.0 - 2.0 * sa * sa;
        }
        let s = (a.cone.axis - b.cone.axis).length();
        let c = (a.cone.axis + b.cone.axis).length();
        let norm = (s * s + c * c).sqrt();
        if norm == 0.0 {
            // Zero axes: only a cone of every direction is sure to hold them.
            return -1.0;
        }
        // y = theta / 2, in [0, pi / 2].
        let (cy, sy) = (c / norm, s / norm);
        // a holds b when y <= (beta_a - beta_b) / 2, both in [0, pi / 2], where cos falls.
        if cy >= ca * cb + sa * sb {
            // cos beta_a = 1 - 2 sin^2(beta_a / 2).
            return 1.0 - 2.0 * sa * sa;
        }
        // u = (beta_a + beta_b) / 2 in [0, pi], then the half-angle u + y in [0, 3 pi / 2].
        let (cu, su) = (ca * cb - sa * sb, sa * cb + ca * sb);
        let (cos, sin) = (cu * cy - su * sy, su * cy + cu * sy);
        if sin < 0.0 || (sin == 0.0 && cos < 0.0) {
            // At least pi: every direction.
            -1.0
        } else {
            cos
        }
    }

    /// A lower bound of `self.union(o).size(c2)` that needs no cone union: the merged cone is
    /// at least as wide as either.
    pub fn union_size_lower_bound(&self, o: &ClusterBounds, c2: f32) -> f32 {
        (self.intensity + o.intensity)
            * (self.bbox.union(o.bbox).diagonal_squared() + c2 * self.angular.max(o.angular))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::{Rng, Stream};
    use glam::Vec3;

    #[test]
    fn union_size_agrees_with_the_size_of_the_union() {
        let mut rng = Rng::new(4, Stream::Camera, &[0x55]);
        let mut f = || rng.next_f32();
        let cluster = |f: &mut dyn FnMut() -> f32| {
            let p = Vec3::new(f(), f(), f()) * 10.0;
            let axis = Vec3::new(f() - 0.5, f() - 0.5, f() - 0.5).normalize();
            // Point lights (zero angle), narrow, wide and whole-sphere cones.
            let half_angle = match (f() * 4.0) as u32 {
                0 => 0.0,
                1 => 0.2 * f(),
                2 => std::f32::consts::PI * f(),
                _ => std::f32::consts::PI,
            };
            let bbox = Aabb::point(p).union(Aabb::point(p + Vec3::new(f(), f(), f())));
            ClusterBounds::new(bbox, Cone { axis, half_angle }, 0.1 + f())
        };
        let c2 = 300.0;
        for _ in 0..100_000 {
            let (a, b) = (cluster(&mut f), cluster(&mut f));
            let exact = a.union(&b).size(c2);
            let fast = a.union_size(&b, c2);
            assert_eq!(fast, b.union_size(&a, c2), "symmetric");
            // The union pads its angle by 1e-6 (relative and absolute) and computes it with
            // trigonometric functions: the two differ by rounding (1e-5 at most, measured, over
            // these cases).
            assert!(
                (fast - exact).abs() <= 5e-5 * exact,
                "{a:?} {b:?}: {fast} against {exact}"
            );
            assert_eq!(a.union_size(&b, 0.0), a.union(&b).size(0.0));
        }
    }
}
