//! The scene file: TOML, parsed into plain structs, with no resource loaded yet. Unknown keys
//! are errors. Every key is documented in `docs/scene-format.md`.

use std::ops::Range;
use std::path::Path;

use serde::Deserialize;
use toml::Spanned;

use super::settings::{Given, Method, Origin};
use crate::error::{Error, Result};

/// A parsed scene file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// `[film]`.
    pub film: Spanned<FilmSection>,
    /// `[camera]`.
    pub camera: Spanned<CameraSection>,
    /// `[[mesh]]`, any number.
    #[serde(default)]
    pub mesh: Vec<Spanned<MeshSection>>,
    /// `[[material]]`, any number.
    #[serde(default)]
    pub material: Vec<Spanned<MaterialSection>>,
    /// `[[light]]`, any number.
    #[serde(default)]
    pub light: Vec<Spanned<LightSection>>,
    /// `[area_lights]`.
    #[serde(default)]
    pub area_lights: AreaLightsSection,
    /// `[[portal]]`, any number.
    #[serde(default)]
    pub portal: Vec<Spanned<PortalSection>>,
    /// `[environment]`.
    pub environment: Option<Spanned<EnvironmentSection>>,
    /// `[sun]`.
    pub sun: Option<Spanned<SunSection>>,
    /// `[indirect]`.
    pub indirect: Option<Spanned<IndirectSection>>,
    /// `[medium]`.
    pub medium: Option<Spanned<MediumSection>>,
    /// `[render]`.
    #[serde(default)]
    pub render: RenderSection,
}

/// `[film]`: the image.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FilmSection {
    /// Pixels across.
    pub width: Spanned<u32>,
    /// Pixels down.
    pub height: Spanned<u32>,
    /// Eye rays per pixel: 1 through the pixel centre, more stratified over the pixel.
    #[serde(default = "one")]
    pub spp: Spanned<u32>,
}

fn one() -> Spanned<u32> {
    Spanned::new(0..0, 1)
}

/// `[camera]`: a pinhole camera, or a thin lens when `aperture_radius` > 0.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSection {
    /// Eye position.
    pub position: Spanned<Triple>,
    /// A point the camera looks at.
    pub look_at: Spanned<Triple>,
    /// Up direction (default +y).
    #[serde(default = "y_up")]
    pub up: Spanned<Triple>,
    /// Vertical field of view, degrees.
    pub fov_y_deg: f32,
    /// Radius of the thin lens's aperture, world units (default 0: a pinhole).
    #[serde(default)]
    pub aperture_radius: f32,
    /// Distance of the plane of focus along the view direction, world units (default: the
    /// distance to `look_at`).
    pub focus_distance: Option<f32>,
    /// `[open, close]`: the interval the shutter is open over (default `[0, 0]`: no motion
    /// blur). Meshes move from their OBJ position at open to `translate_end` at close.
    pub shutter: Option<Spanned<Vec<f32>>>,
}

fn y_up() -> Spanned<Triple> {
    Spanned::new(0..0, Triple([0.0, 1.0, 0.0]))
}

/// Exactly three numbers. Serde reads a `[f32; 3]` field of a plain table as the first three
/// elements of a longer array and ignores the rest (only the tagged sections, buffered by
/// serde, check the length), so such fields take this instead.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triple(pub [f32; 3]);

impl<'de> Deserialize<'de> for Triple {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Triple, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = Triple;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an array of 3 numbers")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<Triple, A::Error> {
                let mut values = [0.0f32; 3];
                let mut n = 0;
                while let Some(x) = seq.next_element::<f32>()? {
                    if n < 3 {
                        values[n] = x;
                    }
                    n += 1;
                }
                if n == 3 {
                    Ok(Triple(values))
                } else {
                    Err(serde::de::Error::invalid_length(n, &self))
                }
            }
        }
        deserializer.deserialize_seq(Visitor)
    }
}

/// `[[mesh]]`: an OBJ file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshSection {
    /// Path of the OBJ file, relative to the scene file.
    pub obj: String,
    /// If given, every face of this mesh uses the material of this name.
    pub material: Option<String>,
    /// How far the mesh moves over the shutter, scene units (default: it stays put).
    pub translate_end: Option<Spanned<Triple>>,
}

