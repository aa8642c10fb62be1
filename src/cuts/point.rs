//! The cluster bound at one shading point, over [`PackedNode`]s: the bound of
//! [`cluster_bound`](super::cluster_bound) for a receiver that is a single point, with the
//! point's frames computed once per cut instead of once per bound (Walter et al. 2005,
//! section 4.2; notes section 2). The property tests in `bounds.rs` check it against the
//! exact sum and against the general bound.

use std::f32::consts::FRAC_1_PI;

use glam::Vec3;

use super::bounds::{ConeFrame, Receiver, material_bound};
use super::packed::PackedNode;
use crate::color::luminance;
use crate::lighttree::LightKind;
use crate::math::{Aabb, Cone};
use crate::scene::{Lobe, Material};

/// A shading point as the cut's bounds see it.
#[derive(Clone, Copy, Debug)]
pub struct PointReceiver<'a> {
    /// The point as a general receiver (for the Ward lobe's bound, which has no fast path).
    receiver: Receiver<'a>,
    /// Position.
    p: Vec3,
    /// The frame of the normal.
    normal: ConeFrame,
    /// The frame of the mirror direction of the view about the normal (Phong lobes).
    mirror: Option<ConeFrame>,
}

impl<'a> PointReceiver<'a> {
    /// The shading point at `p` with unit normal `n` and unit direction `wo` toward the
    /// viewer, of `material` with diffuse reflectance `kd` (texture applied).
    pub fn new(p: Vec3, n: Vec3, wo: Vec3, material: &'a Material, kd: Vec3) -> PointReceiver<'a> {
        let mirror = match material.lobe {
            Lobe::Phong { .. } => {
                let m = (2.0 * n.dot(wo) * n - wo).normalize_or_zero();
                (m != Vec3::ZERO).then(|| ConeFrame::new(Cone::of(m)))
            }
            _ => None,
        };
        PointReceiver {
            receiver: Receiver::point(p, n, wo, material, kd),
            p,
            normal: ConeFrame::new(Cone::of(n)),
            mirror,
        }
    }

    /// The cluster's error bound M_ub * G_ub * I (luminance) at this point; 0 when the
    /// cluster cannot contribute. Equal to [`cluster_bound`](super::cluster_bound) of the
    /// same node to float rounding.
    pub fn bound(&self, kind: LightKind, node: &PackedNode) -> f32 {
        let p = self.p;
        let g = match kind {
            LightKind::Directional => 1.0,
            LightKind::Omni => {
                let d2 = distance_squared(p, node.bbox);
                if d2 > 0.0 { 1.0 / d2 } else { f32::INFINITY }
            }
            LightKind::Oriented => {
                // The emitters' cosine toward the point: directions from the box to p.
                let cos = if node.bbox.contains(p) {
                    1.0
                } else {
                    let from = p - node.centre;
                    let eps = (from.abs() + node.half).max_element() * 8.0 * f32::EPSILON;
                    node.cone
                        .cos_bound(node.cone.rotate(from), node.cone_half, eps)
                };
                if cos == 0.0 {
                    return 0.0;
                }
                let d2 = distance_squared(p, node.bbox).max(node.clamp_distance_squared);
                if d2 > 0.0 { cos / d2 } else { f32::INFINITY }
            }
        };
        if g == 0.0 {
            return 0.0;
        }
        let m = self.material_bound(kind, node);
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

    /// Upper bound of M over the directions from the point toward the node's lights.
    fn material_bound(&self, kind: LightKind, node: &PackedNode) -> Vec3 {
        let (centre, inside) = match kind {
            LightKind::Omni | LightKind::Oriented => {
                (node.centre - self.p, node.bbox.contains(self.p))
            }
            // Toward a directional light: the opposite of its travel direction.
            LightKind::Directional => (-node.centre, node.bbox.contains(Vec3::ZERO)),
        };
        let material = self.receiver.material;
        if let Lobe::Ward { .. } = material.lobe {
            let toward = match kind {
                LightKind::Omni | LightKind::Oriented => node.bbox.minus(Aabb::point(self.p)),
                LightKind::Directional => Aabb {
                    min: -node.bbox.max,
                    max: -node.bbox.min,
                },
            };
            return material_bound(&self.receiver, toward);
        }
        let eps = (centre.abs() + node.half).max_element() * 8.0 * f32::EPSILON;
        let cos_in = |frame: &ConeFrame| {
            if inside {
                1.0
            } else {
                frame.cos_bound(frame.rotate(centre), frame.rotate_half(node.half), eps)
            }
        };
        let cos_i = cos_in(&self.normal);
        if cos_i == 0.0 {
            return Vec3::ZERO;
        }
        let diffuse = self.receiver.kd * (cos_i * FRAC_1_PI);
        match material.lobe {
            Lobe::Phong { ks, exponent } => {
                let norm = (exponent + 2.0) * (0.5 * FRAC_1_PI);
                match &self.mirror {
                    Some(mirror) => diffuse + ks * (norm * cos_in(mirror).powf(exponent) * cos_i),
                    None => diffuse + ks * (norm * cos_i),
                }
            }
            Lobe::None | Lobe::Ward { .. } => diffuse,
        }
    }
}

/// Squared distance from `p` to the box `b` (0 inside it).
fn distance_squared(p: Vec3, b: Aabb) -> f32 {
    let gap = (b.min - p).max(p - b.max).max(Vec3::ZERO);
    gap.length_squared()
}
