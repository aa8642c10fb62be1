//! Upper bounds on the material term M and the geometric term G over every light of a
//! cluster (Walter et al. 2005, section 4.2; our notes section 2). The receiver may be one
//! shading point or a box of points with cones of normals and view directions (a gather
//! cluster of multidimensional lightcuts), so that the same code serves both.
//!
//! Every bound is an upper bound of the exact value for every (receiver point, normal, view
//! direction, light) the arguments allow, and never NaN; the property tests check it.

use std::f32::consts::PI;

use glam::{Mat3A, Mat4, Vec2, Vec3, Vec3A, Vec4};

use crate::color::luminance;
use crate::lighttree::{LightKind, Node};
use crate::math::{Aabb, Cone, angle_between};
use crate::scene::{Lobe, Material};

/// What receives light: points in `bbox`, with unit normals in `normal` and unit directions
/// toward the viewer in `view`, of one material with diffuse reflectance at most `kd`.
#[derive(Clone, Copy, Debug)]
pub struct Receiver<'a> {
    /// Positions.
    pub bbox: Aabb,
    /// Normals (turned to the viewer's side).
    pub normal: Cone,
    /// Directions toward the viewer.
    pub view: Cone,
    /// The material.
    pub material: &'a Material,
    /// Upper bound of the diffuse reflectance (texture applied), per channel.
    pub kd: Vec3,
}

impl<'a> Receiver<'a> {
    /// One shading point.
    pub fn point(p: Vec3, n: Vec3, wo: Vec3, material: &'a Material, kd: Vec3) -> Receiver<'a> {
        Receiver {
            bbox: Aabb::point(p),
            normal: Cone::of(n),
            view: Cone::of(wo),
            material,
            kd,
        }
    }
}

/// A cone of directions with what its bounds use computed once: the rotation into a frame
/// whose third axis is the cone's axis (as a matrix, so that rotating a vector is three
/// SIMD multiply-adds), and the cosine and sine of its half-angle. The cut at a shading
/// point builds one per light-tree node (the emitters' normals) and one for the point's
/// normal, instead of one per bound.
#[derive(Clone, Copy, Debug)]
pub struct ConeFrame {
    /// Rows: the frame's first axis, its second, the cone's axis.
    rotation: Mat3A,
    /// Half-angle, radians.
    half_angle: f32,
    /// cos of the half-angle.
    cos: f32,
    /// sin of the half-angle.
    sin: f32,
}

impl ConeFrame {
    /// The frame of `cone`.
    pub fn new(cone: Cone) -> ConeFrame {
        let z = Vec3A::from(cone.axis);
        let x = z.any_orthonormal_vector();
        let (sin, cos) = cone.half_angle.sin_cos();
        ConeFrame {
            rotation: Mat3A::from_cols(x, z.cross(x), z).transpose(),
            half_angle: cone.half_angle,
            cos,
            sin,
        }
    }

    /// A vector in this frame.
    pub fn rotate(&self, v: Vec3A) -> Vec3A {
        self.rotation * v
    }

    /// The elementwise magnitudes of the rotation: [`rotate_half`](Self::rotate_half)'s
    /// matrix, for a caller that rotates many boxes.
    pub fn abs_rotation(&self) -> Mat3A {
        abs(self.rotation)
    }

    /// The half-extent, in this frame, of the rotation of a box of half-extent `half`:
    /// |u| . h along each frame axis u (exact for the box's bounds, cheaper than its eight
    /// corners).
    pub fn rotate_half(&self, half: Vec3A) -> Vec3A {
        self.abs_rotation() * half
    }

    /// Upper bound of max(0, cos(angle(a, v))) over unit axes a in the cone and vectors v in
    /// the box given in this frame by its centre `mid` and half-extent `half`, to be grown by
    /// `eps` (the rounding of the rotation). The box must not contain the origin.
    ///
    /// With c the largest cosine to the axis over the box (notes section 2), a cone of
    /// half-angle beta lowers the angle by at most beta: cos(acos(c) - beta), which is 1 for
    /// c >= cos beta and otherwise c cos beta + sqrt(1 - c^2) sin beta by the angle-addition
    /// formula, so that neither acos nor cos is needed.
    pub fn cos_bound(&self, mid: Vec3A, half: Vec3A, eps: f32) -> f32 {
        let (lo, hi) = (mid - half - eps, mid + half + eps);
        if lo.cmple(Vec3A::ZERO).all() && hi.cmpge(Vec3A::ZERO).all() {
            return 1.0;
        }
        let c = max_signed_cos(lo, hi);
        if self.half_angle == 0.0 {
            return c.max(0.0);
        }
        if c >= self.cos {
            return 1.0;
        }
        if self.half_angle < NARROW_CONE {
            // The cosine changes by at most the angle turned (|d cos / d theta| <= 1): for the
            // narrow cones of coplanar emitters (padded unions of one normal) this spares a
            // square root.
            return (c + self.half_angle).clamp(0.0, 1.0);
        }
        // (1 - c)(1 + c) rather than 1 - c^2: no cancellation near c = 1.
        let sin_c = ((1.0 - c) * (1.0 + c)).max(0.0).sqrt();
        // Padded by a relative 1e-5 for the rounding of the products and of cos and sin.
        ((c * self.cos + sin_c * self.sin) * (1.0 + 1e-5)).clamp(0.0, 1.0)
    }

