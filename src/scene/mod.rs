//! Scenes: the file format (pure parsing), and loading it with its meshes, materials and
//! textures into one [`Scene`].

mod camera;
mod environment;
mod file;
mod fingerprint;
mod geometry;
pub(crate) mod latlong;
mod light;
mod load;
mod material;
mod medium;
mod obj;
mod portal;
mod settings;
mod sky;
mod texels;
mod texture;

use std::path::PathBuf;

use glam::Vec3;
use serde::{Deserialize, Serialize};

pub use camera::{Camera, Lens};
pub use environment::Environment;
pub use file::SceneFile;
pub use fingerprint::{FileHash, Fingerprint};
pub use geometry::Geometry;
pub use latlong::LatLong;
pub use light::{
    DirectionalLight, LightCounts, LightKind, LightSet, OmniLight, OrientedLight, PerType,
};
pub use material::{Lobe, Material};
pub use medium::{ISOTROPIC_PHASE, Medium, Placement, VOLUME_MATERIAL};
#[cfg(test)]
pub(crate) use portal::ray_through_portal;
pub use portal::{
    MAX_PORTAL_GROUPS, PORTAL_SLACK, Portal, PortalGroup, Portals, may_reach_infinity,
};
pub use settings::{
    CutSettings, DEFAULT_SAMPLES, DEFAULT_WARD_FRACTION, Given, IndirectSettings, Method,
    MethodSettings, Origin, Settings,
};
pub use sky::{Sky, TURBIDITY_RANGE};
pub use texture::Texture;

use crate::error::{Error, Result};
use crate::limits::{
    BYTES_PER_LIGHT, BYTES_PER_PIXEL, MAX_FILM_PIXELS, MAX_LIGHTS, MAX_SPP,
    exceeds_available_memory, format_bytes,
};

/// The image to render.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Film {
    /// Pixels across.
    pub width: u32,
    /// Pixels down.
    pub height: u32,
    /// Eye rays per pixel.
    pub spp: u32,
}

/// Where the camera is, independent of the image size.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct View {
    /// Eye position.
    pub position: Vec3,
    /// Point looked at.
    pub look_at: Vec3,
    /// Up direction.
    pub up: Vec3,
    /// Vertical field of view, degrees.
    pub fov_y_deg: f32,
    /// The thin lens (`Lens::PINHOLE` unless `[camera] aperture_radius` > 0).
    pub lens: Lens,
    /// `[open, close]`, open <= close; `[0, 0]` unless `[camera] shutter` is given. Eye rays
    /// get times stratified over it when close > open.
    pub shutter: [f32; 2],
}

impl View {
    /// Whether the shutter is open over an interval (motion blur).
    pub fn shutter_open(&self) -> bool {
        self.shutter[1] > self.shutter[0]
    }
}

/// A loaded scene: everything a render needs but the lights converted from area lights and
/// the ray-tracing acceleration structure.
#[derive(Debug, Serialize, Deserialize)]
pub struct Scene {
    /// The scene file.
    pub path: PathBuf,
    /// Image size and samples.
    pub film: Film,
    /// The camera placement.
    pub view: View,
    /// All triangles.
    pub geometry: Geometry,
    /// Materials, indexed by `Geometry::triangle_materials`.
    pub materials: Vec<Material>,
    /// Textures, indexed by `Material::kd_texture`.
    pub textures: Vec<Texture>,
    /// The `[[light]]` entries.
    pub lights: LightSet,
    /// `[area_lights] samples`.
    pub area_light_samples: u32,
    /// `[render] seed`.
    pub seed: u64,
    /// `[render] method`, `threshold`, `max_cut`, `samples` and `ward_fraction`, as written
    /// (checked when the command line's flags have been laid over them).
    pub settings: Settings,
    /// `[environment]`: the map and how many lights it becomes.
    pub environment: Option<EnvironmentLight>,
    /// `[sun]`: the sky, as a map like the environment's.
    pub sky: Option<EnvironmentLight>,
    /// `[sun]`: the sun, one directional light.
    pub sun: Option<DirectionalLight>,
    /// `[indirect]`.
    pub indirect: IndirectSettings,
    /// `[medium]`, if it has a non-zero coefficient (a medium of zeros is no medium).
    pub medium: Option<Medium>,
    /// `[[portal]]`: where light from infinitely far away gets in (none: everywhere).
    pub portals: Portals,
    /// What the scene asks for that will not show, each naming its file (and line): MTL keys
    /// lightcuts does not read, a scene without lights. For the user; nothing depends on them.
    pub warnings: Vec<String>,
    /// Every file the scene was made from, each once: the scene file, each OBJ with its MTL
    /// files, the environment map, then the textures. What a scene's
    /// [`Fingerprint`] hashes.
    pub inputs: Vec<PathBuf>,
}

/// A radiance map around the scene and the number of directional lights it becomes.
#[derive(Debug, Serialize, Deserialize)]
pub struct EnvironmentLight {
    /// The map, placed.
    pub map: Environment,
    /// Directional lights to make of it.
    pub lights: usize,
}

/// Size of the lat-long map the sky is drawn into, columns (rows: half), and the samples per
/// axis averaged in each pixel. At 512 x 256 a pixel spans 0.7 degrees, over which the
/// Preetham sky varies smoothly; 4 x 4 samples make each pixel its solid-angle average.
const SKY_MAP_WIDTH: usize = 512;
const SKY_MAP_SAMPLES: u32 = 4;

