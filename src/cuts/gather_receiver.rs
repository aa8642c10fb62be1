//! The cluster bound at a gather cluster of multidimensional lightcuts (a box of points with
//! cones of normals and view directions) over [`PackedNode`]s: the bound of
//! [`cluster_bound`](super::cluster_bound), bit for bit, with what depends on the gather
//! cluster alone (the frames of its normals and of its Phong mirror directions, the Ward
//! lobe's view terms) computed once per cluster instead of once per pair, the light node's
//! frame read from its packed record, and a pair's cosine bounds in the lanes of one SIMD
//! vector. The product cut bounds every pair it makes: with the general bound that was about
//! a third of mdlc's time on the Cornell box at 64 gather points per pixel (perf:
//! `ConeFrame::cos_bound_box` 17%, `geometric_bound` 9%, `material_bound` 6%).

use glam::Mat3A;

use super::bounds::{
    ConeFrame, Receiver, Views, cos_bounds4, covers_every_direction, geometric_from, weighted_bound,
};
use super::packed::PackedNode;
use crate::lighttree::LightKind;
use crate::math::Aabb;

/// A gather cluster as the product cut's bounds see it.
#[derive(Clone, Copy, Debug)]
pub struct GatherReceiver<'a> {
    /// The cluster as a general receiver.
    receiver: Receiver<'a>,
    /// The frame of its normals, and the magnitudes of its rotation.
    normal: (ConeFrame, Mat3A),
    /// Its views as the material bound takes them.
    views: Views,
    /// The frame of its Phong mirror directions and its rotation's magnitudes (the normals'
    /// for other lobes and a degenerate mirror direction, whose lane is then unused).
    mirror: (ConeFrame, Mat3A),
}

impl<'a> GatherReceiver<'a> {
    /// The bounds' view of `receiver` (a gather cluster).
    pub fn new(receiver: &Receiver<'a>) -> GatherReceiver<'a> {
        let frame = |f: ConeFrame| (f, f.abs_rotation());
        let normal = frame(ConeFrame::new(receiver.normal));
        let views = Views::of(receiver);
        let mirror = match views {
            Views::Phong(Some(cone)) => frame(ConeFrame::new(cone)),
            _ => normal,
        };
        GatherReceiver {
            receiver: *receiver,
            normal,
            views,
            mirror,
        }
    }

    /// The frame of the cluster's normals.
    pub fn normals(&self) -> &ConeFrame {
        &self.normal.0
    }

    /// [`cluster_bound`](super::cluster_bound) of the packed `node` at this receiver, with
    /// the same bits: the emitters' cone over the directions from the node, the normals and
    /// the mirror directions over those toward it, each as `ConeFrame::cos_bound_box` gives
    /// it, in the lanes of one SIMD vector (the fourth repeats the second).
    pub fn bound(&self, kind: LightKind, node: &PackedNode) -> f32 {
        let r = &self.receiver;
        let bbox = node.bbox();
        // The boxes the cosine bounds range over, as `bounds::cluster_bound` makes them: the
        // directions from the lights to the receiver (the emitters' cosine), and toward the
        // lights (the receiver's).
        let from = r.bbox.minus(bbox);
        let toward = match kind {
            LightKind::Omni | LightKind::Oriented => bbox.minus(r.bbox),
            LightKind::Directional => Aabb {
                min: -bbox.max,
                max: -bbox.min,
            },
        };
        let (normal, normal_abs) = &self.normal;
        let (mirror, mirror_abs) = &self.mirror;
        let emitter = node.cone.box_in_frame(&node.cone.abs_rotation(), from);
        let normals = normal.box_in_frame(normal_abs, toward);
        let mirrors = mirror.box_in_frame(mirror_abs, toward);
        let lanes = [emitter, normals, mirrors, normals];
        let c = cos_bounds4(
            [&node.cone, normal, mirror, normal],
            lanes.map(|l| l.0),
            lanes.map(|l| l.1),
            lanes.map(|l| l.2),
        );
        // `bounds::cos_bound`: 1 where the box may hold every direction.
        let cos = |lane: f32, v: Aabb| if covers_every_direction(v) { 1.0 } else { lane };
        let g = geometric_from(
            kind,
            cos(c.x, from),
            r.bbox.distance_squared(bbox),
            node.clamp_distance_squared,
        );
        if g == 0.0 {
            return 0.0;
        }
        let m = self
            .views
            .material_bound(r, normal, toward, cos(c.y, toward), cos(c.z, toward));
        weighted_bound(m, node.intensity.into(), g)
    }
}