/// `[[material]]`: defines a material, or overrides the MTL material of the same name.
#[derive(Debug, Deserialize)]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields)]
pub enum MaterialSection {
    /// Lambertian.
    Diffuse {
        /// Name faces refer to.
        name: String,
        /// Reflectance, each channel in [0, 1].
        albedo: [f32; 3],
        /// Emitted radiance (makes the faces an area light).
        emission: Option<[f32; 3]>,
    },
    /// Diffuse plus an energy-normalised Phong lobe.
    Phong {
        /// Name faces refer to.
        name: String,
        /// Diffuse reflectance.
        #[serde(default)]
        albedo: [f32; 3],
        /// Specular reflectance.
        specular: [f32; 3],
        /// Phong exponent.
        exponent: f32,
        /// Emitted radiance.
        emission: Option<[f32; 3]>,
    },
    /// Diffuse plus an isotropic Ward lobe.
    Ward {
        /// Name faces refer to.
        name: String,
        /// Diffuse reflectance.
        #[serde(default)]
        albedo: [f32; 3],
        /// Specular reflectance.
        specular: [f32; 3],
        /// RMS slope of the microfacets (alpha), > 0.
        roughness: f32,
        /// Emitted radiance.
        emission: Option<[f32; 3]>,
    },
}

impl MaterialSection {
    /// The material's name.
    pub fn name(&self) -> &str {
        match self {
            MaterialSection::Diffuse { name, .. }
            | MaterialSection::Phong { name, .. }
            | MaterialSection::Ward { name, .. } => name,
        }
    }
}

/// `[[light]]`: one explicit point light.
#[derive(Debug, Deserialize)]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields)]
pub enum LightSection {
    /// Omni light radiating equally in all directions.
    Point {
        /// Position.
        position: [f32; 3],
        /// Radiant intensity, W/sr per channel.
        intensity: [f32; 3],
    },
    /// A cosine emitter (like one sample of an area light).
    Oriented {
        /// Position.
        position: [f32; 3],
        /// The direction it faces.
        normal: [f32; 3],
        /// Radiant intensity along the normal, W/sr per channel.
        intensity: [f32; 3],
    },
    /// A light at infinity.
    Directional {
        /// The direction the light travels.
        direction: [f32; 3],
        /// Irradiance on a surface facing the light, W/m^2 per channel.
        intensity: [f32; 3],
    },
}

/// `[[portal]]`: an opening through which light from infinitely far away gets in.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PortalSection {
    /// One corner.
    pub corner: Spanned<Triple>,
    /// The edge from the corner along one side.
    pub u: Spanned<Triple>,
    /// The edge from the corner along the other side.
    pub v: Spanned<Triple>,
}

/// `[area_lights]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AreaLightsSection {
    /// Oriented point lights placed over all emissive triangles together; 0 turns them off.
    #[serde(default = "default_area_samples")]
    pub samples: Spanned<u32>,
}

fn default_area_samples() -> Spanned<u32> {
    Spanned::new(0..0, 4608)
}

impl Default for AreaLightsSection {
    fn default() -> Self {
        AreaLightsSection {
            samples: default_area_samples(),
        }
    }
}

/// `[environment]`: a lat-long HDR radiance map around the scene.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentSection {
    /// Path of the OpenEXR map, relative to the scene file.
    pub exr: String,
    /// Multiplies the map's radiance.
    #[serde(default = "unit")]
    pub scale: Spanned<f32>,
    /// Turns the map about +y, degrees.
    #[serde(default = "zero")]
    pub rotate_y_deg: Spanned<f32>,
    /// Directional lights the map becomes.
    #[serde(default = "default_environment_lights")]
    pub lights: Spanned<i64>,
}

fn zero() -> Spanned<f32> {
    Spanned::new(0..0, 0.0)
}

fn unit() -> Spanned<f32> {
    Spanned::new(0..0, 1.0)
}

fn default_environment_lights() -> Spanned<i64> {
    Spanned::new(0..0, 3000)
}

/// `[sun]`: the sun and the analytic sky of Preetham et al. 1999.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SunSection {
    /// Direction toward the sun (any length but 0), above the horizon (+y up).
    pub direction: Spanned<Triple>,
    /// Atmospheric turbidity, 1.7 to 10.
    #[serde(default = "default_turbidity")]
    pub turbidity: Spanned<f32>,
    /// Multiplies the sun and the sky (1: kcd/m^2 and klx).
    #[serde(default = "unit")]
    pub intensity_scale: Spanned<f32>,
    /// Directional lights the sky becomes.
    #[serde(default = "default_sky_lights")]
    pub sky_lights: Spanned<i64>,
}

fn default_turbidity() -> Spanned<f32> {
    Spanned::new(0..0, 3.0)
}

fn default_sky_lights() -> Spanned<i64> {
    Spanned::new(0..0, 1000)
}

/// `[indirect]`: indirect light by instant radiosity.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IndirectSection {
    /// Virtual point lights to create; 0 turns indirect light off.
    #[serde(default = "default_vpls")]
    pub vpls: Spanned<i64>,
    /// Diffuse reflections a light path may make, each leaving a VPL.
    #[serde(default = "default_bounces")]
    pub max_bounces: Spanned<i64>,
    /// Smallest distance a VPL's G uses, as a fraction of the scene's diagonal; 0: none.
    #[serde(default = "default_clamp")]
    pub clamp: Spanned<f32>,
}

