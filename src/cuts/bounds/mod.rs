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
use crate::math::{Aabb, Cone, angle_between, exp_or_zero};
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

    /// The cone's half-angle, radians.
    pub fn half_angle(&self) -> f32 {
        self.half_angle
    }

    /// sin of the half-angle.
    pub fn sin(&self) -> f32 {
        self.sin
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
        if covers_every_direction(v) {
            return 1.0;
        }
        let (mid, half, eps) = self.box_in_frame(&self.abs_rotation(), v);
        self.cos_bound(mid, half, eps)
    }

    /// The box `v` in this frame as [`cos_bound`](Self::cos_bound) takes it: its centre
    /// rotated, its half-extent rotated by `abs` ([`abs_rotation`](Self::abs_rotation),
    /// passed in by a caller that keeps it), and the rotation's rounding allowance.
    pub fn box_in_frame(&self, abs: &Mat3A, v: Aabb) -> (Vec3A, Vec3A, f32) {
        let (c, h) = (v.centre(), (v.max - v.min) * 0.5);
        (
            self.rotate(c.into()),
            *abs * Vec3A::from(h),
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
/// Always inlined into its one caller (`PointReceiver::bound_pair`): called once per
/// refinement, its arguments (four cones, three arrays of four vectors) then stay in registers
/// instead of going through memory; when the compiler had stopped inlining it, the
/// `scaling` benchmark's renders at 20,000 lights were 2 to 3% slower (docs/benchmarks.md,
/// "Shadow-ray batches").
#[inline(always)]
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
    // Each lane's field, written out: `cones.map` left a call per lane in the loop.
    let lanes =
        |f: fn(&ConeFrame) -> f32| Vec4::new(f(cones[0]), f(cones[1]), f(cones[2]), f(cones[3]));
    let angle = lanes(|k| k.half_angle);
    let (cos, sin) = (lanes(|k| k.cos), lanes(|k| k.sin));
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
    if covers_every_direction(v) {
        return 1.0;
    }
    ConeFrame::new(axes).cos_bound_box(v)
}

/// Bounds, per component, of v / |v| over the box `v`: the box of the unit directions of
/// its vectors.
///
/// In the frame of +e_i or -e_i the box needs no rotation: its i-th coordinate is the third
/// axis (negated for -e_i) and the other two are the lateral ones, so that the largest i-th
/// component is `max_signed_cos` of the box with e_i as its axis, and the smallest the
/// negated one with -e_i. The three axes go in the lanes of one SIMD vector, each lane by the
/// operations of `max_signed_cos` in its order (the same bits): the Ward lobe's bound takes
/// this box for every cluster it bounds.
pub fn unit_box(v: Aabb) -> Aabb {
    if covers_every_direction(v) {
        return Aabb {
            min: Vec3::splat(-1.0),
            max: Vec3::ONE,
        };
    }
    let (lo, hi) = (v.min, v.max);
    // Lane i: the lateral axes j = i + 1 and k = i + 2 (mod 3), the fourth lane unused.
    let lateral = |c: Vec3, shift: usize| {
        Vec4::new(c[shift % 3], c[(1 + shift) % 3], c[(2 + shift) % 3], 0.0)
    };
    let (lx, hx) = (lateral(lo, 1), lateral(hi, 1));
    let (ly, hy) = (lateral(lo, 2), lateral(hi, 2));
    let zero = Vec4::ZERO;
    // Per lateral axis the smallest |x| over the box (0 where it holds 0) and the largest.
    let (min_x, max_x) = (lx.max(-hx).max(zero), lx.abs().max(hx.abs()));
    let (min_y, max_y) = (ly.max(-hy).max(zero), ly.abs().max(hy.abs()));
    let cos = |z: Vec4| {
        let positive = z.cmpgt(zero);
        let (x, y) = (
            Vec4::select(positive, min_x, max_x),
            Vec4::select(positive, min_y, max_y),
        );
        let len = (z * z + (x * x + y * y)).sqrt();
        Vec4::select(
            len.cmpgt(zero),
            (z / len).clamp(-Vec4::ONE, Vec4::ONE),
            Vec4::ONE,
        )
    };
    let largest = cos(hi.extend(0.0));
    let smallest = -cos((-lo).extend(0.0));
    Aabb {
        min: smallest.truncate(),
        max: largest.truncate(),
    }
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
    let cos = match kind {
        LightKind::Oriented => cos_bound(node.cone, receiver.bbox.minus(node.bbox)),
        _ => 1.0,
    };
    geometric_from(
        kind,
        cos,
        receiver.bbox.distance_squared(node.bbox),
        node.clamp_distance_squared,
    )
}

/// [`geometric_bound`] from the bound `cos` of the emitters' cosine toward the receiver (read
/// for oriented lights only), the squared distance `d2` between the receiver and the
/// cluster's box and the cluster's smallest squared clamp distance.
pub(super) fn geometric_from(
    kind: LightKind,
    cos: f32,
    d2: f32,
    clamp_distance_squared: f32,
) -> f32 {
    match kind {
        LightKind::Directional => 1.0,
        LightKind::Omni => {
            if d2 > 0.0 {
                1.0 / d2
            } else {
                f32::INFINITY
            }
        }
        LightKind::Oriented => {
            if cos == 0.0 {
                return 0.0;
            }
            let d2 = d2.max(clamp_distance_squared);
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
    let views = Views::of(receiver);
    let cos_mirror = match views {
        Views::Phong(Some(mirror)) => cos_bound(mirror, toward),
        _ => 0.0,
    };
    views.material_bound(
        receiver,
        &ConeFrame::new(receiver.normal),
        toward,
        cos_i,
        cos_mirror,
    )
}

/// What the material bound takes from a receiver's normals and views alone, the same toward
/// every light (the product cut keeps it per gather cluster).
#[derive(Clone, Copy, Debug)]
pub(super) enum Views {
    /// A lobe with no specular part.
    Diffuse,
    /// A Phong lobe: the cone of its mirror directions, none where the mirror direction of the
    /// axes is degenerate.
    Phong(Option<Cone>),
    /// A Ward lobe.
    Ward {
        /// Whether the normal and the view are single directions.
        exact: bool,
        /// Lower bound of cos theta_o, the view's cosine to the normal.
        cos_o: f32,
        /// Box of the unit view directions.
        views: Aabb,
    },
}

impl Views {
    /// The views of `receiver`.
    pub(super) fn of(receiver: &Receiver) -> Views {
        let (normal, view) = (receiver.normal, receiver.view);
        match receiver.material.lobe {
            Lobe::None => Views::Diffuse,
            Lobe::Phong { .. } => {
                // The mirror direction of w_o about n turns by twice the normal's deviation
                // and by the view direction's.
                let (n, wo) = (normal.axis, view.axis);
                let mirror = (2.0 * n.dot(wo) * n - wo).normalize_or_zero();
                Views::Phong((mirror != Vec3::ZERO).then(|| Cone {
                    axis: mirror,
                    half_angle: (2.0 * normal.half_angle + view.half_angle).min(PI),
                }))
            }
            Lobe::Ward { .. } => {
                let exact = normal.half_angle == 0.0 && view.half_angle == 0.0;
                let view_angle =
                    (angle_between(normal.axis, view.axis) + normal.half_angle + view.half_angle)
                        .min(PI);
                Views::Ward {
                    exact,
                    cos_o: if exact {
                        normal.axis.dot(view.axis)
                    } else {
                        view_angle.cos()
                    },
                    // Half vectors are sums of a unit w_i and a unit w_o: bound them by a box.
                    views: if exact {
                        Aabb::point(view.axis)
                    } else {
                        cone_box(view)
                    },
                }
            }
        }
    }

    /// [`material_bound`] of `receiver` (whose views these are, `normal` the frame of its
    /// normals) over `toward`, given the cosine bounds over `toward` of its normals (`cos_i`)
    /// and of its mirror directions (`cos_mirror`, read for a Phong lobe with a mirror cone
    /// only).
    pub(super) fn material_bound(
        &self,
        receiver: &Receiver,
        normal: &ConeFrame,
        toward: Aabb,
        cos_i: f32,
        cos_mirror: f32,
    ) -> Vec3 {
        if cos_i == 0.0 {
            return Vec3::ZERO;
        }
        let diffuse = receiver.kd * (cos_i / PI);
        match (&receiver.material.lobe, *self) {
            (&Lobe::Phong { ks, exponent }, Views::Phong(mirror)) => match mirror {
                None => diffuse + ks * ((exponent + 2.0) / (2.0 * PI) * cos_i),
                Some(_) => {
                    diffuse
                        + ks * ((exponent + 2.0) / (2.0 * PI) * cos_mirror.powf(exponent) * cos_i)
                }
            },
            (
                &Lobe::Ward { ks, alpha },
                Views::Ward {
                    exact,
                    cos_o,
                    views,
                },
            ) => {
                // M_spec = ks exp(-tan^2 theta_h / a^2) sqrt(cos_i) / (4 pi a^2 sqrt(cos_o)).
                if cos_o <= 0.0 {
                    // The BRDF has no specular part for a view at or below the horizon; with
                    // cones of directions, a view that may be grazing has no finite bound.
                    return if exact { diffuse } else { Vec3::INFINITY };
                }
                let units = unit_box(toward);
                let halves = Aabb {
                    min: units.min + views.min,
                    max: units.max + views.max,
                };
                let cos_h = normal.cos_bound_box(halves);
                let lobe = if cos_h <= 0.0 {
                    0.0
                } else {
                    let cos2 = cos_h * cos_h;
                    exp_or_zero(-(1.0 - cos2) / (cos2 * alpha * alpha))
                };
                diffuse + ks * (lobe * cos_i.sqrt() / (4.0 * PI * alpha * alpha * cos_o.sqrt()))
            }
            _ => diffuse,
        }
    }
}

/// Whether the box `v` of directions holds the origin or is not finite: then its directions
/// may be every direction, and a cosine bound over it is 1 ([`cos_bound`]).
pub(super) fn covers_every_direction(v: Aabb) -> bool {
    v.contains(Vec3::ZERO) || !v.min.is_finite() || !v.max.is_finite()
}

/// The cluster's error bound M_ub * G_ub * I (luminance): what the cut selection compares
/// with the threshold; 0 when the cluster cannot contribute.
pub fn cluster_bound(kind: LightKind, receiver: &Receiver, node: &Node) -> f32 {
    let g = geometric_bound(kind, receiver, node);
    if g == 0.0 {
        return 0.0;
    }
    let m = material_bound(receiver, toward_lights(kind, receiver, node));
    weighted_bound(m, node.intensity, g)
}

/// The bound luminance(M I) G from the bounds `m` of M and `g` of G and the cluster's
/// intensity; 0 when nothing can contribute.
pub(super) fn weighted_bound(m: Vec3, intensity: Vec3, g: f32) -> f32 {
    // A channel without intensity contributes nothing, even where M has no finite bound.
    let mi = Vec3::select(intensity.cmpgt(Vec3::ZERO), m * intensity, Vec3::ZERO);
    if mi.max_element() == 0.0 {
        return 0.0;
    }
    luminance(mi) * g
}

#[cfg(test)]
mod tests;
