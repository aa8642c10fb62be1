//! Rays as the rest of the crate sees them, and the one rule that offsets shadow rays.

use glam::Vec3;

/// Relative size of the shadow-ray offset: 1e-4 of the point's largest coordinate magnitude,
/// about 800 float ulps, far above the few ulps of error in a watertight ray-triangle hit
/// point, and far below any feature a scene in sensible units has.
const OFFSET_RELATIVE: f32 = 1e-4;
/// Absolute floor of the offset (scene units), for points at or near the origin.
const OFFSET_ABSOLUTE: f32 = 1e-6;

/// How far a ray end at `p` is moved off its surface (scene units): scaled to `p`'s magnitude,
/// since float spacing grows with it. The one place this rule lives.
pub fn offset_scale(p: Vec3) -> f32 {
    OFFSET_RELATIVE * p.abs().max_element() + OFFSET_ABSOLUTE
}

/// A camera (or any other) ray to be intersected with the scene.
#[derive(Clone, Copy, Debug)]
pub struct Ray {
    /// Origin, scene units.
    pub origin: Vec3,
    /// Unit direction.
    pub dir: Vec3,
    /// When the ray is traced, as a fraction of the shutter interval: 0 at shutter open, 1 at
    /// close (Embree's time range). 0 in a scene without motion.
    pub time: f32,
}

impl Ray {
    /// A ray leaving surface point `p` (geometric normal `ng`, any orientation) along unit
    /// `dir`, its origin moved off the surface to the side `dir` points into by the offset
    /// rule of shadow rays, at shutter time `time`.
    pub fn leaving(p: Vec3, ng: Vec3, dir: Vec3, time: f32) -> Ray {
        let side = if ng.dot(dir) >= 0.0 { 1.0 } else { -1.0 };
        Ray {
            origin: p + ng * (side * offset_scale(p)),
            dir,
            time,
        }
    }
}

/// The closest hit of a ray.
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    /// Distance along the ray, scene units.
    pub t: f32,
    /// Index of the triangle in the order given to `Scene::new`.
    pub prim: u32,
    /// Barycentric weight of the triangle's second vertex.
    pub u: f32,
    /// Barycentric weight of the triangle's third vertex.
    pub v: f32,
    /// Unit geometric normal, `(v1 - v0) x (v2 - v0)` normalised: the front side of a
    /// counter-clockwise triangle (the OBJ convention).
    pub ng: Vec3,
}

/// A shadow ray between a surface point and a light, already offset at both ends.
#[derive(Clone, Copy, Debug)]
pub struct ShadowRay {
    pub(super) origin: Vec3,
    pub(super) dir: Vec3,
    pub(super) tfar: f32,
    /// Shutter time, as [`Ray::time`].
    pub(super) time: f32,
}

impl ShadowRay {
    /// Origin moved off the surface at `p` (geometric normal `ng`, any orientation) toward the
    /// side that `toward` points into.
    fn lifted_origin(p: Vec3, ng: Vec3, toward: Vec3) -> Vec3 {
        let side = if ng.dot(toward) >= 0.0 { 1.0 } else { -1.0 };
        p + ng * (side * offset_scale(p))
    }

    /// The ray from surface point `p` with geometric normal `ng` to a light at `light`; it
    /// stops short of the light by the same rule, so a light lying on a surface (an area-light
    /// sample, a VPL) is not shadowed by that surface.
    pub fn to_point(p: Vec3, ng: Vec3, light: Vec3) -> ShadowRay {
        let origin = Self::lifted_origin(p, ng, light - p);
        let d = light - origin;
        let dist = d.length();
        if dist.is_nan() || dist <= 0.0 {
            return ShadowRay {
                origin,
                dir: Vec3::Z,
                tfar: 0.0,
                time: 0.0,
            };
        }
        ShadowRay {
            origin,
            dir: d / dist,
            tfar: (dist - offset_scale(light)).max(0.0),
            time: 0.0,
        }
    }

    /// The ray from surface point `p` with geometric normal `ng` toward unit direction `dir`
    /// (a directional light: the opposite of the direction the light travels), unbounded.
    pub fn to_direction(p: Vec3, ng: Vec3, dir: Vec3) -> ShadowRay {
        ShadowRay {
            origin: Self::lifted_origin(p, ng, dir),
            dir,
            tfar: f32::INFINITY,
            time: 0.0,
        }
    }

    /// The same ray traced at shutter time `time` (a fraction of the shutter, as
    /// [`Ray::time`]); rays are built at time 0.
    pub fn at_time(self, time: f32) -> ShadowRay {
        ShadowRay { time, ..self }
    }

    /// The shutter time the ray is traced at.
    pub fn time(&self) -> f32 {
        self.time
    }

    /// The offset origin, scene units: for tracing the ray against a few triangles outside
    /// Embree (fernandez02's blocker lists).
    pub fn origin(&self) -> Vec3 {
        self.origin
    }

    /// The unit direction.
    pub fn dir(&self) -> Vec3 {
        self.dir
    }

    /// The length: the ray covers distances in (0, tfar), already shortened at the light.
    pub fn tfar(&self) -> f32 {
        self.tfar
    }

    /// Whether the ray has no length (light at the surface point): never occluded.
    pub fn is_empty(&self) -> bool {
        self.tfar <= 0.0
    }
}