fn default_vpls() -> Spanned<i64> {
    Spanned::new(0..0, 50_000)
}

fn default_bounces() -> Spanned<i64> {
    Spanned::new(0..0, 3)
}

fn default_clamp() -> Spanned<f32> {
    Spanned::new(0..0, 0.01)
}

/// `[medium]`: a homogeneous participating medium in a box, single scattering with the
/// isotropic phase function.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MediumSection {
    /// Absorption coefficient per channel, per scene unit.
    pub sigma_a: Spanned<Triple>,
    /// Scattering coefficient per channel, per scene unit.
    pub sigma_s: Spanned<Triple>,
    /// `[[x0, y0, z0], [x1, y1, z1]]`, the box holding the medium (default: the scene's
    /// bounds).
    pub bounds: Option<Spanned<Vec<Triple>>>,
    /// Scattering points per eye ray along its path through the medium.
    #[serde(default = "default_gather_points")]
    pub gather_points: Spanned<i64>,
    /// `"transmittance"` (default) or `"distance"`: how the scattering points are spread.
    #[serde(default = "default_placement")]
    pub placement: super::medium::Placement,
}

fn default_placement() -> super::medium::Placement {
    super::medium::Placement::Transmittance
}

fn default_gather_points() -> Spanned<i64> {
    Spanned::new(0..0, 16)
}

/// `[render]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderSection {
    /// The integrator.
    #[serde(default)]
    pub method: Method,
    /// Seed of every random number of the render.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Lightcuts: refine while a cluster's error bound exceeds this fraction of the estimate.
    #[serde(default = "default_threshold")]
    pub threshold: Spanned<f32>,
    /// Lightcuts: the largest cut.
    #[serde(default = "default_max_cut")]
    pub max_cut: Spanned<i64>,
    /// The Monte Carlo methods: lights sampled per shading point.
    #[serde(default = "default_samples")]
    pub samples: Spanned<i64>,
    /// ward91: stop testing when the untested lights' share of the unoccluded total is below
    /// this.
    #[serde(default = "default_ward_fraction")]
    pub ward_fraction: Spanned<f32>,
    /// reconstruction: pixels between the image samples that get full cuts.
    #[serde(default = "default_spacing")]
    pub spacing: Spanned<i64>,
}

fn default_threshold() -> Spanned<f32> {
    Spanned::new(0..0, 0.02)
}

fn default_max_cut() -> Spanned<i64> {
    Spanned::new(0..0, 1000)
}

fn default_samples() -> Spanned<i64> {
    Spanned::new(0..0, 16)
}

fn default_ward_fraction() -> Spanned<f32> {
    Spanned::new(0..0, 0.1)
}

fn default_spacing() -> Spanned<i64> {
    Spanned::new(0..0, 4)
}

fn default_seed() -> u64 {
    1
}

impl Default for RenderSection {
    fn default() -> Self {
        RenderSection {
            method: Method::default(),
            seed: default_seed(),
            threshold: default_threshold(),
            max_cut: default_max_cut(),
            samples: default_samples(),
            ward_fraction: default_ward_fraction(),
            spacing: default_spacing(),
        }
    }
}

impl SceneFile {
    /// Parses scene text; errors name `path` and the line and column.
    pub fn parse(path: &Path, text: &str) -> Result<SceneFile> {
        toml::from_str(text).map_err(|e| {
            let message = e.message().to_string();
            match e.span() {
                Some(span) => spanned_error(path, text, span, message),
                None => Error::file(path, message),
            }
        })
    }
}

/// An error at the start of byte range `span` of `text`.
pub fn spanned_error(path: &Path, text: &str, span: Range<usize>, message: String) -> Error {
    let (line, column) = line_and_column(text, span);
    Error::Input {
        path: path.to_path_buf(),
        line: Some(line),
        column: Some(column),
        message,
    }
}

/// Line and column (from 1) of the start of `span` in `text`.
fn line_and_column(text: &str, span: Range<usize>) -> (usize, usize) {
    let start = span.start.min(text.len());
    let before = &text[..start];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// A value of the scene file `path` (text `text`) with where it was written; a default (the
/// empty span the defaults carry) has no place in the file.
pub fn given<T: Copy>(path: &Path, text: &str, value: &Spanned<T>) -> Given<T> {
    let span = value.span();
    let origin = if span.is_empty() {
        Origin::Default
    } else {
        let (line, column) = line_and_column(text, span);
        Origin::Scene {
            path: path.to_path_buf(),
            line,
            column,
        }
    };
    Given {
        value: *value.get_ref(),
        origin,
    }
}
