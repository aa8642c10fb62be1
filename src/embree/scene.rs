//! A committed, immutable Embree scene of triangles, shared across rendering threads.

use std::sync::Arc;

use glam::Vec3;

use super::clock;
use super::device::Device;
use super::quads::{self, Pair};
use super::ray::{Hit, Ray, ShadowRay};
use super::sys;
use crate::error::{Error, Result};

/// Embree's "no geometry" id, `RTC_INVALID_GEOMETRY_ID` (a macro bindgen cannot translate).
const INVALID_ID: u32 = u32::MAX;

/// A committed triangle scene. The triangles go to Embree as quads where consecutive ones pair
/// up (in scenes of more than [`AUTO_PACKET_TRIANGLES`](super::AUTO_PACKET_TRIANGLES)
/// triangles) and as triangles otherwise; a hit is reported under the triangle's index in the
/// arrays given to `new`, with that triangle's own barycentrics.
pub struct Scene {
    pub(super) raw: sys::RTCScene,
    /// Triangles in the scene.
    pub(super) triangles: usize,
    /// For each Embree geometry id, what its primitives are in the scene's triangles.
    parts: Vec<Part>,
    /// Keeps the device alive for as long as the scene.
    _device: Arc<Device>,
}

/// The primitives of one Embree geometry.
enum Part {
    /// Triangles, by their scene indices.
    Triangles(Vec<u32>),
    /// Pairs of scene triangles, one quad each.
    Quads(Vec<Pair>),
}

impl Part {
    /// Whether it has no primitives (and so gets no geometry).
    fn is_empty(&self) -> bool {
        match self {
            Part::Triangles(ids) => ids.is_empty(),
            Part::Quads(pairs) => pairs.is_empty(),
        }
    }
}

// SAFETY: a committed Embree scene is immutable and Embree allows concurrent queries on it from
// any number of threads; we expose no call that modifies it after `new` returns.
unsafe impl Send for Scene {}
// SAFETY: as above: `&Scene` only reaches the thread-safe query calls.
unsafe impl Sync for Scene {}

impl Scene {
    /// Builds and commits a scene of `triangles` (indices into `positions`). Positions must be
    /// finite and indices in range (the scene loader checks both and reports the input line).
    ///
    /// `motion` is empty for a static scene, or holds each vertex's displacement over the
    /// shutter (scene units): vertex i is at `positions[i]` at shutter open (ray time 0) and
    /// moves linearly to `positions[i] + motion[i]` at close (ray time 1). The triangles with
    /// a moving vertex go into geometries of their own with two time steps (Embree
    /// interpolates linearly between them, `rtcSetGeometryTimeStepCount`), so that a static
    /// scene, and the static part of a moving one, pay nothing for motion.
    ///
    /// In a scene of more than [`AUTO_PACKET_TRIANGLES`](super::AUTO_PACKET_TRIANGLES)
    /// triangles, consecutive triangles that share an edge go to Embree as quads (Embree's
    /// packets are slower on quads, and smaller scenes trace in packets).
    pub fn new(
        device: Arc<Device>,
        positions: &[Vec3],
        triangles: &[[u32; 3]],
        motion: &[Vec3],
    ) -> Result<Scene> {
        let pair = triangles.len() > quads::PAIR_ABOVE_TRIANGLES;
        Scene::build(device, positions, triangles, motion, pair)
    }

    /// [`Scene::new`] with every triangle given to Embree as a triangle, whatever the
    /// scene's size: the BVH that the light trees' build targets were set against (issue
    /// 10), built beside the paired one by `cargo bench --bench builders`.
    pub fn unpaired(
        device: Arc<Device>,
        positions: &[Vec3],
        triangles: &[[u32; 3]],
        motion: &[Vec3],
    ) -> Result<Scene> {
        Scene::build(device, positions, triangles, motion, false)
    }