    /// [`cos_bound`] of this cone over the box `v`.
    pub fn cos_bound_box(&self, v: Aabb) -> f32 {
        if v.contains(Vec3::ZERO) || !v.min.is_finite() || !v.max.is_finite() {
            return 1.0;
        }
        let (c, h) = (v.centre(), (v.max - v.min) * 0.5);
        self.cos_bound(
            self.rotate(c.into()),
            self.rotate_half(h.into()),
            rotation_eps(v),
        )
    }
}

/// The elementwise magnitudes of `m`.
fn abs(m: Mat3A) -> Mat3A {
    Mat3A::from_cols(m.x_axis.abs(), m.y_axis.abs(), m.z_axis.abs())
}

/// Cones narrower than this (radians) are bounded by the Lipschitz rule in
/// [`ConeFrame::cos_bound`].
const NARROW_CONE: f32 = 1e-3;

/// [`ConeFrame::cos_bound`] of four cones over four boxes at once, one per lane of a SIMD
/// vector, by the same operations in the same order (so with the same bits): the cut bounds
/// both children of a cluster together, each with its emitters' cone and the point's normal.
pub fn cos_bounds4(
    cones: [&ConeFrame; 4],
    mid: [Vec3A; 4],
    half: [Vec3A; 4],
    eps: [f32; 4],
) -> Vec4 {
    let (zero, one) = (Vec4::ZERO, Vec4::ONE);
    let corner = |sign: f32| {
        let c = |i: usize| (mid[i] + half[i] * sign + eps[i] * sign).extend(0.0);
        Mat4::from_cols(c(0), c(1), c(2), c(3)).transpose()
    };
    // Rows of the transposes: one coordinate of the four boxes' corners.
    let (lo, hi) = (corner(-1.0), corner(1.0));
    let (lx, ly, lz) = (lo.x_axis, lo.y_axis, lo.z_axis);
    let (hx, hy, hz) = (hi.x_axis, hi.y_axis, hi.z_axis);
    let holds_origin = lx.cmple(zero)
        & ly.cmple(zero)
        & lz.cmple(zero)
        & hx.cmpge(zero)
        & hy.cmpge(zero)
        & hz.cmpge(zero);
    // `max_signed_cos`, lane by lane.
    let lateral = Vec4::select(
        hz.cmpgt(zero),
        lx.max(-hx).max(zero),
        lx.abs().max(hx.abs()),
    );
    let lateral_y = Vec4::select(
        hz.cmpgt(zero),
        ly.max(-hy).max(zero),
        ly.abs().max(hy.abs()),
    );
    let len = (hz * hz + (lateral * lateral + lateral_y * lateral_y)).sqrt();
    let c = Vec4::select(len.cmpgt(zero), (hz / len).clamp(-one, one), one);
    // The cone's widening, as in `ConeFrame::cos_bound`, the later cases taking precedence.
    let angle = Vec4::from_array(cones.map(|k| k.half_angle));
    let (cos, sin) = (
        Vec4::from_array(cones.map(|k| k.cos)),
        Vec4::from_array(cones.map(|k| k.sin)),
    );
    let sin_c = ((one - c) * (one + c)).max(zero).sqrt();
    let widened = ((c * cos + sin_c * sin) * (1.0 + 1e-5)).clamp(zero, one);
    let narrow = (c + angle).clamp(zero, one);
    let r = Vec4::select(angle.cmplt(Vec4::splat(NARROW_CONE)), narrow, widened);
    let r = Vec4::select(c.cmpge(cos), one, r);
    let r = Vec4::select(angle.cmpeq(zero), c.max(zero), r);
    Vec4::select(holds_origin, one, r)
}

/// The rounding error of rotating the box `v`: a few float ulps of its largest coordinate, so
/// that a vector exactly at 90 degrees is never rotated to just below the horizon.
fn rotation_eps(v: Aabb) -> f32 {
    v.min.abs().max(v.max.abs()).max_element() * 8.0 * f32::EPSILON
}

/// The largest cos(angle(z, v)) for v in a box given in a frame where z is the third axis,
/// signed (negative when every v is more than 90 degrees from z). The box must not contain
/// the origin.
fn max_signed_cos(lo: Vec3A, hi: Vec3A) -> f32 {
    // Per lateral axis, the smallest |x| over [lo, hi] (0 where the range holds 0) and the
    // largest, written without branches: the cut evaluates this for every node it visits,
    // and the signs vary from node to node, so branches would mispredict.
    let (lo2, hi2) = (lo.truncate(), hi.truncate());
    let min_abs = lo2.max(-hi2).max(Vec2::ZERO);
    let max_abs = lo2.abs().max(hi2.abs());
    let z = hi.z;
    // z / |v| grows with z and, for z > 0, falls as the lateral part grows; for z <= 0 it is
    // nearest 0 with the largest lateral part.
    let lateral = if z > 0.0 { min_abs } else { max_abs };
    let len = (z * z + lateral.length_squared()).sqrt();
    if len > 0.0 {
        (z / len).clamp(-1.0, 1.0)
    } else {
        1.0
    }
}

/// Upper bound of max(0, cos(angle(a, v))) over unit axes a in `axes` and vectors v in the
/// box `v` (notes section 2: rotate so that the axis is +z, then bound over the rotated box;
/// a cone of axes of half-angle beta lowers the angle by at most beta).
pub fn cos_bound(axes: Cone, v: Aabb) -> f32 {
    if v.contains(Vec3::ZERO) || !v.min.is_finite() || !v.max.is_finite() {
        return 1.0;
    }
    ConeFrame::new(axes).cos_bound_box(v)
}

/// Bounds, per component, of v / |v| over the box `v`: the box of the unit directions of
/// its vectors.
pub fn unit_box(v: Aabb) -> Aabb {
    if v.contains(Vec3::ZERO) || !v.min.is_finite() || !v.max.is_finite() {
        return Aabb {
            min: Vec3::splat(-1.0),
            max: Vec3::ONE,
        };
    }
    let mut out = Aabb {
        min: Vec3::ZERO,
        max: Vec3::ZERO,
    };
    for i in 0..3 {
        // In the frame of +e_i or -e_i the box needs no rotation: its i-th coordinate is the
        // third axis (negated for -e_i) and the other two are the lateral ones, which
        // `max_signed_cos` reads only through their magnitudes.
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        let lateral = |z_lo: f32, z_hi: f32| {
            max_signed_cos(
                Vec3A::new(v.min[j], v.min[k], z_lo),
                Vec3A::new(v.max[j], v.max[k], z_hi),
            )
        };
        out.max[i] = lateral(v.min[i], v.max[i]);
        out.min[i] = -lateral(-v.max[i], -v.min[i]);
    }
    out
}

/// Bounds, per component, of the unit vectors of a cone.
fn cone_box(c: Cone) -> Aabb {
    let mut out = Aabb {
        min: Vec3::ZERO,
        max: Vec3::ZERO,
    };
    for i in 0..3 {
        let theta = angle_between(c.axis, Vec3::AXES[i]);
        out.max[i] = if theta <= c.half_angle {
            1.0
        } else {
            (theta - c.half_angle).cos()
        };
        out.min[i] = if theta + c.half_angle >= PI {
            -1.0
        } else {
            (theta + c.half_angle).cos()
        };
    }
    // Pad by float error.
    Aabb {
        min: out.min - 1e-6,
        max: out.max + 1e-6,
    }
}

/// The box of directions from the receiver toward the cluster's lights (unnormalised for
/// positional lights; for directional ones, the negated travel directions).
fn toward_lights(kind: LightKind, receiver: &Receiver, node: &Node) -> Aabb {
    match kind {
        LightKind::Omni | LightKind::Oriented => node.bbox.minus(receiver.bbox),
        LightKind::Directional => Aabb {
            min: -node.bbox.max,
            max: -node.bbox.min,
        },
    }
}

/// Upper bound of G over the cluster: 1 / d_min^2 (omni), cos_ub / max(d_min^2, the cluster's
/// smallest clamp distance squared) (oriented), 1 (directional); infinite when the receiver
/// touches the cluster's box and nothing clamps.
pub fn geometric_bound(kind: LightKind, receiver: &Receiver, node: &Node) -> f32 {
    let d2 = || receiver.bbox.distance_squared(node.bbox);
    match kind {
        LightKind::Directional => 1.0,
        LightKind::Omni => {
            let d2 = d2();
            if d2 > 0.0 { 1.0 / d2 } else { f32::INFINITY }
        }
        LightKind::Oriented => {
            let cos = cos_bound(node.cone, receiver.bbox.minus(node.bbox));
            if cos == 0.0 {
                return 0.0;
            }
            let d2 = d2().max(node.clamp_distance_squared);
            if d2 > 0.0 { cos / d2 } else { f32::INFINITY }
        }
    }
}

/// Upper bound of M = f_r(w_i, w_o) max(0, n . w_i), per channel, over every w_i in the box
/// `toward` (unnormalised directions toward the lights) and every normal and view direction
/// of the receiver.
pub fn material_bound(receiver: &Receiver, toward: Aabb) -> Vec3 {
    let cos_i = cos_bound(receiver.normal, toward);
    if cos_i == 0.0 {
        return Vec3::ZERO;
    }
    let diffuse = receiver.kd * (cos_i / PI);
    match receiver.material.lobe {
        Lobe::None => diffuse,
        Lobe::Phong { ks, exponent } => {
            // The mirror direction of w_o about n turns by twice the normal's deviation and by
            // the view direction's.
            let (n, wo) = (receiver.normal.axis, receiver.view.axis);
            let mirror = (2.0 * n.dot(wo) * n - wo).normalize_or_zero();
            if mirror == Vec3::ZERO {
                return diffuse + ks * ((exponent + 2.0) / (2.0 * PI) * cos_i);
            }
            let half = (2.0 * receiver.normal.half_angle + receiver.view.half_angle).min(PI);
            let cos_alpha = cos_bound(
                Cone {
                    axis: mirror,
                    half_angle: half,
                },
                toward,
            );
            diffuse + ks * ((exponent + 2.0) / (2.0 * PI) * cos_alpha.powf(exponent) * cos_i)
        }
        Lobe::Ward { ks, alpha } => {
            // M_spec = ks exp(-tan^2 theta_h / a^2) sqrt(cos_i) / (4 pi a^2 sqrt(cos_o)).
            let exact_view = receiver.normal.half_angle == 0.0 && receiver.view.half_angle == 0.0;
            let view_angle = (angle_between(receiver.normal.axis, receiver.view.axis)
                + receiver.normal.half_angle
                + receiver.view.half_angle)
                .min(PI);
            let cos_o = if exact_view {
                receiver.normal.axis.dot(receiver.view.axis)
            } else {
                view_angle.cos()
            };
            if cos_o <= 0.0 {
                // The BRDF has no specular part for a view at or below the horizon; with cones
                // of directions, a view that may be grazing has no finite bound.
                return if exact_view { diffuse } else { Vec3::INFINITY };
            }
            // Half vectors are sums of a unit w_i and a unit w_o: bound them by a box.
            let views = if exact_view {
                Aabb::point(receiver.view.axis)
            } else {
                cone_box(receiver.view)
            };
            let units = unit_box(toward);
            let halves = Aabb {
                min: units.min + views.min,
                max: units.max + views.max,
            };
            let cos_h = cos_bound(receiver.normal, halves);
            let lobe = if cos_h <= 0.0 {
                0.0
            } else {
                let cos2 = cos_h * cos_h;
                (-(1.0 - cos2) / (cos2 * alpha * alpha)).exp()
            };
            diffuse + ks * (lobe * cos_i.sqrt() / (4.0 * PI * alpha * alpha * cos_o.sqrt()))
        }
    }
}

/// The cluster's error bound M_ub * G_ub * I (luminance): what the cut selection compares
/// with the threshold; 0 when the cluster cannot contribute.
pub fn cluster_bound(kind: LightKind, receiver: &Receiver, node: &Node) -> f32 {
    let g = geometric_bound(kind, receiver, node);
    if g == 0.0 {
        return 0.0;
    }
    let m = material_bound(receiver, toward_lights(kind, receiver, node));
    // A channel without intensity contributes nothing, even where M has no finite bound.
    let mi = Vec3::select(
        node.intensity.cmpgt(Vec3::ZERO),
        m * node.intensity,
        Vec3::ZERO,
    );
    if mi.max_element() == 0.0 {
        return 0.0;
    }
    luminance(mi) * g
}

#[cfg(test)]
mod tests {
    //! Property tests: every bound is at least the exact value it bounds, for random clusters
    //! and receivers (degenerate boxes, coincident lights, receivers touching or inside the
    //! box, grazing and exactly perpendicular directions, intensities from 1e-20 to 1e20), and
    //! never NaN. The exact values are computed in f32 like the renderer's, so a bound may be
    //! exceeded by float rounding only: `SLACK` relative.

    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngSeed};

