//! The importance of a light cluster at a receiver, the quantity the descents choose by
//! (the formula is in the parent module's documentation), computed for four nodes at once
//! in the lanes of SIMD vectors, from the nodes' receiver-independent parts packed two
//! siblings to a record.

use glam::{Vec3, Vec4};

use crate::color::luminance;
use crate::lights::LightKind;
use crate::lighttree::tree::Node;

/// Relative growth of a cluster's bounding sphere's squared radius, so that float rounding in
/// the angles never makes a cluster that can contribute look as if it cannot.
pub(super) const SPHERE_PAD: f32 = 1e-4;

/// [`SamplingNode::next`] of a leaf: this bit and the light's index.
pub(super) const LEAF: u32 = 1 << 31;

/// What the importance of one node needs, receiver-independent parts computed once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct SamplingNode {
    /// The centre of the box of positions; for directional lights the negated centre of the
    /// box of travel directions (the direction toward the lights, seen from the origin).
    pub(super) centre: Vec3,
    /// The radius of the bounding sphere, half the box's diagonal, padded by [`SPHERE_PAD`].
    pub(super) radius: f32,
    /// The axis of the cone of normals (oriented lights).
    pub(super) axis: Vec3,
    /// Sine of the cone's half-angle.
    pub(super) sin_o: f32,
    /// Cosine of the cone's half-angle.
    pub(super) cos_o: f32,
    /// Luminance of the total intensity, at least 0.
    pub(super) intensity: f32,
    /// The smallest squared distance the importance divides by: the sphere's squared radius
    /// (unpadded) and the clamp distance squared, whichever is larger.
    pub(super) d2_min: f32,
    /// A cluster: the index of its children's pair; a leaf: [`LEAF`] | its light's index.
    pub(super) next: u32,
}

impl SamplingNode {
    /// A node of no intensity (importance 0 everywhere): the empty second lane of a root.
    pub(super) const EMPTY: SamplingNode = SamplingNode {
        centre: Vec3::ZERO,
        radius: 0.0,
        axis: Vec3::Z,
        sin_o: 0.0,
        cos_o: 1.0,
        intensity: 0.0,
        d2_min: 0.0,
        next: LEAF,
    };

    /// The sampling form of `node` of a tree of `kind` lights, `next` as [`Self::next`].
    pub(super) fn new(kind: LightKind, node: &Node, next: u32) -> SamplingNode {
        let centre = node.bbox.centre();
        let r2 = 0.25 * node.bbox.diagonal_squared();
        let (sin_o, cos_o) = node.cone.half_angle.sin_cos();
        SamplingNode {
            centre: match kind {
                LightKind::Directional => -centre,
                LightKind::Omni | LightKind::Oriented => centre,
            },
            radius: (r2 * (1.0 + SPHERE_PAD)).sqrt(),
            axis: node.cone.axis,
            sin_o,
            cos_o,
            intensity: luminance(node.intensity).max(0.0),
            d2_min: r2.max(node.clamp_distance_squared),
            next,
        }
    }
}

/// Two sibling nodes in structure-of-arrays form, lane 0 the first child and lane 1 the
/// second, so that the two importances of a step of a descent are computed side by side
/// (the compiler puts the lanes in one SIMD register) from one 96-byte record.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub(super) struct Pair {
    /// [`SamplingNode::centre`]'s x, y and z.
    pub(super) centre: [[f32; 2]; 3],
    /// [`SamplingNode::axis`]'s x, y and z.
    pub(super) axis: [[f32; 2]; 3],
    pub(super) radius: [f32; 2],
    pub(super) sin_o: [f32; 2],
    pub(super) cos_o: [f32; 2],
    pub(super) intensity: [f32; 2],
    pub(super) d2_min: [f32; 2],
    pub(super) next: [u32; 2],
}

impl Pair {
    pub(super) fn new(nodes: [SamplingNode; 2]) -> Pair {
        let lanes = |f: fn(&SamplingNode) -> f32| nodes.map(|n| f(&n));
        Pair {
            centre: [
                lanes(|n| n.centre.x),
                lanes(|n| n.centre.y),
                lanes(|n| n.centre.z),
            ],
            axis: [
                lanes(|n| n.axis.x),
                lanes(|n| n.axis.y),
                lanes(|n| n.axis.z),
            ],
            radius: lanes(|n| n.radius),
            sin_o: lanes(|n| n.sin_o),
            cos_o: lanes(|n| n.cos_o),
            intensity: lanes(|n| n.intensity),
            d2_min: lanes(|n| n.d2_min),
            next: nodes.map(|n| n.next),
        }
    }
}

