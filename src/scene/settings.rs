//! The integrator and its settings: as given (the scene's `[render]` section, then the
//! command line's flags over it, each value remembering where it came from), and as the
//! renderer takes them ([`MethodSettings`]: one variant per method, holding only what that
//! method uses), validated once, where the two are merged.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The two knobs of cut selection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CutSettings {
    /// Refine while the largest cluster bound exceeds this fraction of the estimate (0.02:
    /// Weber's law).
    pub threshold: f32,
    /// Stop refining at this many clusters in the cut.
    pub max_cut: u32,
}

impl Default for CutSettings {
    fn default() -> Self {
        CutSettings {
            threshold: 0.02,
            max_cut: 1000,
        }
    }
}

/// The integrators: the exact reference, Lightcuts, multidimensional lightcuts, and the
/// methods they are compared against.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Method {
    /// Exact: every light, one shadow ray each.
    #[default]
    #[serde(rename = "brute")]
    Brute,
    /// Lightcuts: a cut through the light trees per shading point.
    #[serde(rename = "lightcuts")]
    Lightcuts,
    /// Multidimensional lightcuts: one cut per pixel through the product of its gather points
    /// and the light trees.
    #[serde(rename = "mdlc")]
    Mdlc,
    /// Monte Carlo: lights drawn in proportion to their power.
    #[serde(rename = "power")]
    Power,
    /// Monte Carlo: stochastic descents of the light trees by importance (Conty Estevez and
    /// Kulla 2018).
    #[serde(rename = "light-bvh")]
    LightBvh,
    /// Ward's adaptive shadow testing (1991).
    #[serde(rename = "ward91")]
    Ward91,
    /// Shirley, Wang and Zimmerman (1994): important lights per region, the rest sampled.
    #[serde(rename = "swz94")]
    Swz94,
    /// Fernandez, Bala and Greenberg (2002): per-region visibility classes and blocker lists.
    #[serde(rename = "fernandez02")]
    Fernandez02,
    /// Donikian et al. (2006): iterative adaptive sampling per image block.
    #[serde(rename = "donikian06")]
    Donikian06,
    /// Lightcuts' reconstruction cuts (Walter et al. 2005, section 5): full cuts at sparse
    /// image samples, the other eye rays' cuts taking visibility from them.
    #[serde(rename = "reconstruction")]
    Reconstruction,
}

impl Method {
    /// Every method, in the order the documentation lists them.
    pub const ALL: [Method; 10] = [
        Method::Brute,
        Method::Lightcuts,
        Method::Mdlc,
        Method::Power,
        Method::LightBvh,
        Method::Ward91,
        Method::Swz94,
        Method::Fernandez02,
        Method::Donikian06,
        Method::Reconstruction,
    ];

    /// Whether the method pays for work per tile (swz94, fernandez02, donikian06) or for image
    /// samples shared by the pixels around them (reconstruction): scattered pixels do not
    /// share that work, so their time on them does not predict their time on the frame (the
    /// report times such methods on a crop; `render --tile` deals their regions whole).
    pub fn per_tile(self) -> bool {
        matches!(
            self,
            Method::Swz94 | Method::Fernandez02 | Method::Donikian06 | Method::Reconstruction
        )
    }

    /// The name used in scene files, the CLI and the stats.
    pub fn name(self) -> &'static str {
        match self {
            Method::Brute => "brute",
            Method::Lightcuts => "lightcuts",
            Method::Mdlc => "mdlc",
            Method::Power => "power",
            Method::LightBvh => "light-bvh",
            Method::Ward91 => "ward91",
            Method::Swz94 => "swz94",
            Method::Fernandez02 => "fernandez02",
            Method::Donikian06 => "donikian06",
            Method::Reconstruction => "reconstruction",
        }
    }

    /// The method called `name`, or a message listing the names.
    pub fn from_name(name: &str) -> std::result::Result<Method, String> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| {
                let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
                format!(
                    "unknown method '{name}': expected one of {}",
                    names.join(", ")
                )
            })
    }

    /// Whether the method needs the light trees (built before rendering, so that their time
    /// is not counted as render time).
    pub fn uses_trees(self) -> bool {
        matches!(
            self,
            Method::Lightcuts | Method::Mdlc | Method::LightBvh | Method::Reconstruction
        )
    }
}