    use super::*;
    use crate::cuts::packed::PackedNode;
    use crate::cuts::point::PointReceiver;
    use crate::sampling::{Rng, Stream};

    const CASES: u32 = 100_000;
    const SLACK: f32 = 1e-4;

    fn config(seed: u64) -> Config {
        Config {
            cases: CASES,
            rng_seed: RngSeed::Fixed(seed),
            failure_persistence: None,
            ..Config::default()
        }
    }

    /// Random geometry from one proptest-drawn seed.
    struct Gen(Rng);

    impl Gen {
        fn new(seed: u64) -> Gen {
            Gen(Rng::new(seed, Stream::Camera, &[0xb0]))
        }
        fn f(&mut self) -> f32 {
            self.0.next_f32()
        }
        fn chance(&mut self, p: f32) -> bool {
            self.f() < p
        }
        fn unit(&mut self) -> Vec3 {
            // Axis-aligned directions now and then: exactly perpendicular cases.
            if self.chance(0.2) {
                let i = self.0.below(3) as usize;
                return Vec3::AXES[i] * if self.chance(0.5) { 1.0 } else { -1.0 };
            }
            let z = 2.0 * self.f() - 1.0;
            let phi = 2.0 * PI * self.f();
            let r = (1.0 - z * z).max(0.0).sqrt();
            Vec3::new(r * phi.cos(), r * phi.sin(), z)
        }
        fn point(&mut self) -> Vec3 {
            // Small integer coordinates often, so that points coincide and lie in planes.
            if self.chance(0.3) {
                Vec3::new(
                    self.0.below(3) as f32,
                    self.0.below(3) as f32,
                    self.0.below(3) as f32,
                )
            } else {
                (Vec3::new(self.f(), self.f(), self.f()) - 0.5) * 4.0
            }
        }
        fn boxed(&mut self) -> Aabb {
            let a = self.point();
            if self.chance(0.3) {
                return Aabb::point(a);
            }
            let b = self.point();
            Aabb::point(a).union(Aabb::point(b))
        }
        fn inside(&mut self, b: Aabb) -> Vec3 {
            let t = Vec3::new(self.f(), self.f(), self.f());
            // Corners and faces as well as the interior.
            let t = if self.chance(0.3) { t.round() } else { t };
            b.min + (b.max - b.min) * t
        }
        fn cone(&mut self) -> Cone {
            let half = if self.chance(0.4) {
                0.0
            } else {
                self.f() * self.f() * PI
            };
            Cone {
                axis: self.unit(),
                half_angle: half,
            }
        }
        /// A unit vector in the cone: the axis, a boundary direction, or one between.
        fn in_cone(&mut self, c: Cone) -> Vec3 {
            if c.half_angle == 0.0 || self.chance(0.2) {
                return c.axis;
            }
            let t = c.axis.any_orthonormal_vector();
            let phi = 2.0 * PI * self.f();
            let side = t * phi.cos() + c.axis.cross(t) * phi.sin();
            let angle = c.half_angle * if self.chance(0.3) { 0.999 } else { self.f() };
            (c.axis * angle.cos() + side * angle.sin()).normalize()
        }
        fn intensity(&mut self) -> Vec3 {
            let e = |g: &mut Gen| {
                if g.chance(0.1) {
                    0.0
                } else {
                    10f32.powf(g.f() * 40.0 - 20.0)
                }
            };
            Vec3::new(e(self), e(self), e(self))
        }
        fn material(&mut self) -> Material {
            let kd = Vec3::new(self.f(), self.f(), self.f());
            let ks = Vec3::new(self.f(), self.f(), self.f());
            let lobe = match self.0.below(3) {
                0 => Lobe::None,
                1 => Lobe::Phong {
                    ks,
                    exponent: if self.chance(0.2) {
                        0.0
                    } else {
                        10f32.powf(self.f() * 3.0)
                    },
                },
                _ => Lobe::Ward {
                    ks,
                    alpha: 0.02 + self.f() * 0.6,
                },
            };
            Material {
                lobe,
                ..Material::diffuse("m", kd)
            }
        }
    }

