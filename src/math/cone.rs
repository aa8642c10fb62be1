//! Cones of directions: an axis and a half-angle, bounding a set of unit vectors.

use std::f32::consts::PI;

use glam::Vec3;

/// The unit vectors within `half_angle` radians of `axis`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    /// Unit axis.
    pub axis: Vec3,
    /// Half-angle, radians, in [0, pi].
    pub half_angle: f32,
}

/// Angle between two unit vectors, radians, accurate near 0 and pi (unlike acos of the dot).
pub fn angle_between(a: Vec3, b: Vec3) -> f32 {
    let s = (a - b).length();
    let c = (a + b).length();
    2.0 * s.atan2(c)
}

impl Cone {
    /// The cone holding only `axis` (unit).
    pub fn of(axis: Vec3) -> Cone {
        Cone {
            axis,
            half_angle: 0.0,
        }
    }

    /// The smallest cone holding both (exact for two cones). Symmetric: the arguments are put
    /// in a canonical order first, so that merge(a, b) and merge(b, a) give the same bits.
    pub fn union(self, o: Cone) -> Cone {
        match self.merge(o) {
            Merge::Holds(a) => Cone {
                axis: a.axis,
                half_angle: pad(a.half_angle),
            },
            Merge::Sphere(a) => Cone {
                axis: a.axis,
                half_angle: PI,
            },
            Merge::Spans { a, ortho, half } => {
                // Rotate a's axis toward b's by (half - a.half_angle), in their common plane.
                let turn = half - a.half_angle;
                let axis = (a.axis * turn.cos() + ortho * turn.sin()).normalize();
                Cone {
                    axis,
                    half_angle: pad(half),
                }
            }
        }
    }

    /// `self.union(o).half_angle`, without turning the axis: the tree builders' size metric
    /// needs only the angle.
    pub fn union_half_angle(self, o: Cone) -> f32 {
        match self.merge(o) {
            Merge::Holds(a) => pad(a.half_angle),
            Merge::Sphere(_) => PI,
            Merge::Spans { half, .. } => pad(half),
        }
    }

    /// How two cones combine, the inputs in canonical order (the wider first).
    fn merge(self, o: Cone) -> Merge {
        let key = |c: &Cone| (c.half_angle, c.axis.x, c.axis.y, c.axis.z);
        let (a, b) = if key(&self).partial_cmp(&key(&o)) == Some(std::cmp::Ordering::Less) {
            (o, self)
        } else {
            (self, o)
        };
        let theta = angle_between(a.axis, b.axis);
        if theta + b.half_angle <= a.half_angle {
            return Merge::Holds(a);
        }
        if theta + a.half_angle <= b.half_angle {
            return Merge::Holds(b);
        }
        let half = 0.5 * (a.half_angle + theta + b.half_angle);
        let ortho = (b.axis - a.axis * a.axis.dot(b.axis)).normalize_or_zero();
        if half >= PI || ortho == Vec3::ZERO {
            // Opposite axes (or wider than a sphere): everything.
            return Merge::Sphere(a);
        }
        Merge::Spans { a, ortho, half }
    }

    /// Whether unit vector `v` is in the cone.
    pub fn contains(self, v: Vec3) -> bool {
        angle_between(self.axis, v) <= self.half_angle
    }
}

/// The three ways two cones combine.
enum Merge {
    /// One cone holds the other.
    Holds(Cone),
    /// The union is every direction; the first cone's axis is kept.
    Sphere(Cone),
    /// The union spans both: `half` its half-angle, `ortho` the unit direction from `a`'s
    /// axis toward the other's, in their plane.
    Spans { a: Cone, ortho: Vec3, half: f32 },
}

/// Every union is padded a little: `theta` and the new axis carry float error, and a bound must
/// hold the inputs' boundary directions, not just nearly.
fn pad(h: f32) -> f32 {
    (h * (1.0 + 1e-6) + 1e-6).min(PI)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::{Rng, Stream};

    fn random_unit(rng: &mut Rng) -> Vec3 {
        let z = 2.0 * rng.next_f32() - 1.0;
        let phi = 2.0 * PI * rng.next_f32();
        let r = (1.0 - z * z).max(0.0).sqrt();
        Vec3::new(r * phi.cos(), r * phi.sin(), z)
    }

    #[test]
    fn union_holds_both_cones_and_is_symmetric() {
        let mut rng = Rng::new(1, Stream::Camera, &[99]);
        for _ in 0..10_000 {
            let a = Cone {
                axis: random_unit(&mut rng),
                half_angle: rng.next_f32() * 1.5,
            };
            let b = Cone {
                axis: random_unit(&mut rng),
                half_angle: rng.next_f32() * 1.5,
            };
            let u = a.union(b);
            assert_eq!(u, b.union(a));
            assert_eq!(u.half_angle, a.union_half_angle(b));
            // The cone's boundary directions of both inputs lie inside the union.
            for c in [a, b] {
                let t = c.axis.any_orthonormal_vector();
                for k in 0..8 {
                    let phi = k as f32 * PI / 4.0;
                    let side = t * phi.cos() + c.axis.cross(t) * phi.sin();
                    let v = (c.axis * c.half_angle.cos() + side * c.half_angle.sin()).normalize();
                    assert!(u.contains(v), "{a:?} {b:?} -> {u:?}");
                }
            }
        }
    }
}