/// Where a setting's value came from, so that a bad value is reported where it was written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Origin {
    /// The built-in default.
    Default,
    /// A key of the scene file.
    Scene {
        /// The scene file.
        path: PathBuf,
        /// Line of the value, from 1.
        line: usize,
        /// Column of the value, from 1.
        column: usize,
    },
    /// A command-line flag.
    Flag,
}

/// A value as given, with where it came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Given<T> {
    /// The value.
    pub value: T,
    /// Where it came from.
    pub origin: Origin,
}

impl<T> Given<T> {
    /// The built-in default `value`.
    pub fn default_value(value: T) -> Given<T> {
        Given {
            value,
            origin: Origin::Default,
        }
    }

    /// Replaces the value with a command-line flag's, if given.
    pub fn flag(&mut self, value: Option<T>) {
        if let Some(value) = value {
            *self = Given {
                value,
                origin: Origin::Flag,
            };
        }
    }
}

/// The integrator settings as given: `[render] method`, `threshold`, `max_cut`, `samples` and
/// `ward_fraction`, each overridden by its flag. [`Settings::resolve`] checks them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// The integrator.
    pub method: Method,
    /// Lightcuts and mdlc: refine while a bound exceeds this fraction of the estimate.
    pub threshold: Given<f32>,
    /// Lightcuts: clusters per shading point; mdlc: pairs per pixel.
    pub max_cut: Given<i64>,
    /// Power, light-bvh, swz94: lights drawn per shading point; fernandez02: sample points
    /// per region; donikian06: light samples per pixel per pass.
    pub samples: Given<i64>,
    /// Ward91: the untested share of the unoccluded total.
    pub ward_fraction: Given<f32>,
    /// Reconstruction: pixels between the image samples that get full cuts.
    pub spacing: Given<i64>,
}

impl Default for Settings {
    fn default() -> Settings {
        let cut = CutSettings::default();
        Settings {
            method: Method::default(),
            threshold: Given::default_value(cut.threshold),
            max_cut: Given::default_value(cut.max_cut as i64),
            samples: Given::default_value(DEFAULT_SAMPLES as i64),
            ward_fraction: Given::default_value(DEFAULT_WARD_FRACTION),
            spacing: Given::default_value(DEFAULT_SPACING as i64),
        }
    }
}

/// Lights drawn per shading point by the Monte Carlo methods unless told otherwise.
pub const DEFAULT_SAMPLES: u32 = 16;
/// Ward91's untested share unless told otherwise.
pub const DEFAULT_WARD_FRACTION: f32 = 0.1;
/// Reconstruction cuts' sample spacing, pixels, unless told otherwise.
pub const DEFAULT_SPACING: u32 = 4;
/// The largest spacing: beyond it the samples are too far apart to say anything of a pixel.
pub const MAX_SPACING: u32 = 1024;

/// An integrator with the settings it uses, checked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MethodSettings {
    /// Brute force: nothing to set.
    Brute,
    /// Lightcuts: threshold and the largest cut per shading point.
    Lightcuts(CutSettings),
    /// Multidimensional lightcuts: threshold and the largest cut in pairs per pixel.
    Mdlc(CutSettings),
    /// Lights drawn in proportion to power.
    Power {
        /// Lights drawn per shading point, at least 1.
        samples: u32,
    },
    /// Stochastic descents of the light trees.
    LightBvh {
        /// Descents per shading point, at least 1.
        samples: u32,
    },
    /// Ward's adaptive shadow testing.
    Ward91 {
        /// Visibility is tested for the largest unoccluded contributions until the untested
        /// ones sum to at most this fraction of the unoccluded total; in [0, 1].
        fraction: f32,
    },
    /// Important lights per region, the rest sampled.
    Swz94 {
        /// Draws among the unimportant lights per shading point, at least 1; a light is
        /// important when its share of a region's light exceeds 1 / samples.
        samples: u32,
    },
    /// Local illumination environments per region.
    Fernandez02 {
        /// Sample points per region classifying the lights' visibility, at least 1.
        samples: u32,
    },
    /// Iterative adaptive sampling.
    Donikian06 {
        /// Light samples per pixel per pass, at least 1.
        samples: u32,
    },
    /// Reconstruction cuts.
    Reconstruction {
        /// The cuts' threshold and largest size, at the image samples and elsewhere.
        cut: CutSettings,
        /// Pixels between image samples (in x and in y), at least 1.
        spacing: u32,
    },
}

