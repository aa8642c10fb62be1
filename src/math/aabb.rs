//! Axis-aligned boxes.

use glam::Vec3;

/// An axis-aligned box `[min, max]`; `EMPTY` has min > max on every axis.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Aabb {
    /// Smallest corner.
    pub min: Vec3,
    /// Largest corner.
    pub max: Vec3,
}

impl Aabb {
    /// The box containing nothing: the identity of `union`.
    pub const EMPTY: Aabb = Aabb {
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
    };

    /// The box holding just `p`.
    pub fn point(p: Vec3) -> Aabb {
        Aabb { min: p, max: p }
    }

    /// The smallest box holding both.
    pub fn union(self, o: Aabb) -> Aabb {
        Aabb {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }

    /// Extent along each axis (negative for `EMPTY`).
    pub fn extent(self) -> Vec3 {
        self.max - self.min
    }

    /// Squared length of the diagonal.
    pub fn diagonal_squared(self) -> f32 {
        self.extent().max(Vec3::ZERO).length_squared()
    }

    /// Centre.
    pub fn centre(self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// Squared distance between the closest points of two boxes (0 if they overlap).
    pub fn distance_squared(self, o: Aabb) -> f32 {
        let gap = (o.min - self.max).max(self.min - o.max).max(Vec3::ZERO);
        gap.length_squared()
    }

    /// The box of all differences `a - b`, a in `self`, b in `o` (Minkowski difference).
    pub fn minus(self, o: Aabb) -> Aabb {
        Aabb {
            min: self.min - o.max,
            max: self.max - o.min,
        }
    }

    /// Whether `p` is inside or on the box.
    pub fn contains(self, p: Vec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_and_unions() {
        let a = Aabb {
            min: Vec3::ZERO,
            max: Vec3::ONE,
        };
        let b = Aabb {
            min: Vec3::new(3.0, 0.5, -2.0),
            max: Vec3::new(4.0, 0.7, -1.0),
        };
        assert_eq!(a.distance_squared(b), 4.0 + 1.0);
        assert_eq!(a.distance_squared(a), 0.0);
        assert_eq!(
            a.union(b),
            Aabb {
                min: Vec3::new(0.0, 0.0, -2.0),
                max: Vec3::new(4.0, 1.0, 1.0)
            }
        );
        assert_eq!(Aabb::EMPTY.union(a), a);
        assert_eq!(Aabb::EMPTY.diagonal_squared(), 0.0);
        assert_eq!(
            b.minus(a),
            Aabb {
                min: Vec3::new(2.0, -0.5, -3.0),
                max: Vec3::new(4.0, 0.7, -1.0)
            }
        );
    }
}
