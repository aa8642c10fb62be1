//! Loading a scene file into a [`Scene`]: one function per section of the file, each
//! checking its keys and naming the file, line and key of a bad value (`sections.rs`; the
//! meshes and their materials in `meshes.rs`), then the checks of the whole (intensities,
//! resources).

mod meshes;
mod sections;

use std::path::{Path, PathBuf};

use glam::Vec3;

use super::file::{given, spanned_error};
use super::{IndirectSettings, Scene, SceneFile, Settings, too_many_lights};
use crate::color::luminance;
use crate::error::{Error, Result};
use crate::limits::{MAX_INTENSITY_TIMES_DIAGONAL_SQUARED, MAX_TOTAL_INTENSITY};
use meshes::{MaterialOrigin, Meshes, meshes};
use sections::{
    environment, film, indirect, medium_from_section, point_lights, portals, sun_and_sky, view,
};

/// The scene file being read: where an error points to.
pub(super) struct Source<'a> {
    path: &'a Path,
    text: &'a str,
}

impl Source<'_> {
    /// An error at the start of byte range `span` of the file.
    pub(super) fn at(&self, span: std::ops::Range<usize>, message: String) -> Error {
        spanned_error(self.path, self.text, span, message)
    }

    /// A whole number of at least `min` that fits a `u32`.
    pub(super) fn whole(&self, value: &toml::Spanned<i64>, key: &str, min: u32) -> Result<u32> {
        let v = *value.get_ref();
        if (min as i64..=u32::MAX as i64).contains(&v) {
            Ok(v as u32)
        } else {
            Err(self.at(
                value.span(),
                format!("{key} must be a whole number >= {min}, found {v}"),
            ))
        }
    }

    /// A count of lights, at most the limit of all lights together.
    pub(super) fn lights_count(
        &self,
        value: &toml::Spanned<i64>,
        key: &str,
        min: u32,
    ) -> Result<u32> {
        let v = self.whole(value, key, min)?;
        match too_many_lights(key, v as u64) {
            Some(why) => Err(self.at(value.span(), why)),
            None => Ok(v),
        }
    }

    /// A finite number of at least `min`.
    pub(super) fn finite(&self, value: &toml::Spanned<f32>, key: &str, min: f32) -> Result<f32> {
        let v = *value.get_ref();
        if v.is_finite() && v >= min {
            Ok(v)
        } else {
            Err(self.at(
                value.span(),
                format!("{key} must be a finite number >= {min}, found {v}"),
            ))
        }
    }
}

impl Scene {
    /// Reads a scene file and everything it refers to.
    pub fn load(path: &Path) -> Result<Scene> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::file(path, format!("cannot read scene file: {e}")))?;
        let file = SceneFile::parse(path, &text)?;
        let src = Source { path, text: &text };
        let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();

        let film = film(&src, file.film)?;
        let view = view(&src, file.camera)?;
        let Meshes {
            materials,
            origins,
            textures,
            texture_paths,
            geometry,
            warnings,
            inputs: mesh_inputs,
        } = meshes(&src, &file.material, &file.mesh, &dir, &view)?;
        let mut inputs = vec![path.to_path_buf()];
        inputs.extend(mesh_inputs);
        let lights = point_lights(&src, &file.light)?;
        let r = &file.render;
        let settings = Settings {
            method: r.method,
            threshold: given(path, &text, &r.threshold),
            max_cut: given(path, &text, &r.max_cut),
            samples: given(path, &text, &r.samples),
            ward_fraction: given(path, &text, &r.ward_fraction),
            spacing: given(path, &text, &r.spacing),
        };
        let environment = match &file.environment {
            None => None,
            Some(e) => {
                inputs.push(dir.join(&e.get_ref().exr));
                Some(environment(&src, e.get_ref(), &dir)?)
            }
        };
        let (sky, sun) = match &file.sun {
            None => (None, None),
            Some(s) => {
                let (sky, sun) = sun_and_sky(&src, s.get_ref())?;
                (Some(sky), Some(sun))
            }
        };
        let indirect = match &file.indirect {
            None => IndirectSettings::OFF,
            Some(i) => indirect(&src, i.get_ref())?,
        };
        let at = |span, message| src.at(span, message);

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

        let portals = portals(&src, &file.portal)?.into();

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
            portals,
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
}
