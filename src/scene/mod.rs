//! Scenes: the file format (pure parsing), and loading it with its meshes, materials and
//! textures into one [`Scene`].

mod camera;
mod file;
mod fingerprint;
mod geometry;
mod material;
mod medium;
mod obj;
mod settings;
mod texture;

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use glam::Vec3;

pub use camera::{Camera, Lens};
pub use file::SceneFile;
pub use fingerprint::{FileHash, Fingerprint};
pub use geometry::Geometry;
pub use material::{Lobe, Material};
pub use medium::{ISOTROPIC_PHASE, Medium, Placement, VOLUME_MATERIAL};
pub use settings::{
    DEFAULT_SAMPLES, DEFAULT_WARD_FRACTION, Given, Method, MethodSettings, Origin, Settings,
};
pub use texture::Texture;

use crate::color::luminance;
use crate::error::{Error, Result};
use crate::lights::{
    DirectionalLight, Environment, IndirectSettings, LatLong, LightSet, OmniLight, OrientedLight,
    Sky, TURBIDITY_RANGE,
};
use crate::limits::{
    BYTES_PER_LIGHT, BYTES_PER_PIXEL, MAX_BOUNCES, MAX_COORDINATE, MAX_FILM_PIXELS,
    MAX_INTENSITY_TIMES_DIAGONAL_SQUARED, MAX_LIGHTS, MAX_MEDIUM_GATHER_POINTS, MAX_SPP,
    MAX_TOTAL_INTENSITY, exceeds_available_memory, format_bytes,
};
use crate::math::Aabb;
use file::{LightSection, MaterialSection, given, spanned_error};

/// The image to render.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Film {
    /// Pixels across.
    pub width: u32,
    /// Pixels down.
    pub height: u32,
    /// Eye rays per pixel.
    pub spp: u32,
}

/// Where the camera is, independent of the image size.
#[derive(Clone, Copy, Debug)]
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
#[derive(Debug)]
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
    /// What the scene asks for that will not show, each naming its file (and line): MTL keys
    /// lightcuts does not read, a scene without lights. For the user; nothing depends on them.
    pub warnings: Vec<String>,
    /// Every file the scene was made from, each once: the scene file, each OBJ with its MTL
    /// files, the environment map, then the textures. What a scene's
    /// [`Fingerprint`] hashes.
    pub inputs: Vec<PathBuf>,
}

