//! The cluster bound at one shading point, over [`PackedNode`]s: the bound of
//! [`cluster_bound`](super::cluster_bound) for a receiver that is a single point, with the
//! point's frames computed once per cut instead of once per bound (Walter et al. 2005,
//! section 4.2; notes section 2). The property tests in `bounds.rs` check it against the
//! exact sum and against the general bound.

use std::f32::consts::{FRAC_1_PI, PI};

use glam::{Mat3A, Vec3, Vec3A};

use super::bounds::{ConeFrame, Receiver, cos_bounds4, unit_box};
use super::packed::PackedNode;
use super::portal_cones::PortalCones;
use crate::color::luminance;
use crate::lighttree::LightKind;
use crate::math::{Aabb, Cone, exp_or_zero};
use crate::scene::{Lobe, Material, Portals};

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
    /// A scattering point in a medium: a diffuse receiver whose cosine is 1 toward every
    /// light (`ShadingPoint::in_medium`), bounded as if every node held the point.
    volume: bool,
    /// The scene's portals from the point, if it has any: a directional cluster whose
    /// directions meet none of them is bounded by 0.
    portals: Option<PortalCones>,
}

impl<'a> PointReceiver<'a> {
    /// The shading point at `p` with unit normal `n` and unit direction `wo` toward the
    /// viewer, of `material` with diffuse reflectance `kd` (texture applied); or, if
    /// `volume`, a scattering point of a medium (`n` unused, `material` diffuse); in a scene
    /// with `portals` (see [`PortalCones`]).
    pub fn new(
        p: Vec3,
        n: Vec3,
        wo: Vec3,
        material: &'a Material,
        kd: Vec3,
        volume: bool,
        portals: &Portals,
    ) -> PointReceiver<'a> {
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
            normal: frame(if volume { Vec3::Z } else { n }),
            mirror,
            ward,
            volume,
            portals: PortalCones::new(portals, p),
        }
    }

    /// The portals' cones from the point (one per group of portals), if the scene has
    /// portals.
    pub fn portal_cones(&self) -> Option<&PortalCones> {
        self.portals.as_ref()
    }

    /// The cluster's error bound M_ub * G_ub * I (luminance) at this point; 0 when the
    /// cluster cannot contribute. Equal to [`cluster_bound`](super::cluster_bound) of the
    /// same node to float rounding.
    pub fn bound(&self, kind: LightKind, node: &PackedNode) -> f32 {
        let l = self.lanes(kind, node);
        let emitter = l.cones[0].cos_bound(l.mid[0], l.half[0], l.eps[0]);
        let normal = l.cones[1].cos_bound(l.mid[1], l.half[1], l.eps[1]);
        self.combine(kind, node, emitter, normal)
    }

    /// [`bound`](Self::bound) of both children of a cluster, their four cosine bounds in the
    /// lanes of one SIMD vector: the same bits as two calls, at about the cost of one.
    pub fn bound_pair(&self, kind: LightKind, pair: &[PackedNode; 2]) -> [f32; 2] {
        let (a, b) = (self.lanes(kind, &pair[0]), self.lanes(kind, &pair[1]));
        let c = cos_bounds4(
            [a.cones[0], a.cones[1], b.cones[0], b.cones[1]],
            [a.mid[0], a.mid[1], b.mid[0], b.mid[1]],
            [a.half[0], a.half[1], b.half[0], b.half[1]],
            [a.eps[0], a.eps[1], b.eps[0], b.eps[1]],
        )
        .to_array();
        [
            self.combine(kind, &pair[0], c[0], c[1]),
            self.combine(kind, &pair[1], c[2], c[3]),
        ]
    }

    /// The two cosine bounds of a node, as boxes to hand to [`ConeFrame::cos_bound`]: the
    /// emitters' cone over the directions from the node's box to the point (oriented lights;
    /// for the other types a copy of the second, unused), and the point's normal over the
    /// directions toward the node's lights.
    fn lanes<'s>(&'s self, kind: LightKind, node: &'s PackedNode) -> Lanes<'s> {
        let (normal, normal_abs) = &self.normal;
        let toward = self.toward_centre(kind, node);
        let material = (
            normal,
            normal.rotate(toward),
            *normal_abs * node.half,
            eps(toward, node.half),
        );
        let emitter = if kind == LightKind::Oriented {
            let from = self.p - node.centre;
            (
                &node.cone,
                node.cone.rotate(from),
                node.cone_half,
                eps(from, node.half),
            )
        } else {
            material
        };
        Lanes {
            cones: [emitter.0, material.0],
            mid: [emitter.1, material.1],
            half: [emitter.2, material.2],
            eps: [emitter.3, material.3],
        }
    }

    /// The centre of the box of directions toward the node's lights (unnormalised for
    /// positional lights; for directional ones, the negated travel directions).
    fn toward_centre(&self, kind: LightKind, node: &PackedNode) -> Vec3A {
        match kind {
            LightKind::Omni | LightKind::Oriented => node.centre - self.p,
            LightKind::Directional => -node.centre,
        }
    }

    /// Whether the box of directions toward the node's lights holds the zero vector (every
    /// direction).
    fn inside(&self, kind: LightKind, node: &PackedNode) -> bool {
        match kind {
            LightKind::Omni | LightKind::Oriented => node.contains(self.p),
            LightKind::Directional => node.contains(Vec3A::ZERO),
        }
    }

    /// Whether the node's lights are directional and their directions meet none of the
    /// portals' cones from the point: every one of them is blocked here (bound 0).
    pub fn outside_portals(&self, kind: LightKind, node: &PackedNode) -> bool {
        kind == LightKind::Directional
            && self
                .portals
                .as_ref()
                .is_some_and(|cones| !cones.may_pass(-node.centre, node.half))
    }

    /// The bound from the node's two cosine bounds (see [`lanes`](Self::lanes)).
    fn combine(&self, kind: LightKind, node: &PackedNode, emitter: f32, normal: f32) -> f32 {
        let p = self.p;
        let g = match kind {
            LightKind::Directional if self.outside_portals(kind, node) => return 0.0,
            LightKind::Directional => 1.0,
            LightKind::Omni => {
                let d2 = node.distance_squared(p);
                if d2 > 0.0 { 1.0 / d2 } else { f32::INFINITY }
            }
            LightKind::Oriented => {
                // The emitters' cosine toward the point: directions from the box to p.
                let cos = if node.contains(p) { 1.0 } else { emitter };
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
        // Inside the node's box every direction is possible: the cosine's bound is 1, as it
        // always is for a point in a medium.
        let inside = self.volume || self.inside(kind, node);
        let m = self.material_bound(kind, node, if inside { 1.0 } else { normal }, inside);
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

    /// Upper bound of M over the directions from the point toward the node's lights, given
    /// the bound `cos_i` of the cosine to the normal over them.
    fn material_bound(
        &self,
        kind: LightKind,
        node: &PackedNode,
        cos_i: f32,
        inside: bool,
    ) -> Vec3A {
        let material = self.receiver.material;
        let centre = self.toward_centre(kind, node);
        let cos_in = |(frame, abs): &(ConeFrame, Mat3A)| {
            if inside {
                1.0
            } else {
                frame.cos_bound(
                    frame.rotate(centre),
                    *abs * node.half,
                    eps(centre, node.half),
                )
            }
        };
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
                        exp_or_zero(-(1.0 - cos2) / (cos2 * alpha * alpha))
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

/// A node's two cosine bounds as boxes in their cones' frames: emitters, then normal.
struct Lanes<'s> {
    cones: [&'s ConeFrame; 2],
    mid: [Vec3A; 2],
    half: [Vec3A; 2],
    eps: [f32; 2],
}

/// The rounding error of rotating the box of centre `centre` and half-extent `half`: a few
/// float ulps of its largest coordinate (see `bounds::rotation_eps`).
fn eps(centre: Vec3A, half: Vec3A) -> f32 {
    (centre.abs() + half).max_element() * 8.0 * f32::EPSILON
}