    /// A test light: position or travel direction, normal, intensity, and the squared clamp
    /// distance of a VPL.
    type Light = (Vec3, Vec3, Vec3, f32);

    /// A random light of `kind`; half the oriented ones clamped, at distances from 0.03 to 3.
    fn light(g: &mut Gen, kind: LightKind) -> Light {
        let p = if kind == LightKind::Directional {
            g.unit()
        } else {
            g.point()
        };
        let clamp = if kind == LightKind::Oriented && g.chance(0.5) {
            10f32.powf(g.f() * 4.0 - 3.0)
        } else {
            0.0
        };
        (p, g.unit(), g.intensity(), clamp)
    }

    fn node_of(lights: &[Light]) -> Node {
        let mut n = Node {
            intensity: Vec3::ZERO,
            bbox: Aabb::EMPTY,
            cone: Cone::of(lights[0].1),
            children: Some([0, 0]),
            clamp_distance_squared: f32::INFINITY,
        };
        for l in lights {
            n.clamp_distance_squared = n.clamp_distance_squared.min(l.3);
            n.intensity += l.2;
            n.bbox = n.bbox.union(Aabb::point(l.0));
            n.cone = n.cone.union(Cone::of(l.1));
        }
        n
    }

    /// Exact G of one light at x.
    fn exact_g(kind: LightKind, x: Vec3, l: &Light) -> (Vec3, f32) {
        match kind {
            LightKind::Directional => (-l.0, 1.0),
            LightKind::Omni => {
                let d = l.0 - x;
                (d, 1.0 / d.length_squared())
            }
            LightKind::Oriented => {
                let d = l.0 - x;
                let cos = l.1.dot(-d.normalize_or_zero()).max(0.0);
                (
                    d,
                    if cos == 0.0 {
                        0.0
                    } else {
                        cos / d.length_squared().max(l.3)
                    },
                )
            }
        }
    }