/// Albedo of faces that have no material at all.
const DEFAULT_ALBEDO: f32 = 0.5;

impl Scene {
    /// The point lights the render will make at most: `[[light]]`, the area-light samples
    /// (if any triangle emits), the environment's, the sun and its sky, and the VPLs (a path
    /// may overshoot the count by one path's bounces).
    pub fn light_count(&self) -> u64 {
        let emits = self.geometry.triangle_materials.iter().any(|&m| {
            let m = &self.materials[m as usize];
            m.emission.max_element() > 0.0
        });
        let area = if emits {
            self.area_light_samples as u64
        } else {
            0
        };
        let maps = [&self.environment, &self.sky]
            .into_iter()
            .flatten()
            .map(|e| e.lights as u64)
            .sum::<u64>();
        let vpls = if self.indirect.vpls > 0 {
            self.indirect.vpls as u64 + self.indirect.max_bounces as u64
        } else {
            0
        };
        self.lights.len() as u64 + area + maps + self.sun.is_some() as u64 + vpls
    }

    /// Refuses a render (the film as it is now, after any command-line override) that is
    /// over the limits of [`crate::limits`] or that would need more memory than the system
    /// has available, naming the sizes and the memory.
    pub fn check_resources(&self) -> Result<()> {
        let film = &self.film;
        if let Some(why) = film.problem() {
            return Err(Error::Usage(format!(
                "{}: [film] with --width, --height, --spp: {why}",
                self.path.display()
            )));
        }
        let lights = self.light_count();
        if let Some(why) = too_many_lights("the lights of every source together", lights) {
            return Err(Error::file(&self.path, why));
        }
        let pixels = film.width as u64 * film.height as u64;
        let bytes = pixels * BYTES_PER_PIXEL + lights * BYTES_PER_LIGHT;
        if let Some(why) = exceeds_available_memory(bytes) {
            return Err(Error::file(
                &self.path,
                format!(
                    "a render of {} x {} pixels with {lights} lights cannot start: {why}",
                    film.width, film.height
                ),
            ));
        }
        Ok(())
    }

    /// Radiance arriving from unit world direction `dir` from beyond the scene: what camera
    /// rays that miss every triangle see (the environment and the sky; not the sun's disk).
    pub fn background(&self, dir: Vec3) -> Vec3 {
        [&self.environment, &self.sky]
            .into_iter()
            .flatten()
            .map(|e| e.map.radiance(dir))
            .sum()
    }

    /// The diffuse reflectance of triangle `tri` at barycentrics `b1`, `b2`, its texture
    /// applied.
    pub fn diffuse_at(&self, tri: usize, b1: f32, b2: f32) -> Vec3 {
        let material = &self.materials[self.geometry.triangle_materials[tri] as usize];
        match material.kd_texture {
            Some(t) => material.kd * self.textures[t].sample(self.geometry.uv(tri, b1, b2)),
            None => material.kd,
        }
    }

    /// Why `method` cannot render this scene, if it cannot: the region-based baselines
    /// (`swz94`, `fernandez02`, `donikian06`) trace eye rays of their own, without shutter
    /// times or a medium; reconstruction's image samples are at one time.
    pub fn unsupported(&self, method: Method) -> Option<String> {
        let own_rays = matches!(
            method,
            Method::Swz94 | Method::Fernandez02 | Method::Donikian06
        );
        // Reconstruction cuts' image samples are at shutter time 0: another time's
        // visibility is another scene's.
        let what = if (own_rays || method == Method::Reconstruction) && self.geometry.moves() {
            "motion blur (moving meshes with an open shutter)"
        } else if own_rays && self.medium.is_some() {
            "a participating medium"
        } else {
            return None;
        };
        Some(format!(
            "--method {} does not support {what}; use brute, lightcuts, mdlc, power, light-bvh \
             or ward91",
            method.name()
        ))
    }

    /// The camera for the current film size.
    pub fn camera(&self) -> Camera {
        let v = &self.view;
        Camera::new(
            v.position,
            v.look_at,
            v.up,
            v.fov_y_deg,
            self.film.width,
            self.film.height,
        )
        .and_then(|c| c.with_lens(v.lens))
        .expect("view and lens checked at load and film size at least 1")
    }
}

impl Film {
    /// What makes this film too large to render, if anything.
    pub fn problem(&self) -> Option<String> {
        let pixels = self.width as u64 * self.height as u64;
        if pixels > MAX_FILM_PIXELS {
            return Some(format!(
                "{} x {} pixels is more than the {MAX_FILM_PIXELS} a render may have \
                 (it would need about {})",
                self.width,
                self.height,
                format_bytes(pixels as f64 * BYTES_PER_PIXEL as f64)
            ));
        }
        if self.spp > MAX_SPP {
            return Some(format!("spp must be at most {MAX_SPP}, found {}", self.spp));
        }
        None
    }
}

/// Why a `count` of lights from `key` is over [`MAX_LIGHTS`], if it is.
pub(super) fn too_many_lights(key: &str, count: u64) -> Option<String> {
    (count > MAX_LIGHTS).then(|| {
        format!(
            "{key}: {count} lights is more than the {MAX_LIGHTS} a render may have \
             (they would need about {})",
            format_bytes(count as f64 * BYTES_PER_LIGHT as f64)
        )
    })
}