/// A radiance map around the scene and the number of directional lights it becomes.
#[derive(Debug)]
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
    /// Reads a scene file and everything it refers to.
    pub fn load(path: &Path) -> Result<Scene> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::file(path, format!("cannot read scene file: {e}")))?;
        let file = SceneFile::parse(path, &text)?;
        let at = |span: std::ops::Range<usize>, message: String| {
            spanned_error(path, &text, span, message)
        };
        let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();

        let film_span = file.film.span();
        let f = file.film.into_inner();
        for (key, value) in [("width", &f.width), ("height", &f.height), ("spp", &f.spp)] {
            if *value.get_ref() == 0 {
                return Err(at(value.span(), format!("[film] {key} must be at least 1")));
            }
        }
        let film = Film {
            width: f.width.into_inner(),
            height: f.height.into_inner(),
            spp: f.spp.into_inner(),
        };
        if let Some(why) = film.problem() {
            return Err(at(film_span, format!("[film] {why}")));
        }

        let camera_span = file.camera.span();
        let c = file.camera.into_inner();
        let view = View {
            position: Vec3::from(c.position.get_ref().0),
            look_at: Vec3::from(c.look_at.get_ref().0),
            up: Vec3::from(c.up.get_ref().0),
            fov_y_deg: c.fov_y_deg,
            lens: Lens {
                aperture_radius: c.aperture_radius,
                focus_distance: c.focus_distance.unwrap_or_else(|| {
                    (Vec3::from(c.look_at.get_ref().0) - Vec3::from(c.position.get_ref().0))
                        .length()
                }),
            },
            shutter: match &c.shutter {
                None => [0.0, 0.0],
                Some(sh) => match sh.get_ref().as_slice() {
                    &[open, close] if open.is_finite() && close.is_finite() && open <= close => {
                        [open, close]
                    }
                    _ => {
                        return Err(at(
                            sh.span(),
                            format!(
                                "[camera] shutter must be [open, close], two finite numbers with open <= close, found {:?}",
                                sh.get_ref()
                            ),
                        ));
                    }
                },
            },
        };
        let finite = [&c.position, &c.look_at, &c.up]
            .iter()
            .flat_map(|t| t.get_ref().0)
            .all(|x| x.is_finite());
        for (key, value) in [
            ("position", &c.position),
            ("look_at", &c.look_at),
            ("up", &c.up),
        ] {
            if let Some(why) = beyond_coordinate_limit(&value.get_ref().0) {
                return Err(at(value.span(), format!("[camera] {key}: {why}")));
            }
        }
        let Some(camera) = Camera::new(view.position, view.look_at, view.up, view.fov_y_deg, 1, 1)
            .filter(|_| finite)
        else {
            return Err(at(camera_span, "[camera] needs finite values, look_at away from position, up not along the view, and 0 < fov_y_deg < 180".into()));
        };
        if camera.with_lens(view.lens).is_none() {
            return Err(at(
                camera_span,
                format!(
                    "[camera] aperture_radius must be a finite number >= 0 and focus_distance a finite number > 0, found {} and {}",
                    view.lens.aperture_radius, view.lens.focus_distance
                ),
            ));
        }

        let mut materials: Vec<Material> = Vec::new();
        // Where each of `materials` was defined, for errors found once all are loaded.
        let mut origins: Vec<MaterialOrigin> = Vec::new();
        let mut by_name: HashMap<String, usize> = HashMap::new();
        let mut spans: HashMap<String, std::ops::Range<usize>> = HashMap::new();
        let mut defined: HashMap<String, Material> = HashMap::new();
        for m in &file.material {
            let material = material_from_section(m.get_ref()).map_err(|msg| at(m.span(), msg))?;
            spans.insert(material.name.clone(), m.span());
            if defined.insert(material.name.clone(), material).is_some() {
                return Err(at(
                    m.span(),
                    format!("material '{}' is defined twice", m.get_ref().name()),
                ));
            }
        }
        let mut textures = Vec::new();
        let mut texture_paths: HashMap<PathBuf, usize> = HashMap::new();
        let mut geometry = Geometry::default();
        let mut warnings = Vec::new();
        let mut inputs = vec![path.to_path_buf()];
        for mesh in &file.mesh {
            let section = mesh.get_ref();
            let obj_path = dir.join(&section.obj);
            let obj = obj::load_obj(&obj_path)?;
            inputs.push(obj_path.clone());
            inputs.extend(obj.mtl_files.iter().cloned());
            warnings.extend(obj.warnings.iter().cloned());
            // This file's material slots, resolved to scene-wide indices.
            let mut slots = Vec::with_capacity(obj.materials.len());
            for m in &obj.materials {
                let index = match by_name.get(&m.name) {
                    Some(&i) => i,
                    None => {
                        let material = match defined.get(&m.name) {
                            Some(d) => {
                                origins.push(MaterialOrigin::Scene(spans[&m.name].clone()));
                                d.clone()
                            }
                            None => {
                                origins.push(match obj.ke_lines.get(&m.name) {
                                    Some((mtl, line)) => MaterialOrigin::Mtl(mtl.clone(), *line),
                                    None => MaterialOrigin::Obj(obj_path.clone()),
                                });
                                material_from_mtl(
                                    m,
                                    &obj.mtl_dir,
                                    &obj_path,
                                    &mut textures,
                                    &mut texture_paths,
                                )?
                            }
                        };
                        materials.push(material);
                        by_name.insert(m.name.clone(), materials.len() - 1);
                        materials.len() - 1
                    }
                };
                slots.push(index);
            }
            let forced = match &section.material {
                Some(name) => Some(match (by_name.get(name), defined.get(name)) {
                    (Some(&i), _) => i,
                    (None, Some(d)) => {
                        origins.push(MaterialOrigin::Scene(spans[name].clone()));
                        materials.push(d.clone());
                        by_name.insert(name.clone(), materials.len() - 1);
                        materials.len() - 1
                    }
                    (None, None) => {
                        return Err(at(
                            mesh.span(),
                            format!("[[mesh]] material '{name}' is not defined"),
                        ));
                    }
                }),
                None => None,
            };
            let base = geometry.positions.len() as u32;
            let first_triangle = geometry.triangles.len();
            let displacement = match &section.translate_end {
                None => Vec3::ZERO,
                Some(t) => {
                    let v = t.get_ref().0;
                    if let Some(why) = beyond_coordinate_limit(&v).or_else(|| {
                        (!v.iter().all(|x| x.is_finite())).then(|| "must be finite".to_string())
                    }) {
                        return Err(at(t.span(), format!("[[mesh]] translate_end: {why}")));
                    }
                    // A closed shutter sees the mesh at its OBJ position only.
                    if view.shutter_open() {
                        Vec3::from(v)
                    } else {
                        Vec3::ZERO
                    }
                }
            };
            if displacement != Vec3::ZERO || !geometry.motion.is_empty() {
                geometry.motion.resize(geometry.positions.len(), Vec3::ZERO);
                geometry
                    .motion
                    .extend(std::iter::repeat_n(displacement, obj.positions.len()));
            }
            geometry.positions.extend(&obj.positions);
            geometry.uvs.extend(&obj.uvs);
            for (t, slot) in obj.triangles.iter().zip(&obj.triangle_materials) {
                let index = match (forced, slot) {
                    (Some(i), _) => i,
                    (None, Some(s)) => slots[*s],
                    (None, None) => *by_name.entry("default".into()).or_insert_with(|| {
                        origins.push(MaterialOrigin::Obj(obj_path.clone()));
                        materials.push(Material::diffuse("default", Vec3::splat(DEFAULT_ALBEDO)));
                        materials.len() - 1
                    }),
                };
                geometry.triangles.push(t.map(|i| i + base));
                geometry.triangle_materials.push(index as u32);
            }
            // Area lights are sampled once, at shutter open: an emitter that moves would
            // leave its light behind.
            if displacement != Vec3::ZERO
                && geometry.triangle_materials[first_triangle..]
                    .iter()
                    .any(|&m| materials[m as usize].emission.max_element() > 0.0)
            {
                return Err(at(
                    mesh.span(),
                    format!(
                        "[[mesh]] translate_end: '{}' has emissive faces, and moving emitters are not supported (their area lights would stay at the shutter-open position)",
                        section.obj
                    ),
                ));
            }
        }

        let mut lights = LightSet::default();
        for l in &file.light {
            let bad = |what: &str| at(l.span(), format!("[[light]] {what}"));
            let vectors: Vec<(&str, &[f32; 3])> = match l.get_ref() {
                LightSection::Point { position, .. } => vec![("position", position)],
                LightSection::Oriented {
                    position, normal, ..
                } => vec![("position", position), ("normal", normal)],
                LightSection::Directional { direction, .. } => vec![("direction", direction)],
            };
            for (key, value) in vectors {
                if let Some(why) = beyond_coordinate_limit(value) {
                    return Err(bad(&format!("{key}: {why}")));
                }
            }
            let rgb_ok = |c: &[f32; 3]| c.iter().all(|x| x.is_finite() && *x >= 0.0);
            let vec_ok =
                |v: &[f32; 3]| v.iter().all(|x| x.is_finite()) && Vec3::from(*v).length() > 0.0;
            match l.get_ref() {
                LightSection::Point {
                    position,
                    intensity,
                } => {
                    if !position.iter().all(|x| x.is_finite()) || !rgb_ok(intensity) {
                        return Err(bad(
                            "point: position must be finite and intensity finite and non-negative",
                        ));
                    }
                    lights.omni.push(OmniLight {
                        position: Vec3::from(*position),
                        intensity: Vec3::from(*intensity),
                    });
                }
                LightSection::Oriented {
                    position,
                    normal,
                    intensity,
                } => {
                    if !position.iter().all(|x| x.is_finite())
                        || !vec_ok(normal)
                        || !rgb_ok(intensity)
                    {
                        return Err(bad(
                            "oriented: position must be finite, normal non-zero, intensity finite and non-negative",
                        ));
                    }
                    lights.oriented.push(OrientedLight {
                        position: Vec3::from(*position),
                        normal: Vec3::from(*normal).normalize(),
                        intensity: Vec3::from(*intensity),
                        clamp_distance_squared: 0.0,
                    });
                }
                LightSection::Directional {
                    direction,
                    intensity,
                } => {
                    if !vec_ok(direction) || !rgb_ok(intensity) {
                        return Err(bad(
                            "directional: direction must be non-zero and intensity finite and non-negative",
                        ));
                    }
                    lights.directional.push(DirectionalLight {
                        direction: Vec3::from(*direction).normalize(),
                        intensity: Vec3::from(*intensity),
                    });
                }
            }
        }

        let whole = |value: &toml::Spanned<i64>, key: &str, min: u32| {
            let v = *value.get_ref();
            if (min as i64..=u32::MAX as i64).contains(&v) {
                Ok(v as u32)
            } else {
                Err(at(
                    value.span(),
                    format!("{key} must be a whole number >= {min}, found {v}"),
                ))
            }
        };
        // A count of lights, at most the limit of all lights together.
        let lights_count = |value: &toml::Spanned<i64>, key: &str, min: u32| {
            let v = whole(value, key, min)?;
            match too_many_lights(key, v as u64) {
                Some(why) => Err(at(value.span(), why)),
                None => Ok(v),
            }
        };
        let finite = |value: &toml::Spanned<f32>, key: &str, min: f32| {
            let v = *value.get_ref();
            if v.is_finite() && v >= min {
                Ok(v)
            } else {
                Err(at(
                    value.span(),
                    format!("{key} must be a finite number >= {min}, found {v}"),
                ))
            }
        };

        let r = &file.render;
        let settings = Settings {
            method: r.method,
            threshold: given(path, &text, &r.threshold),
            max_cut: given(path, &text, &r.max_cut),
            samples: given(path, &text, &r.samples),
            ward_fraction: given(path, &text, &r.ward_fraction),
        };

        let environment = match &file.environment {
            None => None,
            Some(e) => {
                let section = e.get_ref();
                let lights = lights_count(&section.lights, "[environment] lights", 1)? as usize;
                let scale = finite(&section.scale, "[environment] scale", 0.0)?;
                let rotate = *section.rotate_y_deg.get_ref();
                if !rotate.is_finite() {
                    return Err(at(
                        section.rotate_y_deg.span(),
                        "[environment] rotate_y_deg must be finite".into(),
                    ));
                }
                let map = LatLong::load(&dir.join(&section.exr))?;
                inputs.push(dir.join(&section.exr));
                Some(EnvironmentLight {
                    map: Environment::new(map, scale, rotate),
                    lights,
                })
            }
        };

        let (sky, sun) = match &file.sun {
            None => (None, None),
            Some(s) => {
                let section = s.get_ref();
                let lights = lights_count(&section.sky_lights, "[sun] sky_lights", 1)? as usize;
                if let Some(why) = beyond_coordinate_limit(&section.direction.get_ref().0) {
                    return Err(at(
                        section.direction.span(),
                        format!("[sun] direction: {why}"),
                    ));
                }
                let scale = finite(&section.intensity_scale, "[sun] intensity_scale", 0.0)?;
                let turbidity = *section.turbidity.get_ref();
                if !TURBIDITY_RANGE.contains(&turbidity) {
                    return Err(at(
                        section.turbidity.span(),
                        format!(
                            "[sun] turbidity must be between {} and {} (the sky model's fitted range), found {turbidity}",
                            TURBIDITY_RANGE.start(),
                            TURBIDITY_RANGE.end()
                        ),
                    ));
                }
                let model = Sky::new(Vec3::from(section.direction.get_ref().0), turbidity)
                    .map_err(|msg| at(section.direction.span(), format!("[sun] {msg}")))?;
                let map =
                    LatLong::from_fn(SKY_MAP_WIDTH, SKY_MAP_WIDTH / 2, SKY_MAP_SAMPLES, |d| {
                        model.radiance(d)
                    });
                let sun = DirectionalLight {
                    direction: -model.sun_direction(),
                    intensity: model.sun_irradiance() * scale,
                };
                (
                    Some(EnvironmentLight {
                        map: Environment::new(map, scale, 0.0),
                        lights,
                    }),
                    Some(sun),
                )
            }
        };

        let indirect = match &file.indirect {
            None => IndirectSettings::OFF,
            Some(i) => {
                let section = i.get_ref();
                let max_bounces = whole(&section.max_bounces, "[indirect] max_bounces", 0)?;
                if max_bounces > MAX_BOUNCES {
                    return Err(at(
                        section.max_bounces.span(),
                        format!(
                            "[indirect] max_bounces must be at most {MAX_BOUNCES}, found {max_bounces} \
                             (after 100 diffuse bounces of albedo 0.8 a path carries 2e-10 of its light)"
                        ),
                    ));
                }
                IndirectSettings {
                    vpls: lights_count(&section.vpls, "[indirect] vpls", 0)?,
                    max_bounces,
                    clamp: finite(&section.clamp, "[indirect] clamp", 0.0)?,
                }
            }
        };

        if geometry.moves() && indirect.vpls > 0 {
            let span = file.indirect.as_ref().map_or(0..0, |i| i.span());
            return Err(at(
                span,
                "[indirect] with moving meshes is not supported: the virtual point lights are traced at one time and would stay there; set vpls = 0 or remove translate_end".into(),
            ));
        }

        let medium = match &file.medium {
            None => None,
            Some(m) => medium_from_section(m, &geometry, &at)?,
        };

        let area_samples = &file.area_lights.samples;
        if let Some(why) = too_many_lights("[area_lights] samples", *area_samples.get_ref() as u64)
        {
            return Err(at(area_samples.span(), why));
        }

        let mut textures_read: Vec<(usize, PathBuf)> =
            texture_paths.into_iter().map(|(p, i)| (i, p)).collect();
        textures_read.sort();
        inputs.extend(textures_read.into_iter().map(|(_, p)| p));
        let mut seen = std::collections::HashSet::new();
        inputs.retain(|p| seen.insert(p.clone()));

        let mut scene = Scene {
            path: path.to_path_buf(),
            film,
            view,
            geometry,
            materials,
            textures,
            lights,
            area_light_samples: *area_samples.get_ref(),
            seed: file.render.seed,
            settings,
            environment,
            sky,
            sun,
            indirect,
            medium,
            warnings,
            inputs,
        };
        if scene.light_count() == 0 {
            scene.warnings.push(format!(
                "{}: the scene has no lights (no emissive faces with [area_lights] samples, no \
                 [[light]], [environment] or [sun]): only black will come out",
                path.display()
            ));
        }
        scene.check_intensity(&origins, &at)?;
        scene.check_resources()?;
        Ok(scene)
    }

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

    /// Refuses emitted intensities whose sums or light-tree metrics f32 cannot hold
    /// ([`MAX_TOTAL_INTENSITY`], [`MAX_INTENSITY_TIMES_DIAGONAL_SQUARED`]), naming the
    /// largest contributor. Summed in f64, where they cannot overflow.
    fn check_intensity(
        &self,
        origins: &[MaterialOrigin],
        at: &dyn Fn(std::ops::Range<usize>, String) -> Error,
    ) -> Result<()> {
        // Per material: luminance of the emitted radiance (its texture's brightest texel
        // included) times the area of its triangles, W/sr.
        let mut per_material = vec![0.0f64; self.materials.len()];
        for (tri, &m) in self.geometry.triangle_materials.iter().enumerate() {
            let material = &self.materials[m as usize];
            if material.emission.max_element() <= 0.0 {
                continue;
            }
            let radiance = match material.emission_texture {
                Some(t) => material.emission * self.textures[t].max_value(),
                None => material.emission,
            };
            // The area in f64: in f32 its squared cross product overflows for edges of 4e9.
            let [a, b, c] = self.geometry.triangles[tri]
                .map(|i| self.geometry.positions[i as usize].as_dvec3());
            let area = 0.5 * (b - a).cross(c - a).length();
            per_material[m as usize] += luminance(radiance) as f64 * area;
        }
        let point = |i: Vec3| luminance(i) as f64;
        let finite_lights = self.lights.omni.iter().map(|l| point(l.intensity));
        let finite_lights =
            finite_lights.chain(self.lights.oriented.iter().map(|l| point(l.intensity)));
        let total: f64 = per_material.iter().sum::<f64>() + finite_lights.sum::<f64>();

        let mut bounds = self.geometry.bounds();
        bounds = bounds.union(crate::math::Aabb::point(self.view.position));
        for l in &self.lights.omni {
            bounds = bounds.union(crate::math::Aabb::point(l.position));
        }
        for l in &self.lights.oriented {
            bounds = bounds.union(crate::math::Aabb::point(l.position));
        }
        let diagonal_squared = bounds.diagonal_squared() as f64;

        let problem = if total > MAX_TOTAL_INTENSITY {
            Some(format!(
                "the lights' total radiant intensity is {total:.3e} W/sr, more than the \
                 {MAX_TOTAL_INTENSITY:e} single-precision sums over many lights can hold"
            ))
        } else if total * diagonal_squared > MAX_INTENSITY_TIMES_DIAGONAL_SQUARED {
            Some(format!(
                "the lights' total radiant intensity ({total:.3e} W/sr) times the scene's \
                 squared diagonal ({diagonal_squared:.3e}) is {:.3e}, more than the \
                 {MAX_INTENSITY_TIMES_DIAGONAL_SQUARED:e} the light trees' single-precision \
                 size metric can hold",
                total * diagonal_squared
            ))
        } else {
            None
        };
        if let Some(problem) = problem {
            let advice = "scale the emission or the scene's units down";
            let (largest, m) = per_material
                .iter()
                .enumerate()
                .map(|(i, v)| (*v, i))
                .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
            let light = self
                .lights
                .omni
                .iter()
                .map(|l| point(l.intensity))
                .chain(self.lights.oriented.iter().map(|l| point(l.intensity)))
                .fold(0.0f64, f64::max);
            if largest >= light {
                let material = &self.materials[m];
                let what = format!(
                    "{problem}; the most from material '{}' (emission {:?} over its faces' \
                     area): {advice}",
                    material.name,
                    material.emission.to_array()
                );
                return Err(match &origins[m] {
                    MaterialOrigin::Scene(span) => at(span.clone(), what),
                    MaterialOrigin::Mtl(mtl, line) => {
                        Error::at_line(mtl, *line, format!("Ke: {what}"))
                    }
                    MaterialOrigin::Obj(obj) => Error::file(obj, what),
                });
            }
            return Err(Error::file(
                &self.path,
                format!("{problem}; the most from a [[light]] of intensity {light:.3e}: {advice}"),
            ));
        }

        // Light at infinity: each directional light's irradiance, the maps' integrals.
        let at_infinity = self
            .lights
            .directional
            .iter()
            .map(|l| point(l.intensity))
            .chain(self.sun.iter().map(|l| point(l.intensity)))
            .chain(
                [&self.environment, &self.sky]
                    .into_iter()
                    .flatten()
                    .map(|e| point(Vec3::from(e.map.integral().map(|c| c as f32)))),
            )
            .sum::<f64>();
        // Written so that NaN fails too.
        if matches!(
            at_infinity.partial_cmp(&MAX_TOTAL_INTENSITY),
            Some(std::cmp::Ordering::Greater) | None
        ) {
            return Err(Error::file(
                &self.path,
                format!(
                    "the light from infinity ([[light]] directional, [environment], [sun]) \
                     sums to an irradiance of {at_infinity:.3e} W/m^2, more than the \
                     {MAX_TOTAL_INTENSITY:e} single-precision sums can hold: scale it down"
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
    /// times or a medium; `light-bvh`'s importance weighs clusters by the cosine at a surface,
    /// which a scattering point in a medium does not have.
    pub fn unsupported(&self, method: Method) -> Option<String> {
        let own_rays = matches!(
            method,
            Method::Swz94 | Method::Fernandez02 | Method::Donikian06
        );
        let what = if own_rays && self.geometry.moves() {
            "motion blur (moving meshes with an open shutter)"
        } else if (own_rays || method == Method::LightBvh) && self.medium.is_some() {
            "a participating medium"
        } else {
            return None;
        };
        Some(format!(
            "--method {} does not support {what}; use brute, lightcuts, mdlc, power{} or ward91",
            method.name(),
            if self.medium.is_some() {
                ""
            } else {
                ", light-bvh"
            }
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

/// `[medium]` checked: `None` if both coefficients are zero (no medium at all).
fn medium_from_section(
    m: &toml::Spanned<file::MediumSection>,
    geometry: &Geometry,
    at: &dyn Fn(std::ops::Range<usize>, String) -> Error,
) -> Result<Option<Medium>> {
    let section = m.get_ref();
    let coefficient = |value: &toml::Spanned<file::Triple>, key: &str| {
        let v = value.get_ref().0;
        if v.iter().all(|x| x.is_finite() && *x >= 0.0) && v.iter().all(|x| *x <= MAX_COORDINATE) {
            Ok(Vec3::from(v))
        } else {
            Err(at(
                value.span(),
                format!(
                    "[medium] {key} must be three finite numbers >= 0 (per scene unit) and at most {MAX_COORDINATE:e}, found {v:?}"
                ),
            ))
        }
    };
    let sigma_a = coefficient(&section.sigma_a, "sigma_a")?;
    let sigma_s = coefficient(&section.sigma_s, "sigma_s")?;
    let count = *section.gather_points.get_ref();
    if !(1..=MAX_MEDIUM_GATHER_POINTS as i64).contains(&count) {
        return Err(at(
            section.gather_points.span(),
            format!(
                "[medium] gather_points must be a whole number from 1 to {MAX_MEDIUM_GATHER_POINTS}, found {count}"
            ),
        ));
    }
    let bounds = match &section.bounds {
        None => geometry.bounds(),
        Some(b) => match b.get_ref().as_slice() {
            [lo, hi] => {
                if let Some(why) =
                    beyond_coordinate_limit(&lo.0).or_else(|| beyond_coordinate_limit(&hi.0))
                {
                    return Err(at(b.span(), format!("[medium] bounds: {why}")));
                }
                Aabb {
                    min: Vec3::from(lo.0),
                    max: Vec3::from(hi.0),
                }
            }
            other => {
                return Err(at(
                    b.span(),
                    format!(
                        "[medium] bounds must be two corners [[x0, y0, z0], [x1, y1, z1]], found {} points",
                        other.len()
                    ),
                ));
            }
        },
    };
    let finite = bounds.min.is_finite() && bounds.max.is_finite();
    if !finite || !bounds.min.cmplt(bounds.max).all() {
        let span = section.bounds.as_ref().map_or(m.span(), |b| b.span());
        return Err(at(
            span,
            format!(
                "[medium] bounds must be a box of non-zero size on every axis, min < max, found {:?} to {:?}{}",
                bounds.min.to_array(),
                bounds.max.to_array(),
                if section.bounds.is_none() {
                    " (the scene's bounds: give bounds explicitly)"
                } else {
                    ""
                }
            ),
        ));
    }
    if sigma_a == Vec3::ZERO && sigma_s == Vec3::ZERO {
        return Ok(None);
    }
    Ok(Some(Medium {
        sigma_a,
        sigma_s,
        bounds,
        gather_points: count as u32,
        placement: section.placement,
    }))
}

/// Where a material was defined: a `[[material]]` of the scene file, the `Ke` line of an MTL
/// file, or an OBJ (its MTL material without `Ke`, or the default material).
enum MaterialOrigin {
    Scene(std::ops::Range<usize>),
    Mtl(PathBuf, usize),
    Obj(PathBuf),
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
fn too_many_lights(key: &str, count: u64) -> Option<String> {
    (count > MAX_LIGHTS).then(|| {
        format!(
            "{key}: {count} lights is more than the {MAX_LIGHTS} a render may have \
             (they would need about {})",
            format_bytes(count as f64 * BYTES_PER_LIGHT as f64)
        )
    })
}

/// Why a position or direction is beyond [`MAX_COORDINATE`], if it is.
fn beyond_coordinate_limit(v: &[f32; 3]) -> Option<String> {
    v.iter().find(|x| x.abs() > MAX_COORDINATE).map(|x| {
        format!(
            "{x:e} is beyond +-{MAX_COORDINATE:e}, the largest coordinate lightcuts takes \
             (the ray tracer's range, with a margin)"
        )
    })
}

fn check_rgb(what: &str, c: [f32; 3], max: f32) -> std::result::Result<Vec3, String> {
    if c.iter().all(|x| x.is_finite() && *x >= 0.0 && *x <= max) {
        Ok(Vec3::from(c))
    } else if max.is_finite() {
        Err(format!(
            "{what} must be between 0 and {max} in each channel, found {c:?}"
        ))
    } else {
        Err(format!(
            "{what} must be finite and non-negative, found {c:?}"
        ))
    }
}

fn material_from_section(m: &MaterialSection) -> std::result::Result<Material, String> {
    let emission = |e: &Option<[f32; 3]>| {
        e.map_or(Ok(Vec3::ZERO), |e| check_rgb("emission", e, f32::INFINITY))
    };
    Ok(match m {
        MaterialSection::Diffuse {
            name,
            albedo,
            emission: e,
        } => Material {
            emission: emission(e)?,
            ..Material::diffuse(name, check_rgb("albedo", *albedo, 1.0)?)
        },
        MaterialSection::Phong {
            name,
            albedo,
            specular,
            exponent,
            emission: e,
        } => {
            if !(exponent.is_finite() && *exponent >= 0.0) {
                return Err(format!(
                    "exponent must be finite and non-negative, found {exponent}"
                ));
            }
            Material {
                lobe: Lobe::Phong {
                    ks: check_rgb("specular", *specular, 1.0)?,
                    exponent: *exponent,
                },
                emission: emission(e)?,
                ..Material::diffuse(name, check_rgb("albedo", *albedo, 1.0)?)
            }
        }
        MaterialSection::Ward {
            name,
            albedo,
            specular,
            roughness,
            emission: e,
        } => {
            if !(roughness.is_finite() && *roughness > 0.0) {
                return Err(format!(
                    "roughness must be finite and positive, found {roughness}"
                ));
            }
            Material {
                lobe: Lobe::Ward {
                    ks: check_rgb("specular", *specular, 1.0)?,
                    alpha: *roughness,
                },
                emission: emission(e)?,
                ..Material::diffuse(name, check_rgb("albedo", *albedo, 1.0)?)
            }
        }
    })
}

/// Our material for an MTL one: Kd, Ks with Ns (Phong), Ke, map_Kd.
fn material_from_mtl(
    m: &tobj::Material,
    mtl_dir: &Path,
    obj_path: &Path,
    textures: &mut Vec<Texture>,
    cache: &mut HashMap<PathBuf, usize>,
) -> Result<Material> {
    let bad = |msg: String| Error::file(obj_path, format!("material '{}': {msg}", m.name));
    let kd = check_rgb("Kd", m.diffuse.unwrap_or([0.0; 3]), 1.0).map_err(bad)?;
    let ks = check_rgb("Ks", m.specular.unwrap_or([0.0; 3]), 1.0).map_err(bad)?;
    let map_ke = m.unknown_param.get("map_Ke");
    // `map_Ke` without `Ke` means the texture is the radiance: Ke defaults to 1 then.
    let default_ke = if map_ke.is_some() { [1.0; 3] } else { [0.0; 3] };
    let emission = check_rgb("Ke", m.emissive.unwrap_or(default_ke), f32::INFINITY).map_err(bad)?;
    let lobe = if ks.max_element() > 0.0 {
        let exponent = m.shininess.unwrap_or(1.0);
        if !(exponent.is_finite() && exponent >= 0.0) {
            return Err(bad(format!(
                "Ns must be finite and non-negative, found {exponent}"
            )));
        }
        Lobe::Phong { ks, exponent }
    } else {
        Lobe::None
    };
    let mut texture = |name: &String| -> Result<usize> {
        let path = mtl_dir.join(name.trim());
        Ok(match cache.get(&path) {
            Some(&i) => i,
            None => {
                textures.push(Texture::load(&path)?);
                cache.insert(path, textures.len() - 1);
                textures.len() - 1
            }
        })
    };
    let kd_texture = m.diffuse_texture.as_ref().map(&mut texture).transpose()?;
    let emission_texture = map_ke.map(&mut texture).transpose()?;
    Ok(Material {
        name: m.name.clone(),
        kd,
        kd_texture,
        lobe,
        emission,
        emission_texture,
    })
}