    /// A random case for the box-receiver tests: the generator (to draw the receiver with),
    /// a light type, a material and one to four lights.
    fn box_case(seed: u64) -> (Gen, LightKind, Material, Vec<Light>) {
        let mut g = Gen::new(seed);
        let kind = kind_of(g.0.next_u64());
        let material = g.material();
        let count = 1 + g.0.below(4) as usize;
        let lights = (0..count).map(|_| light(&mut g, kind)).collect();
        (g, kind, material, lights)
    }

    /// The exact sum of M * G * I (luminance) over `lights` at the shading point (x, n, wo).
    fn exact_sum(
        kind: LightKind,
        material: &Material,
        (x, n, wo): (Vec3, Vec3, Vec3),
        lights: &[Light],
    ) -> f64 {
        let mut exact = 0.0f64;
        for l in lights {
            let (d, geo) = exact_g(kind, x, l);
            if d == Vec3::ZERO {
                continue;
            }
            let wi = d.normalize();
            let m = material.brdf(material.kd, n, wi, wo) * n.dot(wi).max(0.0);
            exact += (luminance(m * l.2) * geo) as f64;
        }
        exact
    }

    fn kind_of(i: u64) -> LightKind {
        [LightKind::Omni, LightKind::Oriented, LightKind::Directional][i as usize % 3]
    }