/// The importances of the four nodes of `pairs` (both children of each) of a tree of `kind`
/// lights at the receiver at `p` with unit normal `n` (turned to the viewer), each as a
/// fraction: numerators and (positive) denominators in f64, in the order of the pairs and
/// their children. The module documentation gives the formula; 0 only when no light of the
/// cluster can light the point. The four nodes are the four lanes of SIMD vectors; inlined
/// into the descent, where `kind` is a constant.
///
/// The same angles as pbrt-v4's `LightBounds::Importance`, without normalising a direction:
/// with t the vector from p to the centre, L = |t|^2 and d = sqrt(L), every sine and cosine
/// is a length over d (sin_b = r / d, cos_b = sqrt(L - r^2) / d, cos_i = n.t / d,
/// sin_i = sqrt(L - (n.t)^2) / d, and so on), so a cosine lowered by theta_b,
/// cos_a cos_b + sin_a sin_b, is a length over L. What a node costs is then four square roots
/// (two for omni and directional lights: d is needed only against the cone's cosine) and no
/// division; the fractions are kept unreduced, as the choice between two siblings needs only
/// the ratio of their importances ([`weights`]), and multiplied out in f64, where products
/// of f32 can neither overflow nor underflow.
#[inline(always)]
pub(super) fn importances(
    kind: LightKind,
    p: Vec3,
    n: Vec3,
    pairs: [&Pair; 2],
) -> ([f64; 4], [f64; 4]) {
    let [a, b] = pairs;
    let lanes = |f: fn(&Pair) -> [f32; 2]| {
        let (a, b) = (f(a), f(b));
        Vec4::new(a[0], a[1], b[0], b[1])
    };
    let (cx, cy, cz) = (
        lanes(|q| q.centre[0]),
        lanes(|q| q.centre[1]),
        lanes(|q| q.centre[2]),
    );
    // From the point toward the cluster's centre.
    let (tx, ty, tz) = match kind {
        LightKind::Directional => (cx, cy, cz),
        LightKind::Omni | LightKind::Oriented => (cx - p.x, cy - p.y, cz - p.z),
    };
    let l = tx * tx + ty * ty + tz * tz;
    // Denominators are at least the smallest normal f32, so that a node's fraction is never
    // 0 / 0 (products of three of them stay normal in f64).
    let l_den = l.max(Vec4::splat(f32::MIN_POSITIVE));
    let r = lanes(|q| q.radius);
    let r2 = r * r;
    // Inside the sphere theta_b covers every direction: both cosines are 1.
    let inside = r2.cmpgt(Vec4::ZERO) & l.cmple(r2);
    // d cos_b and d sin_i.
    let x = tx * n.x + ty * n.y + tz * n.z;
    let b = (l - r2).max(Vec4::ZERO).sqrt();
    let xs = (l - x * x).max(Vec4::ZERO).sqrt();
    // The receiver's cosine lowered by theta_b (pbrt-v4's `CosSubClamped`: 1 when
    // theta_i <= theta_b), times L. A receiver without a normal, a scattering point in a
    // medium (`ShadingPoint::in_medium`: its phase function is the same toward every
    // direction), has cosine 1.
    let clamped = if n == Vec3::ZERO {
        Vec4::ZERO.cmple(Vec4::ZERO)
    } else {
        inside | x.cmpgt(b)
    };
    let ci_num = Vec4::select(clamped, Vec4::ONE, (x * b + xs * r).max(Vec4::ZERO));
    let ci_den = Vec4::select(clamped, Vec4::ONE, l_den);
    let (cp_num, cp_den) = match kind {
        LightKind::Oriented => {
            // The emitters' cosine toward the point: the angle theta_w from the cone's axis
            // to the direction toward the point, lowered by the cone's half-angle theta_o
            // (1 when theta_w <= theta_o), then by theta_b; times L. A cosine emitter emits
            // up to 90 degrees: 0 past it.
            let (ax, ay, az) = (
                lanes(|q| q.axis[0]),
                lanes(|q| q.axis[1]),
                lanes(|q| q.axis[2]),
            );
            let (sin_o, cos_o) = (lanes(|q| q.sin_o), lanes(|q| q.cos_o));
            let y = -(tx * ax + ty * ay + tz * az);
            let ys = (l - y * y).max(Vec4::ZERO).sqrt();
            let d = l.sqrt();
            // d cos(theta_w - theta_o) and d sin(theta_w - theta_o).
            let cx = y * cos_o + ys * sin_o;
            let sx = ys * cos_o - y * sin_o;
            let clamped = inside | y.cmpgt(d * cos_o) | cx.cmpgt(b);
            (
                Vec4::select(clamped, Vec4::ONE, (cx * b + sx * r).max(Vec4::ZERO)),
                Vec4::select(clamped, Vec4::ONE, l_den),
            )
        }
        LightKind::Omni | LightKind::Directional => (Vec4::ONE, Vec4::ONE),
    };
    let d2 = match kind {
        LightKind::Directional => Vec4::ONE,
        LightKind::Omni | LightKind::Oriented => l_den.max(lanes(|q| q.d2_min)),
    };
    let f64s = |a: Vec4, b: Vec4, c: Vec4| (a.as_dvec4() * b.as_dvec4() * c.as_dvec4()).to_array();
    (
        f64s(lanes(|q| q.intensity), ci_num, cp_num),
        f64s(ci_den, cp_den, d2),
    )
}

/// The importance of `node` of a tree of `kind` lights at (`p`, `n`), as [`importances`]
/// gives it: luminous intensity times cosines over a squared distance (scene units).
pub(super) fn importance(kind: LightKind, p: Vec3, n: Vec3, node: &SamplingNode) -> f64 {
    let pair = Pair::new([*node, SamplingNode::EMPTY]);
    let (num, den) = importances(kind, p, n, [&pair; 2]);
    num[0] / den[0]
}

/// The weights of the siblings of pair `i` (0 or 1) of [`importances`]' fractions (`num`,
/// `den`): in the ratio of their importances, num_0 den_1 against num_1 den_0, without a
/// division.
#[inline(always)]
pub(super) fn weights((num, den): ([f64; 4], [f64; 4]), i: usize) -> [f64; 2] {
    let (a, b) = (2 * i, 2 * i + 1);
    [num[a] * den[b], num[b] * den[a]]
}