    /// [`Scene::new`], with triangles paired into quads where they can be if `pair`.
    fn build(
        device: Arc<Device>,
        positions: &[Vec3],
        triangles: &[[u32; 3]],
        motion: &[Vec3],
        pair: bool,
    ) -> Result<Scene> {
        if triangles
            .iter()
            .flatten()
            .any(|&i| i as usize >= positions.len())
        {
            return Err(Error::Internal("triangle index out of range".into()));
        }
        if !motion.is_empty() && motion.len() != positions.len() {
            return Err(Error::Internal("one displacement per vertex".into()));
        }
        let moves = |t: &[u32; 3]| {
            !motion.is_empty() && t.iter().any(|&i| motion[i as usize] != Vec3::ZERO)
        };
        let (moving, fixed): (Vec<u32>, Vec<u32>) =
            (0..triangles.len() as u32).partition(|&i| moves(&triangles[i as usize]));
        // SAFETY: `device.raw` is a live device.
        let raw = unsafe { sys::rtcNewScene(device.raw) };
        device.check("rtcNewScene")?;
        let mut scene = Scene {
            raw,
            triangles: triangles.len(),
            parts: Vec::new(),
            _device: device,
        };
        // SAFETY: `scene.raw` is a live scene of this device.
        unsafe {
            sys::rtcSetSceneFlags(scene.raw, sys::RTC_SCENE_FLAG_ROBUST);
            sys::rtcSetSceneBuildQuality(scene.raw, sys::RTC_BUILD_QUALITY_HIGH);
        }
        let closing: Vec<Vec3> = if moving.is_empty() {
            Vec::new()
        } else {
            positions.iter().zip(motion).map(|(p, d)| *p + *d).collect()
        };
        for (ids, closing) in [(fixed, &[][..]), (moving, &closing[..])] {
            let (pairs, single) = if pair {
                quads::pair(triangles, &ids)
            } else {
                (Vec::new(), ids)
            };
            for part in [Part::Quads(pairs), Part::Triangles(single)] {
                if part.is_empty() {
                    continue;
                }
                let id = scene.attach(positions, closing, &part, triangles)?;
                debug_assert_eq!(id as usize, scene.parts.len());
                scene.parts.push(part);
            }
        }
        // SAFETY: a live scene; after this call it is never modified again.
        unsafe { sys::rtcCommitScene(scene.raw) };
        scene._device.check("rtcCommitScene")?;
        Ok(scene)
    }

    /// Attaches `part` (its triangles' indices into `triangles`) to the uncommitted scene as
    /// one geometry of quads or triangles: static, or with a second time step at `closing`
    /// (the vertices at shutter close) when that is not empty. Returns its geometry id.
    fn attach(
        &self,
        positions: &[Vec3],
        closing: &[Vec3],
        part: &Part,
        triangles: &[[u32; 3]],
    ) -> Result<u32> {
        // Each primitive's vertices, flattened: four a quad, three a triangle.
        let (kind, format, corners, indices): (_, _, usize, Vec<u32>) = match part {
            Part::Quads(pairs) => (
                sys::RTC_GEOMETRY_TYPE_QUAD,
                sys::RTC_FORMAT_UINT4,
                4,
                pairs.iter().flat_map(|p| p.quad).collect(),
            ),
            Part::Triangles(ids) => (
                sys::RTC_GEOMETRY_TYPE_TRIANGLE,
                sys::RTC_FORMAT_UINT3,
                3,
                ids.iter().flat_map(|&i| triangles[i as usize]).collect(),
            ),
        };
        let device = &self._device;
        // SAFETY: a live device; the geometry is released below after attaching it.
        let geom = unsafe { sys::rtcNewGeometry(device.raw, kind) };
        device.check("rtcNewGeometry")?;
        let steps: &[&[Vec3]] = if closing.is_empty() {
            &[positions]
        } else {
            &[positions, closing]
        };
        // SAFETY: `geom` is a live, uncommitted geometry; Embree allocates each buffer (with
        // the padding it needs) for exactly the number of float3 / uint3 / uint4 items we ask
        // for, and we write exactly that many, through pointers it returned non-null. Slot k
        // of the vertex buffer is time step k (set before the buffers, as Embree requires).
        unsafe {
            sys::rtcSetGeometryTimeStepCount(geom, steps.len() as u32);
            for (slot, vertices) in steps.iter().enumerate() {
                let buffer = sys::rtcSetNewGeometryBuffer(
                    geom,
                    sys::RTC_BUFFER_TYPE_VERTEX,
                    slot as u32,
                    sys::RTC_FORMAT_FLOAT3,
                    12,
                    vertices.len(),
                ) as *mut [f32; 3];
                if buffer.is_null() {
                    sys::rtcReleaseGeometry(geom);
                    device.check("rtcSetNewGeometryBuffer")?;
                    return Err(Error::Embree("cannot allocate geometry buffers".into()));
                }
                for (i, p) in vertices.iter().enumerate() {
                    buffer.add(i).write(p.to_array());
                }
            }
            let buffer = sys::rtcSetNewGeometryBuffer(
                geom,
                sys::RTC_BUFFER_TYPE_INDEX,
                0,
                format,
                4 * corners,
                indices.len() / corners,
            ) as *mut u32;
            if buffer.is_null() {
                sys::rtcReleaseGeometry(geom);
                device.check("rtcSetNewGeometryBuffer")?;
                return Err(Error::Embree("cannot allocate geometry buffers".into()));
            }
            std::ptr::copy_nonoverlapping(indices.as_ptr(), buffer, indices.len());
            sys::rtcCommitGeometry(geom);
            let id = sys::rtcAttachGeometry(self.raw, geom);
            sys::rtcReleaseGeometry(geom);
            device.check("building the triangle geometry")?;
            Ok(id)
        }
    }

