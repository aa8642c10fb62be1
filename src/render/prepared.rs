//! A scene made ready to render: every light as point lights, Embree's scene built, and the
//! light trees and the lights' power distribution built the first time a method asks for
//! them (brute force never does).

use std::sync::{Arc, OnceLock};
use std::time::Instant;

use crate::embree;
use crate::error::Result;
use crate::lights::{
    IndirectStats, LightSet, Origins, Partition, PowerDistribution, Source, area_lights_moving,
    instant_radiosity,
};
use crate::lighttree::LightTrees;
use crate::scene::Scene;

/// A scene with its point lights and its committed Embree scene.
pub struct Prepared {
    /// The loaded scene.
    pub scene: Scene,
    /// Every point light: the scene's own plus the converted ones.
    pub lights: LightSet,
    /// Where each light came from.
    pub origins: Origins,
    /// What instant radiosity made.
    pub indirect: IndirectStats,
    /// The ray tracer's scene.
    pub rays: embree::Scene,
    /// Seconds spent converting lights (tracing the VPLs' paths included).
    pub lights_seconds: f64,
    /// Seconds spent building Embree's acceleration structure.
    pub bvh_seconds: f64,
    trees: OnceLock<(LightTrees, f64)>,
    power: OnceLock<PowerDistribution>,
}

impl Prepared {
    /// Converts the lights and builds the ray-tracing scene, with at most `threads` Embree
    /// build threads (0: all cores).
    pub fn new(scene: Scene, threads: usize) -> Result<Prepared> {
        let (rays, bvh_seconds) = ray_scene(&scene, threads)?;

        let start = Instant::now();
        let mut origins = Origins::default();
        let mut lights = scene.lights.clone();
        origins.mark(&lights, Source::Light);
        let (area, motion) = area_lights_moving(
            &scene.geometry,
            &scene.materials,
            &scene.textures,
            scene.area_light_samples,
            scene.seed,
        );
        lights.extend_oriented(area, motion);
        origins.mark(&lights, Source::Area);
        if let Some(e) = &scene.environment {
            lights
                .directional
                .extend(e.map.lights(e.lights, Partition::MedianCut));
            origins.mark(&lights, Source::Environment);
        }
        if let Some(sun) = scene.sun {
            lights.directional.push(sun);
            origins.mark(&lights, Source::Sun);
        }
        if let Some(sky) = &scene.sky {
            lights
                .directional
                .extend(sky.map.lights(sky.lights, Partition::MedianCut));
            origins.mark(&lights, Source::Sky);
        }
        let (vpls, indirect) = instant_radiosity(
            &scene,
            &rays,
            &lights,
            &origins,
            &scene.indirect,
            scene.seed,
        );
        lights.extend_oriented(vpls, Vec::new());
        let lights_seconds = start.elapsed().as_secs_f64();
        Ok(Prepared {
            scene,
            lights,
            origins,
            indirect,
            rays,
            lights_seconds,
            bvh_seconds,
            trees: OnceLock::new(),
            power: OnceLock::new(),
        })
    }

    /// A scene whose lights and trees were made elsewhere (by `lightcuts prepare`, read back
    /// from its file): only the ray-tracing scene is built, with at most `threads` Embree
    /// build threads (0: all cores). `lights_seconds` and the trees' build time are 0: that
    /// work was not done here.
    pub fn from_parts(
        scene: Scene,
        threads: usize,
        lights: LightSet,
        origins: Origins,
        indirect: IndirectStats,
        trees: LightTrees,
    ) -> Result<Prepared> {
        let (rays, bvh_seconds) = ray_scene(&scene, threads)?;
        Ok(Prepared {
            scene,
            lights,
            origins,
            indirect,
            rays,
            lights_seconds: 0.0,
            bvh_seconds,
            trees: OnceLock::from((trees, 0.0)),
            power: OnceLock::new(),
        })
    }

    /// The light trees, built on first use (one per light type present), with a
    /// representative set for each gather point of a pixel ([`super::representative_sets`], at most
    /// [`MAX_REPRESENTATIVE_SETS`](crate::lighttree::MAX_REPRESENTATIVE_SETS)).
    pub fn trees(&self) -> &LightTrees {
        &self
            .trees
            .get_or_init(|| {
                let start = Instant::now();
                let sets = super::representative_sets(&self.scene) as usize;
                let trees = LightTrees::build(&self.lights, self.scene.seed, sets);
                (trees, start.elapsed().as_secs_f64())
            })
            .0
    }

    /// The lights' power distribution, built on first use (`power` and `swz94` draw by it).
    pub fn power(&self) -> &PowerDistribution {
        self.power.get_or_init(|| {
            PowerDistribution::new(&self.lights, self.scene.geometry.bounding_radius())
        })
    }

    /// Uses `trees` (built elsewhere, for example by another builder) instead of building
    /// them; `false` if trees were already in place.
    pub fn set_trees(&self, trees: LightTrees) -> bool {
        self.trees.set((trees, 0.0)).is_ok()
    }

    /// Seconds spent building the light trees, if they were built.
    pub fn tree_seconds(&self) -> f64 {
        self.trees.get().map_or(0.0, |t| t.1)
    }

    /// Node counts of the trees, if they were built.
    pub fn tree_sizes(&self) -> crate::lighttree::TreeSizes {
        self.trees.get().map(|t| t.0.sizes()).unwrap_or_default()
    }
}

/// The Embree scene of `scene`'s triangles (its moving ones with their motion), built with at
/// most `threads` threads (0: all cores), and the seconds its build took.
fn ray_scene(scene: &Scene, threads: usize) -> Result<(embree::Scene, f64)> {
    let start = Instant::now();
    let device = Arc::new(embree::Device::new(threads)?);
    let g = &scene.geometry;
    let rays = embree::Scene::new(device, &g.positions, &g.triangles, &g.motion)?;
    Ok((rays, start.elapsed().as_secs_f64()))
}
