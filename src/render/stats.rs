//! Work counters and the statistics a render reports (`--stats`).

use serde::Serialize;

use crate::lights::LightCounts;

/// Integer work counters; summed per chunk of pixels, so their totals do not depend on the
/// thread schedule.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// Eye rays traced.
    pub eye_rays: u64,
    /// Shadow rays traced.
    pub shadow_rays: u64,
}

impl std::ops::AddAssign for Counters {
    fn add_assign(&mut self, o: Counters) {
        self.eye_rays += o.eye_rays;
        self.shadow_rays += o.shadow_rays;
    }
}

/// Wall-clock seconds of each phase.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Seconds {
    /// Reading the scene and its meshes, materials and textures.
    pub load: f64,
    /// Converting lights to point lights.
    pub lights: f64,
    /// Building Embree's acceleration structure.
    pub bvh: f64,
    /// Rendering the pixels.
    pub render: f64,
    /// From start to finish, writing included.
    pub total: f64,
}

/// The statistics of one render, written as JSON by `--stats`.
#[derive(Clone, Debug, Serialize)]
pub struct RenderStats {
    /// Integrator name.
    pub method: String,
    /// Frame width, pixels.
    pub width: u32,
    /// Frame height, pixels.
    pub height: u32,
    /// Eye rays per pixel.
    pub spp: u32,
    /// Pixels rendered (fewer than width * height with `--pixels` or `--crop`).
    pub pixels: usize,
    /// Rendering threads.
    pub threads: usize,
    /// The seed.
    pub seed: u64,
    /// Embree major version.
    pub embree: u32,
    /// Triangles in the scene.
    pub triangles: usize,
    /// Point lights by type.
    pub lights: LightCounts,
    /// Eye rays traced.
    pub eye_rays: u64,
    /// Shadow rays traced.
    pub shadow_rays: u64,
    /// shadow_rays / eye_rays.
    pub shadow_rays_per_eye_ray: f64,
    /// Shadow rays per second of render time.
    pub shadow_rays_per_second: f64,
    /// Phase timings.
    pub seconds: Seconds,
}
