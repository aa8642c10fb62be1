//! A committed, immutable Embree scene of triangles, shared across rendering threads.

use std::sync::Arc;

use glam::Vec3;

use super::clock;
use super::device::Device;
use super::ray::{Hit, Ray, ShadowRay};
use super::sys;
use crate::error::{Error, Result};

/// Embree's "no geometry" id, `RTC_INVALID_GEOMETRY_ID` (a macro bindgen cannot translate).
const INVALID_ID: u32 = u32::MAX;

/// A committed triangle scene: one Embree geometry holding every triangle, so that a hit's
/// primitive id is the triangle's index in the arrays given to `new`.
pub struct Scene {
    pub(super) raw: sys::RTCScene,
    /// Triangles in the scene.
    pub(super) triangles: usize,
    /// Keeps the device alive for as long as the scene.
    _device: Arc<Device>,
}

// SAFETY: a committed Embree scene is immutable and Embree allows concurrent queries on it from
// any number of threads; we expose no call that modifies it after `new` returns.
unsafe impl Send for Scene {}
// SAFETY: as above: `&Scene` only reaches the thread-safe query calls.
unsafe impl Sync for Scene {}

impl Scene {
    /// Builds and commits a scene of `triangles` (indices into `positions`). Positions must be
    /// finite and indices in range (the scene loader checks both and reports the input line).
    pub fn new(device: Arc<Device>, positions: &[Vec3], triangles: &[[u32; 3]]) -> Result<Scene> {
        if triangles
            .iter()
            .flatten()
            .any(|&i| i as usize >= positions.len())
        {
            return Err(Error::Internal("triangle index out of range".into()));
        }
        // SAFETY: `device.raw` is a live device.
        let raw = unsafe { sys::rtcNewScene(device.raw) };
        device.check("rtcNewScene")?;
        let scene = Scene {
            raw,
            triangles: triangles.len(),
            _device: device,
        };
        let device = &scene._device;
        // SAFETY: `scene.raw` is a live scene of this device.
        unsafe {
            sys::rtcSetSceneFlags(scene.raw, sys::RTC_SCENE_FLAG_ROBUST);
            sys::rtcSetSceneBuildQuality(scene.raw, sys::RTC_BUILD_QUALITY_HIGH);
        }
        if !triangles.is_empty() {
            // SAFETY: a live device; the geometry is released below after attaching it.
            let geom = unsafe { sys::rtcNewGeometry(device.raw, sys::RTC_GEOMETRY_TYPE_TRIANGLE) };
            device.check("rtcNewGeometry")?;
            // SAFETY: Embree allocates the buffers (with the padding it needs) for exactly
            // `positions.len()` float3 and `triangles.len()` uint3 items; we write exactly that
            // many, through pointers it returned non-null.
            unsafe {
                let vertices = sys::rtcSetNewGeometryBuffer(
                    geom,
                    sys::RTC_BUFFER_TYPE_VERTEX,
                    0,
                    sys::RTC_FORMAT_FLOAT3,
                    12,
                    positions.len(),
                ) as *mut [f32; 3];
                let indices = sys::rtcSetNewGeometryBuffer(
                    geom,
                    sys::RTC_BUFFER_TYPE_INDEX,
                    0,
                    sys::RTC_FORMAT_UINT3,
                    12,
                    triangles.len(),
                ) as *mut [u32; 3];
                if vertices.is_null() || indices.is_null() {
                    sys::rtcReleaseGeometry(geom);
                    device.check("rtcSetNewGeometryBuffer")?;
                    return Err(Error::Embree("cannot allocate geometry buffers".into()));
                }
                for (i, p) in positions.iter().enumerate() {
                    vertices.add(i).write(p.to_array());
                }
                for (i, t) in triangles.iter().enumerate() {
                    indices.add(i).write(*t);
                }
                sys::rtcCommitGeometry(geom);
                sys::rtcAttachGeometry(scene.raw, geom);
                sys::rtcReleaseGeometry(geom);
            }
            device.check("building the triangle geometry")?;
        }
        // SAFETY: a live scene; after this call it is never modified again.
        unsafe { sys::rtcCommitScene(scene.raw) };
        device.check("rtcCommitScene")?;
        Ok(scene)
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
            ray: raw_ray(ray.origin, ray.dir, f32::INFINITY),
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
        Some(Hit {
            t: rayhit.ray.tfar,
            prim: rayhit.hit.primID,
            u: rayhit.hit.u,
            v: rayhit.hit.v,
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
        let mut raw = raw_ray(ray.origin, ray.dir, ray.tfar);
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
                let mut raw = raw_ray(r.origin, r.dir, r.tfar);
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
pub(super) fn raw_ray(origin: Vec3, dir: Vec3, tfar: f32) -> sys::RTCRay {
    sys::RTCRay {
        org_x: origin.x,
        org_y: origin.y,
        org_z: origin.z,
        tnear: 0.0,
        dir_x: dir.x,
        dir_y: dir.y,
        dir_z: dir.z,
        time: 0.0,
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
        Scene::new(device, &[Vec3::ZERO, Vec3::X, Vec3::Y], &[[0, 1, 2]]).unwrap()
    }

    #[test]
    fn intersect_reports_distance_barycentrics_and_front_normal() {
        let scene = unit_triangle();
        let hit = scene
            .intersect(&Ray {
                origin: Vec3::new(0.25, 0.5, 2.0),
                dir: -Vec3::Z,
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
                    dir: -Vec3::Z
                })
                .is_none()
        );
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