    proptest! {
        #![proptest_config(config(1))]
        #[test]
        fn cos_bound_is_conservative(seed in any::<u64>()) {
            let mut g = Gen::new(seed);
            let (axes, v) = (g.cone(), g.boxed());
            let bound = cos_bound(axes, v);
            prop_assert!(!bound.is_nan() && (0.0..=1.0).contains(&bound));
            for _ in 0..8 {
                let (a, w) = (g.in_cone(axes), g.inside(v));
                if w == Vec3::ZERO { continue; }
                let exact = a.dot(w.normalize()).max(0.0);
                prop_assert!(exact <= bound * (1.0 + SLACK) + 1e-6, "axes {axes:?} box {v:?}: cos {exact} > bound {bound} (a {a}, w {w})");
            }
        }

        #[test]
        fn unit_box_holds_every_direction(seed in any::<u64>()) {
            let mut g = Gen::new(seed);
            let v = g.boxed();
            let u = unit_box(v);
            prop_assert!(!u.min.is_nan() && !u.max.is_nan());
            for _ in 0..8 {
                let w = g.inside(v);
                if w == Vec3::ZERO { continue; }
                let d = w.normalize();
                prop_assert!(d.cmpge(u.min - 1e-6).all() && d.cmple(u.max + 1e-6).all(), "box {v:?}: {d} outside {u:?}");
            }
        }

        #[test]
        fn geometric_bound_is_conservative(seed in any::<u64>()) {
            let (mut g, kind, material, lights) = box_case(seed);
            let (rbox, ncone, vcone) = (g.boxed(), g.cone(), g.cone());
            let receiver = Receiver { bbox: rbox, normal: ncone, view: vcone, material: &material, kd: material.kd };
            let node = node_of(&lights);
            let bound = geometric_bound(kind, &receiver, &node);
            prop_assert!(!bound.is_nan() && bound >= 0.0);
            for _ in 0..4 {
                let x = g.inside(rbox);
                for l in &lights {
                    let (_, exact) = exact_g(kind, x, l);
                    if exact.is_finite() {
                        prop_assert!(exact <= bound * (1.0 + SLACK), "{kind:?}: G {exact} > bound {bound} at {x}, light {l:?}, node {node:?}");
                    }
                }
            }
        }

        #[test]
        fn material_bound_is_conservative(seed in any::<u64>()) {
            let (mut g, kind, material, lights) = box_case(seed);
            let (rbox, ncone, vcone) = (g.boxed(), g.cone(), g.cone());
            let receiver = Receiver { bbox: rbox, normal: ncone, view: vcone, material: &material, kd: material.kd };
            let node = node_of(&lights);
            let bound = material_bound(&receiver, toward_lights(kind, &receiver, &node));
            prop_assert!(!bound.is_nan());
            for _ in 0..4 {
                let (x, n, wo) = (g.inside(rbox), g.in_cone(ncone), g.in_cone(vcone));
                for l in &lights {
                    let (d, _) = exact_g(kind, x, l);
                    if d == Vec3::ZERO { continue; }
                    let exact = material.brdf(material.kd, n, d.normalize(), wo) * n.dot(d.normalize()).max(0.0);
                    prop_assert!(exact.cmple(bound * (1.0 + SLACK) + 1e-6).all(), "{:?}: M {exact} > bound {bound}; n {n} wo {wo} wi {} receiver {receiver:?}", material.lobe, d.normalize());
                }
            }
        }

        #[test]
        fn cluster_bound_is_conservative_for_the_sum(seed in any::<u64>()) {
            let mut g = Gen::new(seed);
            let kind = kind_of(g.0.next_u64());
            let material = g.material();
            // A shading point, as the renderer uses the bound: normal facing the viewer.
            let (x, mut n, wo) = (g.point(), g.unit(), g.unit());
            if n.dot(wo) < 0.0 { n = -n; }
            let receiver = Receiver::point(x, n, wo, &material, material.kd);
            let count = 1 + g.0.below(6) as usize;
            let lights: Vec<_> = (0..count).map(|_| light(&mut g, kind)).collect();
            let node = node_of(&lights);
            let bound = cluster_bound(kind, &receiver, &node);
            prop_assert!(!bound.is_nan() && bound >= 0.0);
            let exact = exact_sum(kind, &material, (x, n, wo), &lights);
            if exact.is_finite() {
                prop_assert!(exact <= bound as f64 * (1.0 + SLACK as f64), "{kind:?} {:?}: sum {exact} > bound {bound}", material.lobe);
            }
        }

        /// The bound at a shading point over packed nodes (what the cut uses) is at least the
        /// exact sum too, and equals the general bound to rounding.
        #[test]
        fn point_bound_is_conservative_and_equals_the_general_bound(seed in any::<u64>()) {
            let mut g = Gen::new(seed);
            let kind = kind_of(g.0.next_u64());
            let material = g.material();
            let (x, mut n, wo) = (g.point(), g.unit(), g.unit());
            if n.dot(wo) < 0.0 { n = -n; }
            let general = Receiver::point(x, n, wo, &material, material.kd);
            let receiver = PointReceiver::new(x, n, wo, &material, material.kd, false);
            let count = 1 + g.0.below(6) as usize;
            let lights: Vec<_> = (0..count).map(|_| light(&mut g, kind)).collect();
            let node = node_of(&lights);
            let packed = PackedNode::new(&node);
            let bound = receiver.bound(kind, &packed);
            prop_assert!(!bound.is_nan() && bound >= 0.0);
            // Two nodes bounded together in SIMD lanes: the same bits as one at a time.
            let other = PackedNode::new(&node_of(&[light(&mut g, kind)]));
            let pair = receiver.bound_pair(kind, &[packed, other]);
            prop_assert_eq!(pair.map(f32::to_bits), [bound.to_bits(), receiver.bound(kind, &other).to_bits()]);
            let reference = cluster_bound(kind, &general, &node);
            prop_assert!(
                (bound - reference).abs() <= 1e-4 * reference || bound == reference,
                "{kind:?} {:?}: point bound {bound} against general {reference}", material.lobe
            );
            let exact = exact_sum(kind, &material, (x, n, wo), &lights);
            if exact.is_finite() {
                prop_assert!(exact <= bound as f64 * (1.0 + SLACK as f64), "{kind:?} {:?}: sum {exact} > bound {bound}", material.lobe);
            }
        }

        /// Multidimensional lightcuts' pair bound: the gather cluster's strength times the
        /// light cluster's bound over the cluster's box, cones and largest reflectance is at
        /// least the sum over every (gather point, light) pair of S_j * M * G * I.
        #[test]
        fn pair_bound_is_conservative_for_the_sum_over_pairs(seed in any::<u64>()) {
            let mut g = Gen::new(seed);
            let kind = kind_of(g.0.next_u64());
            let material = g.material();
            let (ncone, vcone) = (g.cone(), g.cone());
            let gathers: Vec<(Vec3, Vec3, Vec3, f32, Vec3)> = (0..1 + g.0.below(5))
                .map(|_| {
                    let (x, n, wo) = (g.point(), g.in_cone(ncone), g.in_cone(vcone));
                    let kd = material.kd * Vec3::new(g.f(), g.f(), g.f());
                    (x, n, wo, 10f32.powf(g.f() * 4.0 - 3.0), kd)
                })
                .collect();
            let receiver = Receiver {
                bbox: gathers.iter().fold(Aabb::EMPTY, |b, p| b.union(Aabb::point(p.0))),
                normal: ncone,
                view: vcone,
                material: &material,
                kd: gathers.iter().fold(Vec3::ZERO, |k, p| k.max(p.4)),
            };
            let strength: f32 = gathers.iter().map(|p| p.3).sum();
            let lights: Vec<_> = (0..1 + g.0.below(5)).map(|_| light(&mut g, kind)).collect();
            let node = node_of(&lights);
            let bound = strength * cluster_bound(kind, &receiver, &node);
            prop_assert!(!bound.is_nan() && bound >= 0.0);
            let mut exact = 0.0f64;
            for &(x, n, wo, s, kd) in &gathers {
                for l in &lights {
                    let (d, geo) = exact_g(kind, x, l);
                    if d == Vec3::ZERO { continue; }
                    let wi = d.normalize();
                    let m = material.brdf(kd, n, wi, wo) * n.dot(wi).max(0.0);
                    exact += (s * luminance(m * l.2) * geo) as f64;
                }
            }
            if exact.is_finite() {
                prop_assert!(exact <= bound as f64 * (1.0 + SLACK as f64), "{kind:?} {:?}: sum {exact} > bound {bound}", material.lobe);
            }
        }

        /// A medium's scattering points (`ShadingPoint::in_medium`: the volume material, kd
        /// = pi sigma_s / (4 pi), no cosine) as one point and as a gather cluster with the
        /// whole sphere for normals: both bounds are at least the exact single-scattering sum
        /// S_j * sigma_s / (4 pi) * G * I * T over every pair, T in (0, 1] the medium's
        /// transmittance, and the point bound equals the general one.
        #[test]
        fn volume_bounds_are_conservative_for_single_scattering(seed in any::<u64>()) {
            let mut g = Gen::new(seed);
            let kind = kind_of(g.0.next_u64());
            let material = &crate::scene::VOLUME_MATERIAL;
            let sphere = Cone { axis: g.unit(), half_angle: std::f32::consts::PI };
            let points: Vec<(Vec3, Vec3, f32, Vec3)> = (0..1 + g.0.below(5))
                .map(|_| {
                    let sigma_s = Vec3::new(g.f(), g.f(), g.f()) * 10f32.powf(g.f() * 4.0 - 3.0);
                    (g.point(), g.unit(), 10f32.powf(g.f() * 4.0 - 3.0), sigma_s)
                })
                .collect();
            let kd = |sigma_s: Vec3| sigma_s * (std::f32::consts::PI * crate::scene::ISOTROPIC_PHASE);
            let receiver = Receiver {
                bbox: points.iter().fold(Aabb::EMPTY, |b, p| b.union(Aabb::point(p.0))),
                normal: sphere,
                view: points.iter().skip(1).fold(Cone::of(points[0].1), |c, p| c.union(Cone::of(p.1))),
                material,
                kd: points.iter().fold(Vec3::ZERO, |k, p| k.max(kd(p.3))),
            };
            let strength: f32 = points.iter().map(|p| p.2).sum();
            let lights: Vec<_> = (0..1 + g.0.below(5)).map(|_| light(&mut g, kind)).collect();
            let node = node_of(&lights);
            let bound = strength * cluster_bound(kind, &receiver, &node);
            prop_assert!(!bound.is_nan() && bound >= 0.0);
            let single = |&(x, _, s, sigma_s): &(Vec3, Vec3, f32, Vec3), g: &mut Gen| {
                let mut sum = 0.0f64;
                for l in &lights {
                    let (d, geo) = exact_g(kind, x, l);
                    if d == Vec3::ZERO { continue; }
                    let transmittance = 1.0 - g.f() * 0.999;
                    let m = sigma_s * crate::scene::ISOTROPIC_PHASE * transmittance;
                    sum += (s * luminance(m * l.2) * geo) as f64;
                }
                sum
            };
            let exact: f64 = points.iter().map(|p| single(p, &mut g)).sum();
            if exact.is_finite() {
                prop_assert!(exact <= bound as f64 * (1.0 + SLACK as f64), "{kind:?}: cluster sum {exact} > bound {bound}");
            }
            // One scattering point, as the per-point cut bounds it.
            let p = points[0];
            let point = PointReceiver::new(p.0, Vec3::ZERO, p.1, material, kd(p.3), true);
            let packed = PackedNode::new(&node);
            let at_point = point.bound(kind, &packed);
            let general = Receiver { bbox: Aabb::point(p.0), normal: sphere, view: Cone::of(p.1), material, kd: kd(p.3) };
            let reference = cluster_bound(kind, &general, &node);
            prop_assert!(
                (at_point - reference).abs() <= 1e-4 * reference || at_point == reference,
                "{kind:?}: point bound {at_point} against general {reference}"
            );
            let exact = single(&(p.0, p.1, 1.0, p.3), &mut g);
            if exact.is_finite() {
                prop_assert!(exact <= at_point as f64 * (1.0 + SLACK as f64), "{kind:?}: point sum {exact} > bound {at_point}");
            }
        }
    }
}