impl MethodSettings {
    /// `method` with its default settings.
    pub fn defaults(method: Method) -> MethodSettings {
        Settings {
            method,
            ..Settings::default()
        }
        .resolve()
        .expect("the defaults are valid")
    }

    /// The method.
    pub fn method(&self) -> Method {
        match self {
            MethodSettings::Brute => Method::Brute,
            MethodSettings::Lightcuts(_) => Method::Lightcuts,
            MethodSettings::Mdlc(_) => Method::Mdlc,
            MethodSettings::Power { .. } => Method::Power,
            MethodSettings::LightBvh { .. } => Method::LightBvh,
            MethodSettings::Ward91 { .. } => Method::Ward91,
            MethodSettings::Swz94 { .. } => Method::Swz94,
            MethodSettings::Fernandez02 { .. } => Method::Fernandez02,
            MethodSettings::Donikian06 { .. } => Method::Donikian06,
            MethodSettings::Reconstruction { .. } => Method::Reconstruction,
        }
    }

    /// The cut settings of lightcuts, mdlc and reconstruction.
    pub fn cut(&self) -> Option<CutSettings> {
        match *self {
            MethodSettings::Lightcuts(c)
            | MethodSettings::Mdlc(c)
            | MethodSettings::Reconstruction { cut: c, .. } => Some(c),
            _ => None,
        }
    }

    /// The samples of power, light-bvh, swz94, fernandez02 and donikian06.
    pub fn samples(&self) -> Option<u32> {
        match *self {
            MethodSettings::Power { samples }
            | MethodSettings::LightBvh { samples }
            | MethodSettings::Swz94 { samples }
            | MethodSettings::Fernandez02 { samples }
            | MethodSettings::Donikian06 { samples } => Some(samples),
            _ => None,
        }
    }

    /// The same method with cut settings `cut` (lightcuts, mdlc and reconstruction; others
    /// unchanged).
    pub fn with_cut(self, cut: CutSettings) -> MethodSettings {
        match self {
            MethodSettings::Lightcuts(_) => MethodSettings::Lightcuts(cut),
            MethodSettings::Mdlc(_) => MethodSettings::Mdlc(cut),
            MethodSettings::Reconstruction { spacing, .. } => {
                MethodSettings::Reconstruction { cut, spacing }
            }
            other => other,
        }
    }
}

impl From<Method> for MethodSettings {
    /// The method with its default settings.
    fn from(method: Method) -> MethodSettings {
        MethodSettings::defaults(method)
    }
}

impl Settings {
    /// Checks every value, whichever the method uses, so that a mistake is reported even in a
    /// setting the method ignores, and returns the method with the values it uses. An error
    /// names the scene file, line and key, or the flag, of the bad value.
    pub fn resolve(&self) -> Result<MethodSettings> {
        let threshold = check(&self.threshold, "threshold", "threshold", |&t| {
            (t.is_finite() && t >= 0.0)
                .then_some(t)
                .ok_or("must be a finite number >= 0")
        })?;
        let max_cut = check(&self.max_cut, "max_cut", "max-cut", count)?;
        let samples = check(&self.samples, "samples", "samples", count)?;
        let fraction = check(
            &self.ward_fraction,
            "ward_fraction",
            "ward-fraction",
            |&f| {
                (0.0..=1.0)
                    .contains(&f)
                    .then_some(f)
                    .ok_or("must be a number in [0, 1]")
            },
        )?;
        let spacing = check(&self.spacing, "spacing", "spacing", |&s| {
            u32::try_from(s)
                .ok()
                .filter(|s| (1..=MAX_SPACING).contains(s))
                .ok_or("must be a whole number from 1 to 1024")
        })?;
        let cut = CutSettings { threshold, max_cut };
        Ok(match self.method {
            Method::Brute => MethodSettings::Brute,
            Method::Lightcuts => MethodSettings::Lightcuts(cut),
            Method::Mdlc => MethodSettings::Mdlc(cut),
            Method::Power => MethodSettings::Power { samples },
            Method::LightBvh => MethodSettings::LightBvh { samples },
            Method::Ward91 => MethodSettings::Ward91 { fraction },
            Method::Swz94 => MethodSettings::Swz94 { samples },
            Method::Fernandez02 => MethodSettings::Fernandez02 { samples },
            Method::Donikian06 => MethodSettings::Donikian06 { samples },
            Method::Reconstruction => MethodSettings::Reconstruction { cut, spacing },
        })
    }
}

