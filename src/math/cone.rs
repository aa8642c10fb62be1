//! Cones of directions: an axis and a half-angle, bounding a set of unit vectors.

use std::f32::consts::{FRAC_PI_2, PI};

use glam::Vec3;

/// Below this sine of the angle between two axes, the plane through them is lost in rounding
/// (the direction between them carries a relative error of 1e-7 / sin theta) and `union`
/// treats them as on one line.
const NEAR_LINE: f32 = 1e-3;

/// The unit vectors within `half_angle` radians of `axis`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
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
        let key = |c: &Cone| (c.half_angle, c.axis.x, c.axis.y, c.axis.z);
        let (a, b) = if key(&self).partial_cmp(&key(&o)) == Some(std::cmp::Ordering::Less) {
            (o, self)
        } else {
            (self, o)
        };
        let theta = angle_between(a.axis, b.axis);
        // Every result is padded a little: `theta` and the new axis carry float error, and a
        // bound must hold the inputs' boundary directions, not just nearly.
        let pad = |h: f32| (h * (1.0 + 1e-6) + 1e-6).min(PI);
        if theta + b.half_angle <= a.half_angle {
            return Cone {
                axis: a.axis,
                half_angle: pad(a.half_angle),
            };
        }
        if theta + a.half_angle <= b.half_angle {
            return Cone {
                axis: b.axis,
                half_angle: pad(b.half_angle),
            };
        }
        let half = 0.5 * (a.half_angle + theta + b.half_angle);
        if half >= PI {
            // Wider than a sphere: everything.
            return Cone {
                axis: a.axis,
                half_angle: PI,
            };
        }
        // The direction from a's axis toward b's in their plane; its length is sin theta, to
        // rounding (about 1e-7 per component).
        let along = b.axis - a.axis * a.axis.dot(b.axis);
        let sin_theta = along.length();
        let (ortho, widen) = if sin_theta >= NEAR_LINE {
            (along / sin_theta, 0.0)
        } else if theta < FRAC_PI_2 {
            // Nearly the same axis, the plane between them lost in rounding: a's axis with
            // theta + beta_b holds both (more than beta_a, or a would hold b), at most
            // theta / 2 wider than the smallest cone.
            return Cone {
                axis: a.axis,
                half_angle: pad(theta + b.half_angle),
            };
        } else {
            // Nearly opposite axes: turn in any plane through a's axis. Against the plane
            // through b's, the turned axis is at most 2 (pi - theta) further from b's axis
            // (its angle to b's is at most pi - |turn - (pi - theta)| instead of
            // theta - turn), so the cone widens by that.
            (a.axis.any_orthonormal_vector(), 2.0 * (PI - theta))
        };
        // Rotate a's axis toward b's by (half - a.half_angle), in their common plane.
        let turn = half - a.half_angle;
        let axis = (a.axis * turn.cos() + ortho * turn.sin()).normalize();
        Cone {
            axis,
            half_angle: pad(half + widen),
        }
    }

    /// Whether unit vector `v` is in the cone.
    pub fn contains(self, v: Vec3) -> bool {
        angle_between(self.axis, v) <= self.half_angle
    }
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

    /// Directions on the boundary of `c` (and its axis).
    fn boundary(c: Cone) -> Vec<Vec3> {
        let t = c.axis.any_orthonormal_vector();
        let mut v = vec![c.axis];
        for k in 0..8 {
            let phi = k as f32 * PI / 4.0;
            let side = t * phi.cos() + c.axis.cross(t) * phi.sin();
            v.push((c.axis * c.half_angle.cos() + side * c.half_angle.sin()).normalize());
        }
        v
    }

    #[test]
    fn union_of_axes_on_one_line_holds_both() {
        // Normals one ulp from unit length and exactly opposite (two walls facing), or parallel
        // but for rounding: the plane between them is lost, and the union must still hold both
        // (it once turned toward one axis by pi / 2, leaving the other out), without taking
        // every direction where a half-space will do.
        let mut rng = Rng::new(2, Stream::Camera, &[98]);
        let shrink = 0.99999994f32;
        for _ in 0..10_000 {
            let n = random_unit(&mut rng);
            let cases = [
                (n * shrink, -n),
                (n, -n * shrink),
                (n, n * shrink),
                (n * shrink, n),
                (n, -(n + Vec3::splat(1e-5)).normalize()),
                (n, (n + Vec3::splat(1e-5)).normalize()),
            ];
            for (p, q) in cases {
                for (hp, hq) in [(0.0, 0.0), (0.3 * rng.next_f32(), 0.0), (0.2, 0.5)] {
                    let (a, b) = (
                        Cone {
                            axis: p,
                            half_angle: hp,
                        },
                        Cone {
                            axis: q,
                            half_angle: hq,
                        },
                    );
                    let u = a.union(b);
                    for v in boundary(a).into_iter().chain(boundary(b)) {
                        assert!(u.contains(v), "{a:?} {b:?} -> {u:?} misses {v:?}");
                    }
                    // Opposite axes need a half-space plus the cones' angles, not a sphere.
                    let tight = (0.5 * (hp + angle_between(p, q) + hq)).max(hp).max(hq);
                    assert!(u.half_angle <= tight + 5e-3, "{a:?} {b:?} -> {u:?}");
                }
            }
        }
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
