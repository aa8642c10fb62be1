//! The `[[material]]` and `[[mesh]]` sections: every OBJ with its MTL files, materials
//! resolved by name, textures read once, the meshes' motion over the shutter.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use glam::Vec3;

use super::Source;
use super::sections::beyond_coordinate_limit;
use crate::error::{Error, Result};
use crate::scene::file::{MaterialSection, MeshSection};
use crate::scene::{DEFAULT_ALBEDO, Geometry, Lobe, Material, Texture, View, obj};

/// What the meshes and materials of a scene file make.
pub(super) struct Meshes {
    pub(super) materials: Vec<Material>,
    /// Where each of `materials` was defined, for errors found once all are loaded.
    pub(super) origins: Vec<MaterialOrigin>,
    pub(super) textures: Vec<Texture>,
    /// Every texture file read, and its index in `textures`.
    pub(super) texture_paths: HashMap<PathBuf, usize>,
    pub(super) geometry: Geometry,
    pub(super) warnings: Vec<String>,
    /// The OBJ and MTL files read.
    pub(super) inputs: Vec<PathBuf>,
}

/// The `[[material]]` sections and the `[[mesh]]` sections with their OBJ and MTL files.
pub(super) fn meshes(
    src: &Source,
    material_sections: &[toml::Spanned<MaterialSection>],
    mesh_sections: &[toml::Spanned<MeshSection>],
    dir: &Path,
    view: &View,
) -> Result<Meshes> {
    let at = |span, message| src.at(span, message);
    let mut materials: Vec<Material> = Vec::new();
    // Where each of `materials` was defined, for errors found once all are loaded.
    let mut origins: Vec<MaterialOrigin> = Vec::new();
    let mut by_name: HashMap<String, usize> = HashMap::new();
    let mut spans: HashMap<String, std::ops::Range<usize>> = HashMap::new();
    let mut defined: HashMap<String, Material> = HashMap::new();
    for m in material_sections {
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
    let mut inputs = Vec::new();
    for mesh in mesh_sections {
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
    }
    Ok(Meshes {
        materials,
        origins,
        textures,
        texture_paths,
        geometry,
        warnings,
        inputs,
    })
}

/// Where a material was defined: a `[[material]]` of the scene file, the `Ke` line of an MTL
/// file, or an OBJ (its MTL material without `Ke`, or the default material).
pub(super) enum MaterialOrigin {
    Scene(std::ops::Range<usize>),
    Mtl(PathBuf, usize),
    Obj(PathBuf),
}

pub(super) fn check_rgb(what: &str, c: [f32; 3], max: f32) -> std::result::Result<Vec3, String> {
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

pub(super) fn material_from_section(m: &MaterialSection) -> std::result::Result<Material, String> {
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
pub(super) fn material_from_mtl(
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