/// A count of at least 1 that fits a `u32`.
fn count(&n: &i64) -> std::result::Result<u32, &'static str> {
    u32::try_from(n)
        .ok()
        .filter(|&n| n >= 1)
        .ok_or("must be at least 1 (a whole number up to 4294967295)")
}

/// `valid(value)`, or an error at the value's origin: `[render] key` in the scene file, or
/// `--flag`.
fn check<T: std::fmt::Display, U>(
    given: &Given<T>,
    key: &str,
    flag: &str,
    valid: impl Fn(&T) -> std::result::Result<U, &'static str>,
) -> Result<U> {
    valid(&given.value).map_err(|why| {
        let v = &given.value;
        match &given.origin {
            Origin::Scene { path, line, column } => Error::Input {
                path: path.clone(),
                line: Some(*line),
                column: Some(*column),
                message: format!("[render] {key} {why}, found {v}"),
            },
            Origin::Flag => Error::Usage(format!("--{flag} {why}, found {v}")),
            Origin::Default => Error::Internal(format!("default {key} {v} {why}")),
        }
    })
}

/// `[indirect]`: how many VPLs, how deep, how clamped.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct IndirectSettings {
    /// VPLs to create (a few more come back: the last path keeps all of its own); 0: none.
    pub vpls: u32,
    /// Diffuse reflections a path may make, each leaving a VPL; 1 is one-bounce indirect.
    pub max_bounces: u32,
    /// The smallest distance a VPL's G uses, as a fraction of the scene's diagonal; 0: none.
    pub clamp: f32,
}

impl IndirectSettings {
    /// No indirect light.
    pub const OFF: IndirectSettings = IndirectSettings {
        vpls: 0,
        max_bounces: 0,
        clamp: 0.0,
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_method_gets_its_own_settings_and_bad_values_name_their_origin() {
        let mut s = Settings {
            method: Method::Mdlc,
            ..Settings::default()
        };
        s.threshold.flag(Some(0.01));
        assert_eq!(
            s.resolve().unwrap(),
            MethodSettings::Mdlc(CutSettings {
                threshold: 0.01,
                max_cut: 1000
            })
        );
        s.method = Method::Ward91;
        assert_eq!(
            s.resolve().unwrap(),
            MethodSettings::Ward91 { fraction: 0.1 }
        );
        // A bad value is an error even where the method ignores it.
        s.samples.flag(Some(0));
        let e = s.resolve().unwrap_err().to_string();
        assert!(e.contains("--samples") && e.contains("found 0"), "{e}");
        s.samples = Given {
            value: -3,
            origin: Origin::Scene {
                path: "a.toml".into(),
                line: 7,
                column: 11,
            },
        };
        let e = s.resolve().unwrap_err().to_string();
        assert!(
            e.contains("a.toml") && e.contains(":7") && e.contains("[render] samples"),
            "{e}"
        );
        for m in Method::ALL {
            assert_eq!(Method::from_name(m.name()), Ok(m));
            assert_eq!(MethodSettings::defaults(m).method(), m);
        }
        assert!(Method::from_name("fast").unwrap_err().contains("mdlc"));
    }
}
