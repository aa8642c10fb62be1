//! What the tree builder sees of a light or a cluster: its bounds and its luminous intensity,
//! and the size metric that decides which two clusters merge first.

use glam::{BVec4A, Vec4};

use crate::math::{Aabb, Cone};

/// What a tree builder makes: the merges, entry k making cluster `n + k` (n the number of
/// leaves) from the two clusters it names, and each merge's cluster bounds.
#[derive(Clone, Debug, Default)]
pub struct Clustering {
    /// The two clusters each merge joins.
    pub merges: Vec<[u32; 2]>,
    /// The bounds of each merge's cluster (`merged[k]` of cluster `n + k`).
    pub merged: Vec<ClusterBounds>,
}

impl Clustering {
    /// The clustering of a builder that kept every cluster's bounds in one array, the
    /// `leaves` leaves first: the leaves' entries are dropped.
    pub fn of_all(leaves: usize, merges: Vec<[u32; 2]>, mut all: Vec<ClusterBounds>) -> Clustering {
        all.drain(..leaves.min(all.len()));
        Clustering {
            merges,
            merged: all,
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
        // A light's cone has no width: the same bits without the trigonometry, which the
        // leaves of a million lights would otherwise pay for in a build.
        let (angular, half) = if cone.half_angle == 0.0 {
            (0.0, (1.0, 0.0))
        } else {
            let a = 1.0 - cone.half_angle.cos();
            let (sin, cos) = (0.5 * cone.half_angle).sin_cos();
            (a * a, (cos, sin))
        };
        ClusterBounds {
            bbox,
            cone,
            intensity,
            angular,
            half,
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
    /// `RADIUS` times per cluster per round (in [`SizeLanes`] where the radius is at least
    /// [`LANES`], which give its bits). It leaves out what the union adds for safety: the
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

/// The size metric's lanes: [`SizeLanes::row`] evaluates it for this many pairs at once.
pub const LANES: usize = 4;

/// Cluster bounds as one array per coordinate (structure of arrays), so that
/// [`SizeLanes::row`] evaluates [`ClusterBounds::union_size`] of one cluster against
/// [`LANES`] others per vector operation, branch-free: the locally-ordered builder's
/// nearest-neighbour search spends most of a build there.
#[derive(Clone, Debug, Default)]
pub struct SizeLanes {
    lo: [Vec<f32>; 3],
    hi: [Vec<f32>; 3],
    intensity: Vec<f32>,
    axis: [Vec<f32>; 3],
    half_angle: Vec<f32>,
    half_cos: Vec<f32>,
    half_sin: Vec<f32>,
    /// Whether every entry has the same axis (lights on one flat surface, and the first
    /// rounds over them): no pair then needs the angle between two axes.
    same_axis: bool,
}

impl SizeLanes {
    /// Holds `bounds` (not empty), then copies of its last entry up to `len` entries in all,
    /// so that a row may read past the clusters that exist.
    pub fn fill(&mut self, bounds: &[ClusterBounds], len: usize) {
        // A column at a time: each a loop of known length, with no check per entry.
        fn column(
            c: &mut Vec<f32>,
            all: (&[ClusterBounds], usize),
            f: impl Fn(&ClusterBounds) -> f32,
        ) {
            let (bounds, pad) = all;
            c.clear();
            c.extend(bounds.iter().map(&f));
            let last = bounds.last().expect("bounds to fill from");
            c.extend(std::iter::repeat_n(f(last), pad));
        }
        let all = (bounds, len.saturating_sub(bounds.len()));
        for k in 0..3 {
            column(&mut self.lo[k], all, |b| b.bbox.min[k]);
            column(&mut self.hi[k], all, |b| b.bbox.max[k]);
            column(&mut self.axis[k], all, |b| b.cone.axis[k]);
        }
        column(&mut self.intensity, all, |b| b.intensity);
        column(&mut self.half_angle, all, |b| b.cone.half_angle);
        column(&mut self.half_cos, all, |b| b.half.0);
        column(&mut self.half_sin, all, |b| b.half.1);
        let axis = bounds[0].cone.axis;
        self.same_axis = bounds.iter().all(|b| b.cone.axis == axis);
    }

    /// `out[k]` = the union size of entry `i` with entry `i + 1 + k`, the bits of
    /// [`ClusterBounds::union_size`] with `c2`; `out.len()` a multiple of [`LANES`], and
    /// `i + out.len()` less than the entries filled.
    pub fn row(&self, i: usize, c2: f32, out: &mut [f32]) {
        let a = self.entry(i);
        // Every column cut to the row once, so that the loads below need no bounds checks.
        let n = out.len();
        fn cut(c: &[f32], i: usize, n: usize) -> &[f32] {
            &c[i + 1..i + 1 + n]
        }
        let row = |c| cut(c, i, n);
        let columns = [
            row(&self.lo[0]),
            row(&self.lo[1]),
            row(&self.lo[2]),
            row(&self.hi[0]),
            row(&self.hi[1]),
            row(&self.hi[2]),
            row(&self.intensity),
            row(&self.axis[0]),
            row(&self.axis[1]),
            row(&self.axis[2]),
            row(&self.half_angle),
            row(&self.half_cos),
            row(&self.half_sin),
        ];
        if self.same_axis {
            sizes_into::<true>(&a, &columns, c2, out);
        } else {
            sizes_into::<false>(&a, &columns, c2, out);
        }
    }

    /// Entry `i` in every lane.
    fn entry(&self, i: usize) -> Entries {
        let one = |c: &[f32]| Vec4::splat(c[i]);
        Entries {
            lo: self.lo.each_ref().map(|c| one(c)),
            hi: self.hi.each_ref().map(|c| one(c)),
            intensity: one(&self.intensity),
            axis: self.axis.each_ref().map(|c| one(c)),
            half_angle: one(&self.half_angle),
            half_cos: one(&self.half_cos),
            half_sin: one(&self.half_sin),
        }
    }
}

/// [`SizeLanes::row`] from the row's columns.
#[inline(always)]
fn sizes_into<const SAME_AXIS: bool>(
    a: &Entries,
    columns: &[&[f32]; 13],
    c2: f32,
    out: &mut [f32],
) {
    for (k, out) in out.chunks_exact_mut(LANES).enumerate() {
        let at = |c: usize| Vec4::from_slice(&columns[c][k * LANES..(k + 1) * LANES]);
        let b = Entries {
            lo: [at(0), at(1), at(2)],
            hi: [at(3), at(4), at(5)],
            intensity: at(6),
            axis: [at(7), at(8), at(9)],
            half_angle: at(10),
            half_cos: at(11),
            half_sin: at(12),
        };
        sizes::<SAME_AXIS>(a, &b, c2).write_to_slice(out);
    }
}

/// [`LANES`] clusters' bounds (or one cluster's in every lane), a column per coordinate.
#[derive(Clone, Copy)]
struct Entries {
    lo: [Vec4; 3],
    hi: [Vec4; 3],
    intensity: Vec4,
    axis: [Vec4; 3],
    half_angle: Vec4,
    half_cos: Vec4,
    half_sin: Vec4,
}

/// The union sizes of the clusters of `a` with those of `b`, lane by lane:
/// [`ClusterBounds::union_size`] and [`ClusterBounds::union_cos`] with every branch a lane
/// select, each operation in their order (so the same bits).
/// `SAME_AXIS`: every axis of `a` and `b` is known to be the same, so that the test of
/// [`union_cos`] is left out (its answer known).
#[inline(always)]
fn sizes<const SAME_AXIS: bool>(a: &Entries, b: &Entries, c2: f32) -> Vec4 {
    let extent = |k: usize| (a.hi[k].max(b.hi[k]) - a.lo[k].min(b.lo[k])).max(Vec4::ZERO);
    let (ex, ey, ez) = (extent(0), extent(1), extent(2));
    let diagonal = ex * ex + ey * ey + ez * ez;
    let angular = if c2 > 0.0 {
        let u = Vec4::ONE - union_cos::<SAME_AXIS>(a, b);
        Vec4::splat(c2) * u * u
    } else {
        Vec4::ZERO
    };
    (a.intensity + b.intensity) * (diagonal + angular)
}

/// [`ClusterBounds::union_cos`] of the clusters of `a` with those of `b`, lane by lane.
#[inline(always)]
fn union_cos<const SAME_AXIS: bool>(a: &Entries, b: &Entries) -> Vec4 {
    let (c1, s1, c2, s2) = (a.half_cos, a.half_sin, b.half_cos, b.half_sin);
    // The wider cone's sine of half its angle (the first on a tie), and its cos beta.
    let first_wider = a.half_angle.cmpge(b.half_angle);
    let sa = Vec4::select(first_wider, s1, s2);
    let wider = Vec4::ONE - Vec4::splat(2.0) * sa * sa;
    if SAME_AXIS {
        return wider;
    }
    let ([ax, ay, az], [bx, by, bz]) = (a.axis, b.axis);
    let same_axis: BVec4A = ax.cmpeq(bx) & ay.cmpeq(by) & az.cmpeq(bz);
    if same_axis.all() {
        // Lights on one flat surface: no lane needs the angle between the axes.
        return wider;
    }
    let length = |x: Vec4, y: Vec4, z: Vec4| sqrt(x * x + y * y + z * z);
    let s = length(ax - bx, ay - by, az - bz);
    let c = length(ax + bx, ay + by, az + bz);
    let norm = sqrt(s * s + c * c);
    let (cy, sy) = (c / norm, s / norm);
    // The products commute, so these are the scalar code's bits whichever cone is a.
    let holds = cy.cmpge(c1 * c2 + s1 * s2);
    let (cu, su) = (c1 * c2 - s1 * s2, s1 * c2 + c1 * s2);
    let (cos, sin) = (cu * cy - su * sy, su * cy + cu * sy);
    let every = sin.cmplt(Vec4::ZERO) | (sin.cmpeq(Vec4::ZERO) & cos.cmplt(Vec4::ZERO));
    let all = Vec4::splat(-1.0);
    let general = Vec4::select(holds, wider, Vec4::select(every, all, cos));
    let general = Vec4::select(norm.cmpeq(Vec4::ZERO), all, general);
    Vec4::select(same_axis, wider, general)
}

/// The square root of each lane (correctly rounded, as `f32::sqrt`).
#[inline(always)]
fn sqrt(v: Vec4) -> Vec4 {
    Vec4::from_array(v.to_array().map(f32::sqrt))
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

    #[test]
    fn size_lanes_give_the_bits_of_union_size() {
        let mut rng = Rng::new(8, Stream::Camera, &[0x56]);
        let mut f = || rng.next_f32();
        // Runs of clusters sharing an axis (lights on one surface, so that whole rows take
        // the same-axis path) among axes of every direction, cones of every width, and now
        // and then a copy of the cluster before (identical pairs).
        let mut bounds: Vec<ClusterBounds> = Vec::new();
        let mut axis = Vec3::Z;
        for i in 0..4000 {
            if i % 37 == 0 || f() < 0.3 {
                axis = Vec3::new(f() - 0.5, f() - 0.5, f() - 0.5).normalize();
            }
            if f() < 0.05 {
                let copy = *bounds.last().unwrap_or(&ClusterBounds::new(
                    Aabb::point(Vec3::ONE),
                    Cone::of(Vec3::X),
                    1.0,
                ));
                bounds.push(copy);
                continue;
            }
            let half_angle = match (f() * 4.0) as u32 {
                0 => 0.0,
                1 => 0.2 * f(),
                2 => std::f32::consts::PI * f(),
                _ => std::f32::consts::PI,
            };
            let p = Vec3::new(f(), f(), f()) * 10.0;
            let bbox = Aabb::point(p).union(Aabb::point(p + Vec3::new(f(), f(), f())));
            bounds.push(ClusterBounds::new(
                bbox,
                Cone { axis, half_angle },
                0.1 + f(),
            ));
        }
        // The same clusters with one axis for all, as a block of lights on one flat
        // surface has (whose rows take the path that knows it).
        let flat: Vec<ClusterBounds> = bounds
            .iter()
            .map(|b| {
                ClusterBounds::new(
                    b.bbox,
                    Cone {
                        axis: Vec3::Y,
                        ..b.cone
                    },
                    b.intensity,
                )
            })
            .collect();
        let row = 16;
        let mut lanes = SizeLanes::default();
        let mut out = vec![0.0; row];
        for (bounds, same_axis) in [(&bounds, false), (&flat, true)] {
            lanes.fill(bounds, bounds.len() + row);
            assert_eq!(lanes.same_axis, same_axis);
            for c2 in [0.0, 300.0] {
                for i in 0..bounds.len() {
                    lanes.row(i, c2, &mut out);
                    for (k, &size) in out.iter().enumerate() {
                        if let Some(b) = bounds.get(i + 1 + k) {
                            let exact = bounds[i].union_size(b, c2);
                            assert_eq!(size.to_bits(), exact.to_bits(), "{i} + {}: {c2}", k + 1);
                        }
                    }
                }
            }
        }
    }
}
