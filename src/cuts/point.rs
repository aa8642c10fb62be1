//! The cluster bound at one shading point, over [`PackedNode`]s: the bound of
//! [`cluster_bound`](super::cluster_bound) for a receiver that is a single point, with the
//! point's frames computed once per cut instead of once per bound (Walter et al. 2005,
//! section 4.2; notes section 2). The property tests in `bounds.rs` check it against the
//! exact sum and against the general bound.

use std::f32::consts::{FRAC_1_PI, PI};

use glam::{Mat3A, Vec3, Vec3A};

use super::bounds::{ConeFrame, Receiver, unit_box};
use super::packed::PackedNode;
use crate::color::luminance;
use crate::lighttree::LightKind;
use crate::math::{Aabb, Cone};
use crate::scene::{Lobe, Material};

/// A shading point as the cut's bounds see it.
#[derive(Clone, Copy, Debug)]
pub struct PointReceiver<'a> {
    /// The point as a general receiver.
    receiver: Receiver<'a>,
    /// Position.
    p: Vec3A,
    /// Diffuse reflectance (texture applied).
    kd: Vec3A,
    /// The frame of the normal, and the magnitudes of its rotation.
    normal: (ConeFrame, Mat3A),
    /// The frame of the mirror direction of the view about the normal (Phong lobes), and the
    /// magnitudes of its rotation.
    mirror: Option<(ConeFrame, Mat3A)>,
    /// For a Ward lobe seen from above the surface: the view direction, and the factor
    /// 1 / (4 pi alpha^2 sqrt(cos_o)) of its bound.
    ward: Option<(Vec3A, f32)>,
}

impl<'a> PointReceiver<'a> {
    /// The shading point at `p` with unit normal `n` and unit direction `wo` toward the
    /// viewer, of `material` with diffuse reflectance `kd` (texture applied).
    pub fn new(p: Vec3, n: Vec3, wo: Vec3, material: &'a Material, kd: Vec3) -> PointReceiver<'a> {
        let frame = |axis: Vec3| {
            let f = ConeFrame::new(Cone::of(axis));
            (f, f.abs_rotation())
        };
        let mirror = match material.lobe {
            Lobe::Phong { .. } => {
                let m = (2.0 * n.dot(wo) * n - wo).normalize_or_zero();
                (m != Vec3::ZERO).then(|| frame(m))
            }
            _ => None,
        };
        let ward = match material.lobe {
            Lobe::Ward { alpha, .. } if n.dot(wo) > 0.0 => Some((
                wo.into(),
                1.0 / (4.0 * PI * alpha * alpha * n.dot(wo).sqrt()),
            )),
            _ => None,
        };
        PointReceiver {
            receiver: Receiver::point(p, n, wo, material, kd),
            p: p.into(),
            kd: kd.into(),
            normal: frame(n),
            mirror,
            ward,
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
                let d2 = node.distance_squared(p);
                if d2 > 0.0 { 1.0 / d2 } else { f32::INFINITY }
            }
            LightKind::Oriented => {
                // The emitters' cosine toward the point: directions from the box to p.
                let cos = if node.contains(p) {
                    1.0
                } else {
                    let from = p - node.centre;
                    node.cone.cos_bound(
                        node.cone.rotate(from),
                        node.cone_half,
                        eps(from, node.half),
                    )
                };
                if cos == 0.0 {
                    return 0.0;
                }
                let d2 = node.distance_squared(p).max(node.clamp_distance_squared);
                if d2 > 0.0 { cos / d2 } else { f32::INFINITY }
            }
        };
        if g == 0.0 {
            return 0.0;
        }
        let m = self.material_bound(kind, node);
        // A channel without intensity contributes nothing, even where M has no finite bound.
        let mi = Vec3A::select(
            node.intensity.cmpgt(Vec3A::ZERO),
            m * node.intensity,
            Vec3A::ZERO,
        );
        if mi.max_element() == 0.0 {
            return 0.0;
        }
        luminance(mi.into()) * g
    }

    /// Upper bound of M over the directions from the point toward the node's lights.
    fn material_bound(&self, kind: LightKind, node: &PackedNode) -> Vec3A {
        let (centre, inside) = match kind {
            LightKind::Omni | LightKind::Oriented => (node.centre - self.p, node.contains(self.p)),
            // Toward a directional light: the opposite of its travel direction.
            LightKind::Directional => (-node.centre, node.contains(Vec3A::ZERO)),
        };
        let material = self.receiver.material;
        let eps = eps(centre, node.half);
        let cos_in = |(frame, abs): &(ConeFrame, Mat3A)| {
            if inside {
                1.0
            } else {
                frame.cos_bound(frame.rotate(centre), *abs * node.half, eps)
            }
        };
        let cos_i = cos_in(&self.normal);
        if cos_i == 0.0 {
            return Vec3A::ZERO;
        }
        let diffuse = self.kd * (cos_i * FRAC_1_PI);
        match material.lobe {
            Lobe::Phong { ks, exponent } => {
                let norm = (exponent + 2.0) * (0.5 * FRAC_1_PI);
                let ks = Vec3A::from(ks);
                match &self.mirror {
                    Some(mirror) => diffuse + ks * (norm * cos_in(mirror).powf(exponent) * cos_i),
                    None => diffuse + ks * (norm * cos_i),
                }
            }
            Lobe::Ward { ks, alpha } => match self.ward {
                // As `bounds::material_bound` with an exact view: half vectors are sums of a
                // unit w_i (in the unit box of the directions toward the node) and w_o.
                Some((wo, scale)) => {
                    let units = unit_box(self.toward(kind, node));
                    let halves = Aabb {
                        min: (Vec3A::from(units.min) + wo).into(),
                        max: (Vec3A::from(units.max) + wo).into(),
                    };
                    let cos_h = self.normal.0.cos_bound_box(halves);
                    let lobe = if cos_h <= 0.0 {
                        0.0
                    } else {
                        let cos2 = cos_h * cos_h;
                        (-(1.0 - cos2) / (cos2 * alpha * alpha)).exp()
                    };
                    diffuse + Vec3A::from(ks) * (lobe * cos_i.sqrt() * scale)
                }
                // No specular part for a view at or below the horizon.
                None => diffuse,
            },
            Lobe::None => diffuse,
        }
    }
}

impl PointReceiver<'_> {
    /// The box of directions from the point toward the node's lights (unnormalised for
    /// positional lights; for directional ones, the negated travel directions), exactly as
    /// the general bound makes it.
    fn toward(&self, kind: LightKind, node: &PackedNode) -> Aabb {
        let bbox = node.bbox();
        match kind {
            LightKind::Omni | LightKind::Oriented => bbox.minus(Aabb::point(self.p.into())),
            LightKind::Directional => Aabb {
                min: -bbox.max,
                max: -bbox.min,
            },
        }
    }
}

/// The rounding error of rotating the box of centre `centre` and half-extent `half`: a few
/// float ulps of its largest coordinate (see `bounds::rotation_eps`).
fn eps(centre: Vec3A, half: Vec3A) -> f32 {
    (centre.abs() + half).max_element() * 8.0 * f32::EPSILON
}
