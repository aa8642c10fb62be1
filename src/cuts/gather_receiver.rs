//! The cluster bound at a gather cluster of multidimensional lightcuts (a box of points with
//! cones of normals and view directions) over [`PackedNode`]s: the bound of
//! [`cluster_bound`](super::cluster_bound), bit for bit, with what depends on the gather
//! cluster alone (the frames of its normals and of its Phong mirror directions, the Ward
//! lobe's view terms) computed once per cluster instead of once per pair, the light node's
//! frame read from its packed record, and a pair's cosine bounds in the lanes of one SIMD
//! vector. The product cut bounds every pair it makes: with the general bound that was about
//! a third of mdlc's time on the Cornell box at 64 gather points per pixel (perf:
//! `ConeFrame::cos_bound_box` 17%, `geometric_bound` 9%, `material_bound` 6%).

use glam::{Mat3A, Vec3, Vec3A};

use super::bounds::{
    ConeFrame, Receiver, Views, cos_bounds4, covers_every_direction, geometric_from, rotation_eps,
};
use super::packed::PackedNode;
use crate::color::luminance;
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
        let bbox = node.bbox();
        let dirs = self.directions(kind, bbox);
        let abs = node.cone.abs_rotation();
        let lanes = [
            lane(&node.cone, &abs, dirs[0]),
            lane(&self.normal.0, &self.normal.1, dirs[1]),
            lane(&self.mirror.0, &self.mirror.1, dirs[1]),
            lane(&self.normal.0, &self.normal.1, dirs[1]),
        ];
        let c = cos_bounds4(
            [&node.cone, &self.normal.0, &self.mirror.0, &self.normal.0],
            [lanes[0].0, lanes[1].0, lanes[2].0, lanes[3].0],
            [lanes[0].1, lanes[1].1, lanes[2].1, lanes[3].1],
            [lanes[0].2, lanes[1].2, lanes[2].2, lanes[3].2],
        )
        .to_array();
        self.finish(kind, node, bbox, dirs, [c[0], c[1], c[2]])
    }

    /// The boxes the cosine bounds range over, as `bounds::cluster_bound` makes them: the
    /// directions from the lights of `node` (its box `bbox`) to the receiver (the emitters'
    /// cosine), and toward the lights (the receiver's).
    #[inline(always)]
    fn directions(&self, kind: LightKind, bbox: Aabb) -> [Aabb; 2] {
        let r = &self.receiver;
        let toward = match kind {
            LightKind::Omni | LightKind::Oriented => bbox.minus(r.bbox),
            LightKind::Directional => Aabb {
                min: -bbox.max,
                max: -bbox.min,
            },
        };
        [r.bbox.minus(bbox), toward]
    }

    /// The bound from the node's box `bbox`, the boxes of [`directions`](Self::directions)
    /// and the cosine bounds over them of the emitters, the normals and the mirror
    /// directions (each as `ConeFrame::cos_bound_box` gives it).
    #[inline(always)]
    fn finish(
        &self,
        kind: LightKind,
        node: &PackedNode,
        bbox: Aabb,
        [from, toward]: [Aabb; 2],
        [emitter, normal, mirror]: [f32; 3],
    ) -> f32 {
        let r = &self.receiver;
        // `bounds::cos_bound`: 1 where the box may hold every direction.
        let cos = |c: f32, v: Aabb| if covers_every_direction(v) { 1.0 } else { c };
        let g = geometric_from(
            kind,
            cos(emitter, from),
            r.bbox.distance_squared(bbox),
            node.clamp_distance_squared,
        );
        if g == 0.0 {
            return 0.0;
        }
        let m = self.views.material_bound(
            r,
            &self.normal.0,
            toward,
            cos(normal, toward),
            cos(mirror, toward),
        );
        // A channel without intensity contributes nothing, even where M has no finite bound.
        let intensity = Vec3::from(node.intensity);
        let mi = Vec3::select(intensity.cmpgt(Vec3::ZERO), m * intensity, Vec3::ZERO);
        if mi.max_element() == 0.0 {
            return 0.0;
        }
        luminance(mi) * g
    }
}

/// The box `v` in the frame `frame` (`abs` the magnitudes of its rotation), as
/// `ConeFrame::cos_bound_box` rotates it: centre, half-extent and rounding allowance.
#[inline(always)]
fn lane(frame: &ConeFrame, abs: &Mat3A, v: Aabb) -> (Vec3A, Vec3A, f32) {
    let (c, h) = (v.centre(), (v.max - v.min) * 0.5);
    (
        frame.rotate(c.into()),
        *abs * Vec3A::from(h),
        rotation_eps(v),
    )
}