    /// Whether Embree reported an error since the scene was committed: the query calls
    /// return nothing, so errors raised during them (on any thread) are only seen here.
    /// Cheap; call it once after the queries of a render, not per ray.
    pub fn check_queries(&self) -> Result<()> {
        self._device.check("ray queries")
    }

    /// The closest hit of `ray` in `(0, inf)`, if any.
    pub fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let mut rayhit = sys::RTCRayHit {
            ray: raw_ray(ray.origin, ray.dir, f32::INFINITY, ray.time),
            hit: sys::RTCHit {
                geomID: INVALID_ID,
                primID: INVALID_ID,
                ..Default::default()
            },
        };
        #[cfg(not(embree4))]
        {
            let mut context = intersect_context();
            // SAFETY: a committed scene; `context` and `rayhit` are valid and properly aligned
            // (bindgen carries RTCRayHit's 16-byte alignment) for the duration of the call.
            unsafe { sys::rtcIntersect1(self.raw, &mut context, &mut rayhit) };
        }
        #[cfg(embree4)]
        {
            // SAFETY: a committed scene; `rayhit` is valid and aligned; null arguments mean
            // Embree's defaults.
            unsafe { sys::rtcIntersect1(self.raw, &mut rayhit, std::ptr::null_mut()) };
        }
        if rayhit.hit.geomID == INVALID_ID {
            return None;
        }
        // Embree's unnormalised Ng points to the counter-clockwise front side (checked by the
        // test below), which is what `Hit::ng` promises.
        let ng = Vec3::new(rayhit.hit.Ng_x, rayhit.hit.Ng_y, rayhit.hit.Ng_z).normalize_or_zero();
        let (prim, u, v) = match &self.parts[rayhit.hit.geomID as usize] {
            Part::Triangles(ids) => (ids[rayhit.hit.primID as usize], rayhit.hit.u, rayhit.hit.v),
            Part::Quads(pairs) => pairs[rayhit.hit.primID as usize].hit(rayhit.hit.u, rayhit.hit.v),
        };
        Some(Hit {
            t: rayhit.ray.tfar,
            prim,
            u,
            v,
            ng,
        })
    }

    /// Whether `ray` is blocked by any triangle.
    pub fn occluded(&self, ray: &ShadowRay) -> bool {
        clock::timed(|| self.occluded_untimed(ray))
    }

    /// [`Scene::occluded`], its time not counted (the caller counts it).
    pub(super) fn occluded_untimed(&self, ray: &ShadowRay) -> bool {
        if ray.is_empty() {
            return false;
        }
        let mut raw = raw_ray(ray.origin, ray.dir, ray.tfar, ray.time);
        #[cfg(not(embree4))]
        {
            let mut context = intersect_context();
            // SAFETY: a committed scene; `context` and `raw` are valid for the call.
            unsafe { sys::rtcOccluded1(self.raw, &mut context, &mut raw) };
        }
        #[cfg(embree4)]
        {
            // SAFETY: a committed scene; `raw` is valid; null arguments mean Embree's defaults.
            unsafe { sys::rtcOccluded1(self.raw, &mut raw, std::ptr::null_mut()) };
        }
        // Embree marks an occluded ray by setting tfar to -inf.
        raw.tfar.is_nan() || raw.tfar < 0.0
    }

    /// Tests a batch of shadow rays; `blocked[i]` is set to whether `rays[i]` is occluded.
    /// With Embree 3 the batch goes to Embree as one coherent stream (`rtcOccluded1M`): the
    /// shadow rays of one shading point share their origin.
    ///
    /// # Panics
    /// If the two slices differ in length (a bug in the caller, never input).
    pub fn occluded_batch(&self, rays: &[ShadowRay], blocked: &mut [bool]) {
        assert_eq!(rays.len(), blocked.len(), "one answer per shadow ray");
        clock::timed(|| self.occluded_stream(rays, blocked));
    }

    /// [`Scene::occluded_batch`], its time not counted.
    fn occluded_stream(&self, rays: &[ShadowRay], blocked: &mut [bool]) {
        #[cfg(embree4)]
        for (ray, out) in rays.iter().zip(blocked.iter_mut()) {
            *out = self.occluded_untimed(ray);
        }
        #[cfg(not(embree4))]
        STREAM.with_borrow_mut(|stream| {
            stream.clear();
            stream.extend(rays.iter().map(|r| {
                let mut raw = raw_ray(r.origin, r.dir, r.tfar, r.time);
                if r.is_empty() {
                    // tnear > tfar: Embree skips the ray, and tfar stays >= 0 (unoccluded).
                    raw.tnear = 1.0;
                }
                raw
            }));
            let mut context = intersect_context();
            context.flags = sys::RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
            // SAFETY: a committed scene; `stream` holds `rays.len()` initialised, aligned
            // RTCRay structs laid out with the stride we pass, alive for the call.
            unsafe {
                sys::rtcOccluded1M(
                    self.raw,
                    &mut context,
                    stream.as_mut_ptr(),
                    stream.len() as u32,
                    std::mem::size_of::<sys::RTCRay>(),
                )
            };
            for (raw, out) in stream.iter().zip(blocked.iter_mut()) {
                *out = raw.tfar.is_nan() || raw.tfar < 0.0;
            }
        });
    }
}

