//! Work counters and the statistics a render reports (`--stats`).

use serde::Serialize;

use crate::lights::{IndirectStats, LightCounts, SourceCounts};
use crate::lighttree::TreeSizes;

/// Work counters, and the luminance sums that measure VPL clamping; summed per chunk of
/// pixels and the chunks in order, so that their totals do not depend on the thread schedule.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Counters {
    /// Pixels rendered.
    pub pixels: u64,
    /// Eye rays traced.
    pub eye_rays: u64,
    /// Eye rays that hit a surface and were shaded.
    pub shading_points: u64,
    /// Shadow rays traced.
    pub shadow_rays: u64,
    /// Cuts made: one per shading point, or one per pixel with gather points (mdlc).
    pub cuts: u64,
    /// Clusters (mdlc: pairs of clusters) in the cuts, summed over cuts (brute force: every
    /// light).
    pub cut_nodes: u64,
    /// The largest cut.
    pub max_cut: u64,
    /// Cuts that stopped at the maximum cut size with a bound still over the threshold.
    pub at_max_cut: u64,
    /// Tree nodes (mdlc: product-graph nodes) whose bound and estimate were computed.
    pub nodes_visited: u64,
    /// Luminance of the reflected radiance of every shading point (emission excluded).
    pub reflected_luminance: f64,
    /// Luminance that VPL clamping took from it.
    pub clamped_luminance: f64,
    /// Reconstruction cuts: the image samples' full cuts (their shadow rays are counted in
    /// `shadow_rays`, their cuts are not among `cuts`).
    pub image_samples: u64,
    /// Reconstruction cuts: shading points whose cut took visibility from image samples
    /// (the others fell back to a full cut).
    pub interpolated: u64,
}

impl Counters {
    /// Counts one cut.
    pub fn record_cut(&mut self, size: u64, visited: u64, at_max_cut: bool) {
        self.cuts += 1;
        self.cut_nodes += size;
        self.at_max_cut += at_max_cut as u64;
        self.max_cut = self.max_cut.max(size);
        self.nodes_visited += visited;
    }
}

impl std::ops::AddAssign for Counters {
    fn add_assign(&mut self, o: Counters) {
        self.pixels += o.pixels;
        self.eye_rays += o.eye_rays;
        self.shading_points += o.shading_points;
        self.shadow_rays += o.shadow_rays;
        self.cuts += o.cuts;
        self.cut_nodes += o.cut_nodes;
        self.max_cut = self.max_cut.max(o.max_cut);
        self.at_max_cut += o.at_max_cut;
        self.nodes_visited += o.nodes_visited;
        self.reflected_luminance += o.reflected_luminance;
        self.clamped_luminance += o.clamped_luminance;
        self.image_samples += o.image_samples;
        self.interpolated += o.interpolated;
    }
}

/// Wall-clock seconds of each phase.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Seconds {
    /// Reading the scene and its meshes, materials and textures.
    pub load: f64,
    /// Converting lights to point lights.
    pub lights: f64,
    /// Building the light trees (0 when the method needs none).
    pub tree: f64,
    /// Building Embree's acceleration structure.
    pub bvh: f64,
    /// Rendering the pixels.
    pub render: f64,
    /// Inside Embree's occlusion calls, summed over the rendering threads (so at most
    /// `render` times the threads): the share of the render spent tracing shadow rays.
    pub shadow_rays: f64,
    /// From start to finish, writing included.
    pub total: f64,
}

/// What instant radiosity made and what VPL clamping took away.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct IndirectReport {
    /// VPLs and paths.
    #[serde(flatten)]
    pub made: IndirectStats,
    /// The fraction of the reflected light (luminance summed over all shading points) that
    /// clamping removed: clamped / (rendered + clamped).
    pub clamped_fraction: f64,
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
    /// Lightcuts error threshold (relative).
    pub threshold: f32,
    /// Lightcuts maximum cut size.
    pub max_cut: u32,
    /// Lights sampled per shading point (power, light-bvh, swz94).
    pub samples: u32,
    /// ward91's fraction of the unoccluded total left untested.
    pub ward_fraction: f32,
    /// Reconstruction cuts' sample spacing, pixels (as given, whatever the method).
    pub spacing: u32,
    /// Embree major version.
    pub embree: u32,
    /// Triangles in the scene.
    pub triangles: usize,
    /// Point lights by type.
    pub lights: LightCounts,
    /// Point lights by what they were converted from (VPLs not included: see `indirect`).
    pub light_sources: SourceCounts,
    /// Instant radiosity.
    pub indirect: IndirectReport,
    /// Light-tree nodes by type (all 0 when the method builds no trees).
    pub trees: TreeSizes,
    /// Eye rays traced.
    pub eye_rays: u64,
    /// Shadow rays traced.
    pub shadow_rays: u64,
    /// shadow_rays / eye_rays.
    pub shadow_rays_per_eye_ray: f64,
    /// Shadow rays per second of render time.
    pub shadow_rays_per_second: f64,
    /// How lightcuts' and mdlc's shadow rays went to Embree: `single` (`--no-batch`, and by default in
    /// scenes of more than 4,096 triangles) or `packets of N`.
    pub tracing: String,
    /// Shadow rays per Embree occlusion call.
    pub shadow_rays_per_call: f64,
    /// Mean clusters in a cut (brute force and ward91: the number of lights; power and
    /// light-bvh: the samples; swz94: the important lights plus the samples). A cut is a
    /// shading point's, or for mdlc a pixel's, counted in pairs of clusters.
    pub avg_cut_size: f64,
    /// The largest cut.
    pub max_cut_size: u64,
    /// The share of cuts that stopped at `max_cut` with a cluster's bound still
    /// over the threshold (lightcuts; 0 for the other methods).
    pub fraction_at_max_cut: f64,
    /// Light-tree nodes evaluated per eye ray (light-bvh: the nodes whose importance was
    /// computed; mdlc: product-graph nodes).
    pub nodes_visited_per_eye_ray: f64,
    /// Eye rays that hit a surface, per pixel: the gather points of multidimensional
    /// lightcuts.
    pub gather_points_per_pixel: f64,
    /// shadow_rays / pixels.
    pub shadow_rays_per_pixel: f64,
    /// Tree nodes (mdlc: product-graph nodes) evaluated per pixel.
    pub nodes_visited_per_pixel: f64,
    /// Reconstruction cuts: full cuts at image samples.
    pub image_samples: u64,
    /// Reconstruction cuts: the share of shading points whose cut took visibility from
    /// image samples instead of tracing it all.
    pub interpolated_fraction: f64,
    /// Phase timings.
    pub seconds: Seconds,
}