#[cfg(not(embree4))]
thread_local! {
    /// Each rendering thread's ray stream, kept between batches so that they allocate nothing.
    static STREAM: std::cell::RefCell<Vec<sys::RTCRay>> = const { std::cell::RefCell::new(Vec::new()) };
}

impl Drop for Scene {
    fn drop(&mut self) {
        // SAFETY: releases our one reference to a live scene; no query can be in flight since
        // queries borrow `self`.
        unsafe { sys::rtcReleaseScene(self.raw) };
    }
}

/// An Embree ray with every field set explicitly (mask all ones: Embree 4 tests it).
pub(super) fn raw_ray(origin: Vec3, dir: Vec3, tfar: f32, time: f32) -> sys::RTCRay {
    sys::RTCRay {
        org_x: origin.x,
        org_y: origin.y,
        org_z: origin.z,
        tnear: 0.0,
        dir_x: dir.x,
        dir_y: dir.y,
        dir_z: dir.z,
        time,
        tfar,
        mask: u32::MAX,
        id: 0,
        flags: 0,
    }
}

/// `rtcInitIntersectContext` is an inline function in the header, which bindgen does not
/// emit: this is its body.
#[cfg(not(embree4))]
pub(super) fn intersect_context() -> sys::RTCIntersectContext {
    let mut context = sys::RTCIntersectContext {
        flags: sys::RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT,
        filter: None,
        ..Default::default()
    };
    context.instID.iter_mut().for_each(|id| *id = INVALID_ID);
    context
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_triangle() -> Scene {
        let device = Arc::new(Device::new(1).unwrap());
        // Counter-clockwise seen from +z: the front normal is +z.
        Scene::new(device, &[Vec3::ZERO, Vec3::X, Vec3::Y], &[[0, 1, 2]], &[]).unwrap()
    }

    #[test]
    fn intersect_reports_distance_barycentrics_and_front_normal() {
        let scene = unit_triangle();
        let hit = scene
            .intersect(&Ray {
                origin: Vec3::new(0.25, 0.5, 2.0),
                dir: -Vec3::Z,
                time: 0.0,
            })
            .unwrap();
        assert!((hit.t - 2.0).abs() < 1e-6);
        assert_eq!(hit.prim, 0);
        assert!((hit.u - 0.25).abs() < 1e-6 && (hit.v - 0.5).abs() < 1e-6);
        assert!((hit.ng - Vec3::Z).length() < 1e-6, "{}", hit.ng);
        assert!(
            scene
                .intersect(&Ray {
                    origin: Vec3::new(0.8, 0.8, 2.0),
                    dir: -Vec3::Z,
                    time: 0.0,
                })
                .is_none()
        );
    }

    /// Two triangles sharing an edge go to Embree as one quad (and a third, on its own, as a
    /// triangle): each hit still names its own triangle, with that triangle's barycentrics
    /// and front normal, whichever vertex each triangle's list starts from.
    #[test]
    fn paired_triangles_report_their_own_index_barycentrics_and_normal() {
        // A non-planar quad 0-1-2-3 and a lone triangle far from it.
        let positions = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(2.0, 0.1, 0.2),
            Vec3::new(2.5, 1.7, -0.3),
            Vec3::new(-0.2, 1.5, 0.1),
            Vec3::new(10.0, 0.0, 0.0),
            Vec3::new(11.0, 0.0, 0.0),
            Vec3::new(10.0, 1.0, 0.0),
        ];
        let rot = |t: [u32; 3], r: usize| [t[r], t[(r + 1) % 3], t[(r + 2) % 3]];
        for ra in 0..3 {
            for rb in 0..3 {
                let triangles = [rot([0, 1, 2], ra), rot([0, 2, 3], rb), [4, 5, 6]];
                let device = Arc::new(Device::new(1).unwrap());
                let scene = Scene::build(device, &positions, &triangles, &[], true).unwrap();
                assert!(matches!(scene.parts[0], Part::Quads(ref q) if q.len() == 1));
                for (prim, t) in triangles.iter().enumerate() {
                    let [p0, p1, p2] = t.map(|i| positions[i as usize]);
                    let n = (p1 - p0).cross(p2 - p0).normalize();
                    for (u, v) in [(0.2, 0.3), (0.6, 0.1), (0.05, 0.9), (0.45, 0.45)] {
                        let point = p0 + u * (p1 - p0) + v * (p2 - p0);
                        // From either side, so that back faces are hit too.
                        for side in [1.0, -1.0] {
                            let hit = scene
                                .intersect(&Ray {
                                    origin: point + side * 3.0 * n,
                                    dir: -side * n,
                                    time: 0.0,
                                })
                                .unwrap();
                            assert_eq!(hit.prim as usize, prim, "{ra} {rb} {u} {v}");
                            assert!((hit.t - 3.0).abs() < 1e-5);
                            assert!((hit.u - u).abs() < 1e-5 && (hit.v - v).abs() < 1e-5);
                            assert!((hit.ng - n).length() < 1e-5, "{} {n}", hit.ng);
                        }
                    }
                }
            }
        }
    }

    /// A bumpy grid of quads, each split along a diagonal that alternates, built as quads
    /// and as triangles: every way of tracing gives the same occlusion answers in both,
    /// rays aimed at the grid's edges, diagonals and vertices included (both are watertight),
    /// and camera rays hit the same triangle at the same point.
    #[test]
    fn quads_answer_as_the_triangles_they_pair() {
        let n = 48u32;
        let mut positions = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let z = 0.3 * ((i * 7 + j * 13) % 5) as f32 / 5.0;
                positions.push(Vec3::new(i as f32, j as f32, z));
            }
        }
        let mut triangles = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let v = j * (n + 1) + i;
                let (a, b, c, d) = (v, v + 1, v + n + 2, v + n + 1);
                if (i + j) % 2 == 0 {
                    triangles.extend([[a, b, c], [a, c, d]]);
                } else {
                    triangles.extend([[b, c, d], [b, d, a]]);
                }
            }
        }
        assert!(triangles.len() > quads::PAIR_ABOVE_TRIANGLES);
        let device = Arc::new(Device::new(1).unwrap());
        let paired = Scene::new(device.clone(), &positions, &triangles, &[]).unwrap();
        assert!(matches!(paired.parts[..], [Part::Quads(ref q)] if q.len() == triangles.len() / 2));
        let single = Scene::build(device, &positions, &triangles, &[], false).unwrap();
        let mut rng = crate::sampling::Rng::new(5, crate::sampling::Stream::Camera, &[0x51]);
        let mut rays = Vec::new();
        for k in 0..4000 {
            let mut r = [0.0; 5].map(|_| rng.next_f32());
            let mut next = r.iter_mut();
            let mut f = |snap: bool| {
                let x = *next.next().unwrap() * n as f32;
                if snap { x.round() } else { x }
            };
            // Straight down at grid lines, at vertices and at the cells' diagonals (each
            // cell's own: a-c where i + j is even, b-d where it is odd), and the last quarter
            // slanted, anywhere.
            let (x, y) = match k % 4 {
                0 => (f(true), f(false)),
                1 => (f(true), f(true)),
                2 => {
                    let (i, j, t) = (f(true), f(true), f(false) / n as f32);
                    if ((i + j) as u32).is_multiple_of(2) {
                        (i + t, j + t)
                    } else {
                        (i + t, j + 1.0 - t)
                    }
                }
                _ => (f(false), f(false)),
            };
            let target = Vec3::new(x, y, -1.0);
            let from = if k % 4 == 3 {
                Vec3::new(f(false), f(false), 3.0)
            } else {
                Vec3::new(x, y, 3.0)
            };
            rays.push(ShadowRay::to_point(from, Vec3::Z, target));
        }
        let mut want = vec![false; rays.len()];
        single.occluded_by(crate::embree::Tracing::Single, &rays, &mut want);
        assert!(want.iter().filter(|&&b| b).count() > 3000);
        for tracing in crate::embree::Tracing::ALL {
            let mut got = vec![false; rays.len()];
            paired.occluded_by(tracing, &rays, &mut got);
            assert_eq!(got, want, "{tracing:?}");
        }
        let mut got = vec![false; rays.len()];
        paired.occluded_batch(&rays, &mut got);
        assert_eq!(got, want, "stream");
        // Camera rays away from the edges: the same triangle, distance and barycentrics.
        let mut compared = 0;
        for ray in &rays {
            let ray = Ray {
                origin: ray.origin,
                dir: ray.dir,
                time: 0.0,
            };
            let (a, b) = match (single.intersect(&ray), paired.intersect(&ray)) {
                (Some(a), Some(b)) => (a, b),
                (None, None) => continue,
                (a, b) => panic!("{ray:?}: {a:?} against {b:?}"),
            };
            let w = [1.0 - a.u - a.v, a.u, a.v];
            if w.iter().all(|&w| w > 1e-3) {
                assert_eq!(a.prim, b.prim);
                assert!((a.t - b.t).abs() < 1e-5 * a.t);
                assert!((a.u - b.u).abs() < 1e-5 && (a.v - b.v).abs() < 1e-5);
                assert!((a.ng - b.ng).length() < 1e-5);
                compared += 1;
            }
        }
        // Most of the 1,000 rays aimed anywhere (the others aim at edges).
        assert!(compared > 800, "{compared}");
    }

    #[test]
    fn moving_triangles_are_hit_where_they_are_at_the_ray_time_under_their_own_index() {
        // Two unit squares of two triangles each: the one at x in [5, 6] stays, the one at
        // x in [0, 1] moves by 10 along x over the shutter. As triangles and as quads.
        let positions = [
            Vec3::ZERO,
            Vec3::X,
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::Y,
            Vec3::new(5.0, 0.0, 0.0),
            Vec3::new(6.0, 0.0, 0.0),
            Vec3::new(6.0, 1.0, 0.0),
            Vec3::new(5.0, 1.0, 0.0),
        ];
        let motion = [Vec3::new(10.0, 0.0, 0.0); 4]
            .into_iter()
            .chain([Vec3::ZERO; 4])
            .collect::<Vec<_>>();
        let triangles = [[4, 5, 6], [4, 6, 7], [0, 1, 2], [0, 2, 3]];
        for pair in [false, true] {
            let device = Arc::new(Device::new(1).unwrap());
            let scene = Scene::build(device, &positions, &triangles, &motion, pair).unwrap();
            let quads = scene
                .parts
                .iter()
                .filter(|p| matches!(p, Part::Quads(_)))
                .count();
            assert_eq!(quads, if pair { 2 } else { 0 });
            let down = |x: f32, y: f32, time: f32| {
                scene
                    .intersect(&Ray {
                        origin: Vec3::new(x, y, 2.0),
                        dir: -Vec3::Z,
                        time,
                    })
                    .map(|h| h.prim)
            };
            // The moving square is triangles 2 (below its diagonal) and 3 (above), at x in
            // [0, 1] at open, [5, 6] half way (where it overlaps the static one), [10, 11]
            // at close.
            assert_eq!(down(0.6, 0.2, 0.0), Some(2));
            assert_eq!(down(0.2, 0.6, 0.0), Some(3));
            assert_eq!(down(0.6, 0.2, 1.0), None);
            assert_eq!(down(10.6, 0.2, 1.0), Some(2));
            assert_eq!(down(10.2, 0.6, 1.0), Some(3));
            assert_eq!(down(5.6, 0.2, 0.0), Some(0));
            assert_eq!(down(5.2, 0.6, 0.25), Some(1));
            // Shadow rays at their own times.
            let up = ShadowRay::to_point(
                Vec3::new(10.25, 0.6, -1.0),
                Vec3::Z,
                Vec3::new(10.25, 0.6, 3.0),
            );
            assert!(!scene.occluded(&up));
            assert!(scene.occluded(&up.at_time(1.0)));
            assert!(!scene.occluded(&up.at_time(0.5)));
        }
    }

    #[test]
    fn errors_raised_on_other_threads_are_reported_after_the_queries() {
        let scene = unit_triangle();
        assert!(scene.check_queries().is_ok());
        // Raised on another thread: its thread-local error code is not this thread's.
        std::thread::scope(|s| {
            s.spawn(|| scene._device.raise_error_for_test());
        });
        let e = scene.check_queries().unwrap_err().to_string();
        assert!(e.contains("ray queries"), "{e}");
        // Reported once.
        assert!(scene.check_queries().is_ok());
    }

    #[test]
    fn shadow_rays_stop_short_of_both_ends() {
        let scene = unit_triangle();
        let on_triangle = Vec3::new(0.2, 0.2, 0.0);
        // From the surface to a light above it: not blocked by the surface itself.
        assert!(!scene.occluded(&ShadowRay::to_point(
            on_triangle,
            Vec3::Z,
            Vec3::new(0.2, 0.2, 5.0)
        )));
        assert!(!scene.occluded(&ShadowRay::to_direction(on_triangle, -Vec3::Z, Vec3::Z)));
        // A light lying on the triangle, seen from above: not blocked either.
        assert!(!scene.occluded(&ShadowRay::to_point(
            Vec3::new(0.2, 0.2, 3.0),
            Vec3::Z,
            on_triangle
        )));
        // Through the triangle: blocked.
        assert!(scene.occluded(&ShadowRay::to_point(
            Vec3::new(0.2, 0.2, 1.0),
            Vec3::Z,
            Vec3::new(0.2, 0.2, -1.0)
        )));
        assert!(scene.occluded(&ShadowRay::to_direction(
            Vec3::new(0.2, 0.2, 1.0),
            Vec3::Z,
            -Vec3::Z
        )));
        let rays = [
            ShadowRay::to_point(Vec3::new(0.2, 0.2, 1.0), Vec3::Z, Vec3::new(0.2, 0.2, -1.0)),
            ShadowRay::to_point(Vec3::new(2.0, 2.0, 1.0), Vec3::Z, Vec3::new(2.0, 2.0, -1.0)),
        ];
        let mut blocked = [false; 2];
        scene.occluded_batch(&rays, &mut blocked);
        assert_eq!(blocked, [true, false]);
    }
}
