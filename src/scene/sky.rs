//! The analytic daylight model of Preetham, Shirley and Smits, "A Practical Analytic Model for
//! Daylight" (SIGGRAPH 1999): the clear-sky radiance seen along any direction, and the sun's
//! irradiance, for one sun position and one atmospheric turbidity.
//!
//! Conventions:
//! - Scene +Y is up (the zenith). For a view direction, theta is its angle from the zenith and
//!   gamma its angle from the sun; theta_s is the sun's angle from the zenith.
//! - Colour is linear sRGB (Rec. 709 primaries, D65 white), converted from the model's CIE xyY
//!   with the standard sRGB matrix. Out-of-gamut colours, which the model produces near a low sun,
//!   have their negative channels clamped to zero.
//! - Units are the model's photometric ones: sky radiance in kcd/m^2 per channel (its luminance
//!   is the model's Y), sun irradiance in klx per channel. 1 kcd/m^2 seen over 1 sr gives 1 klx,
//!   so sky and sun are on one scale: their contributions to a surface's illuminance add.
//! - The model is a fit, valid for turbidity in [1.7, 10] and a sun above the horizon; `Sky::new`
//!   rejects anything else. Below T ~ 1.64 the luminance normalisation F(0, theta_s) changes sign
//!   and the sky goes negative, which is why the fitted range starts at 1.7.
//! - Directions below the horizon get no light: there is no ground in this model.
//!
//! The model itself, reproduced faithfully: near a low sun in a very clear sky (T ~ 1.7 to 2) the
//! circumsolar sky comes out up to about 200 times brighter than the zenith. That is the fit, not a
//! bug here.
//!
//! Everything is computed in f64 and rounded to f32 at the end: the Perez function divides by
//! cos(theta), which goes to zero at the horizon.

use glam::{DVec3, Vec3};

/// The turbidity range Preetham et al. fitted the model over.
pub const TURBIDITY_RANGE: std::ops::RangeInclusive<f32> = 1.7..=10.0;

/// Perez coefficients A, B, C, D, E for luminance Y, each linear in turbidity T:
/// `[slope, intercept]`, so A = 0.1787 T - 1.4630 (Preetham et al. 1999, appendix A.2).
const PEREZ_LUMINANCE: [[f64; 2]; 5] = [
    [0.1787, -1.4630],
    [-0.3554, 0.4275],
    [-0.0227, 5.3251],
    [0.1206, -2.5771],
    [-0.0670, 0.3703],
];

/// Perez coefficients for chromaticity x, as for `PEREZ_LUMINANCE` (appendix A.2).
const PEREZ_X: [[f64; 2]; 5] = [
    [-0.0193, -0.2592],
    [-0.0665, 0.0008],
    [-0.0004, 0.2125],
    [-0.0641, -0.8989],
    [-0.0033, 0.0452],
];

/// Perez coefficients for chromaticity y, as for `PEREZ_LUMINANCE` (appendix A.2).
const PEREZ_Y: [[f64; 2]; 5] = [
    [-0.0167, -0.2608],
    [-0.0950, 0.0092],
    [-0.0079, 0.2102],
    [-0.0441, -1.6537],
    [-0.0109, 0.0529],
];

/// Zenith chromaticity x as the bilinear form [T^2 T 1] M [theta_s^3 theta_s^2 theta_s 1]^T:
/// rows of M go with T^2, T, 1 (appendix A.2).
const ZENITH_X: [[f64; 4]; 3] = [
    [0.00166, -0.00375, 0.00209, 0.0],
    [-0.02903, 0.06377, -0.03202, 0.00394],
    [0.11693, -0.21196, 0.06052, 0.25886],
];

/// Zenith chromaticity y, as for `ZENITH_X` (appendix A.2).
const ZENITH_Y: [[f64; 4]; 3] = [
    [0.00275, -0.00610, 0.00317, 0.0],
    [-0.04214, 0.08970, -0.04153, 0.00516],
    [0.15346, -0.26756, 0.06670, 0.26688],
];

/// CIE XYZ to linear sRGB (D65), one row per output channel: the standard sRGB matrix
/// (IEC 61966-2-1).
const XYZ_TO_LINEAR_SRGB: [DVec3; 3] = [
    DVec3::new(3.2406, -1.5372, -0.4986),
    DVec3::new(-0.9689, 1.8758, 0.0415),
    DVec3::new(0.0557, -0.2040, 1.0570),
];

/// Solar illuminance outside the atmosphere, klx. An approximation: the daylighting literature
/// quotes values from 127.5 klx to about 134 klx; 128 klx is the round figure used here.
const EXTRATERRESTRIAL_ILLUMINANCE_KLX: f64 = 128.0;

/// The wavelength each sRGB channel's transmittance is evaluated at, micrometres: R, G, B.
const CHANNEL_WAVELENGTHS_UM: [f64; 3] = [0.65, 0.55, 0.45];

/// Angstrom's wavelength exponent for aerosol extinction, the value Preetham et al. use.
const ANGSTROM_ALPHA: f64 = 1.3;

/// The analytic sky of Preetham et al. 1999 for one sun position and turbidity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sky {
    /// Unit direction toward the sun.
    sun: DVec3,
    /// The sun's angle from the zenith, radians, in [0, pi/2).
    theta_s: f64,
    /// Atmospheric turbidity T, in [1.7, 10].
    turbidity: f64,
    /// Luminance Y, kcd/m^2.
    luminance: Fitted,
    /// Chromaticity x.
    x: Fitted,
    /// Chromaticity y.
    y: Fitted,
}

impl Sky {
    /// `toward_sun`: direction toward the sun (any length > 0; normalised here), scene +Y is up.
    /// `turbidity`: in [1.7, 10] (the model's fitted range).
    ///
    /// # Errors
    ///
    /// A message for the user when `toward_sun` is zero or not finite, when the sun is not above
    /// the horizon (the model is fitted only for a sun above it), or when the turbidity is outside
    /// [1.7, 10] or not finite.
    pub fn new(toward_sun: Vec3, turbidity: f32) -> Result<Sky, String> {
        // Normalise in f64 so that tiny or huge f32 vectors neither underflow nor overflow.
        let toward = toward_sun.as_dvec3();
        let length = toward.length();
        if !toward.is_finite() || length == 0.0 {
            return Err(format!(
                "sun direction must be a non-zero vector with finite components, got {toward_sun}"
            ));
        }
        let sun = toward / length;
        if sun.y <= 0.0 {
            return Err(format!(
                "the sun must be above the horizon (sun direction y > 0, +Y is up), got \
                 {toward_sun}: the Preetham sky model is fitted only for a sun above the horizon"
            ));
        }
        if !TURBIDITY_RANGE.contains(&turbidity) {
            return Err(format!(
                "sky turbidity must be between 1.7 and 10, the range the Preetham sky model is \
                 fitted over, got {turbidity}"
            ));
        }
        let t = f64::from(turbidity);
        // acos is safe without a clamp: for an f32 input y * y is exact in f64, so the rounded
        // length is at least |y| and the normalised y at most 1.
        let theta_s = sun.y.acos();
        Ok(Sky {
            sun,
            theta_s,
            turbidity: t,
            luminance: Fitted::new(
                Perez::for_turbidity(&PEREZ_LUMINANCE, t),
                zenith_luminance(t, theta_s),
                theta_s,
            ),
            x: Fitted::new(
                Perez::for_turbidity(&PEREZ_X, t),
                zenith_chromaticity(&ZENITH_X, t, theta_s),
                theta_s,
            ),
            y: Fitted::new(
                Perez::for_turbidity(&PEREZ_Y, t),
                zenith_chromaticity(&ZENITH_Y, t, theta_s),
                theta_s,
            ),
        })
    }

    /// Unit direction toward the sun.
    pub fn sun_direction(&self) -> Vec3 {
        self.sun.as_vec3()
    }

    /// Sky radiance arriving from unit direction `dir` (i.e. looking along `dir`), linear sRGB
    /// (D65 white), kcd/m^2 per channel: its luminance is the model's Y.
    ///
    /// Zero for directions at or below the horizon (`dir.y <= 0`): there is no ground light.
    /// Never negative and never NaN: channels an out-of-gamut sky colour would make negative are
    /// clamped to zero, and a zero-length or non-finite `dir` gets zero. `dir` is renormalised, so
    /// a slightly non-unit direction is fine.
    pub fn radiance(&self, dir: Vec3) -> Vec3 {
        self.xyy(dir).map_or(Vec3::ZERO, Xyy::to_linear_srgb)
    }

    /// Irradiance from the sun on a surface facing it, linear sRGB, klx per channel.
    ///
    /// The extraterrestrial sun is taken as white at 128 klx (an approximate value, see
    /// `EXTRATERRESTRIAL_ILLUMINANCE_KLX`), attenuated per channel by the transmittance along the
    /// sun's path at one wavelength per channel (R 0.65 um, G 0.55 um, B 0.45 um). Only Rayleigh
    /// and aerosol extinction are modelled; the ozone and water-vapour absorption of Preetham et
    /// al.'s sunlight model are ignored, so the sun comes out slightly too bright.
    pub fn sun_irradiance(&self) -> Vec3 {
        // Relative optical air mass, Kasten's formula with theta_s in degrees, as Preetham et al.
        // give it (appendix A.2, after Iqbal 1983): close to 1 / cos(theta_s) for a high sun, but
        // finite (about 36) at the horizon, where the plane-parallel 1 / cos would diverge.
        let mass = 1.0 / (self.sun.y + 0.15 * (93.885 - self.theta_s.to_degrees()).powf(-1.253));
        // Angstrom's turbidity coefficient beta as a function of T (appendix A.2).
        let beta = 0.04608 * self.turbidity - 0.04586;
        let [r, g, b] = CHANNEL_WAVELENGTHS_UM.map(|lambda| {
            // Rayleigh scattering by air molecules and Angstrom's aerosol extinction
            // (appendix A.2); wavelength in micrometres.
            let rayleigh = (-0.008735 * lambda.powf(-4.08) * mass).exp();
            let aerosol = (-beta * lambda.powf(-ANGSTROM_ALPHA) * mass).exp();
            EXTRATERRESTRIAL_ILLUMINANCE_KLX * rayleigh * aerosol
        });
        DVec3::new(r, g, b).as_vec3()
    }

    /// The model's colour along `dir`, or `None` at or below the horizon (and for a zero-length
    /// or non-finite `dir`).
    fn xyy(&self, dir: Vec3) -> Option<Xyy> {
        let dir = dir.as_dvec3();
        let length = dir.length();
        let cos_theta = dir.y / length;
        // A zero or non-finite dir makes cos_theta NaN (0 / 0, inf / inf) or zero.
        if cos_theta.is_nan() || cos_theta <= 0.0 {
            return None;
        }
        let cos_gamma = (dir.dot(self.sun) / length).clamp(-1.0, 1.0);
        let gamma = cos_gamma.acos();
        Some(Xyy {
            x: self.x.at(cos_theta, gamma, cos_gamma),
            y: self.y.at(cos_theta, gamma, cos_gamma),
            luminance: self.luminance.at(cos_theta, gamma, cos_gamma),
        })
    }
}

/// The five coefficients of the Perez sky distribution for one quantity (Y, x or y).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Perez {
    a: f64,
    b: f64,
    c: f64,
    d: f64,
    e: f64,
}

impl Perez {
    /// The coefficients at turbidity `t` from a `[slope, intercept]` table (appendix A.2).
    fn for_turbidity(table: &[[f64; 2]; 5], t: f64) -> Perez {
        let [a, b, c, d, e] = table.map(|[slope, intercept]| slope * t + intercept);
        Perez { a, b, c, d, e }
    }

    /// The Perez function of Perez et al. 1993, the form Preetham et al. 1999 fit, for
    /// cos theta > 0:
    /// `F(theta, gamma) = (1 + A exp(B / cos theta)) (1 + C exp(D gamma) + E cos^2 gamma)`.
    ///
    /// B < 0 for every quantity over the fitted turbidities, so as cos theta -> 0+ the exponent
    /// goes to -inf and exp to 0, never to inf or NaN. The value stays positive: the first
    /// factor is at least 1 + min(A, 0) exp(B) (about 0.03 for Y at T = 1.7), the second at least
    /// 1 + min(E, 0) (0.7 for Y at T = 10).
    fn eval(&self, cos_theta: f64, gamma: f64, cos_gamma: f64) -> f64 {
        (1.0 + self.a * (self.b / cos_theta).exp())
            * (1.0 + self.c * (self.d * gamma).exp() + self.e * cos_gamma * cos_gamma)
    }
}

/// One of the model's three fitted quantities, luminance Y or chromaticity x or y.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Fitted {
    perez: Perez,
    /// The zenith value over F(0, theta_s): the model is value = zenith F(theta, gamma) /
    /// F(0, theta_s), the ratio pinning the zenith to its fitted value (Preetham et al. 1999).
    scale: f64,
}

impl Fitted {
    /// The quantity with zenith value `zenith` for the sun at `theta_s` from the zenith.
    fn new(perez: Perez, zenith: f64, theta_s: f64) -> Fitted {
        // At the zenith theta = 0 and gamma = theta_s.
        let at_zenith = perez.eval(1.0, theta_s, theta_s.cos());
        Fitted {
            perez,
            scale: zenith / at_zenith,
        }
    }

    /// The value for a view direction at angle gamma from the sun, cos theta > 0.
    fn at(&self, cos_theta: f64, gamma: f64, cos_gamma: f64) -> f64 {
        self.scale * self.perez.eval(cos_theta, gamma, cos_gamma)
    }
}

/// Zenith luminance Y_z, kcd/m^2, for turbidity `t` and the sun at `theta_s` radians from the
/// zenith (appendix A.2).
///
/// Positive over the valid inputs, so it needs no clamp: chi lies in [0, 1.36] there, below
/// pi / 2, so tan(chi) is finite and non-negative; its factor 4.0453 T - 4.9710 is positive for
/// T > 1.23; and the constant term -0.2155 T + 2.4192 is at least 0.26 at T = 10.
fn zenith_luminance(t: f64, theta_s: f64) -> f64 {
    let chi = (4.0 / 9.0 - t / 120.0) * (std::f64::consts::PI - 2.0 * theta_s);
    (4.0453 * t - 4.9710) * chi.tan() - 0.2155 * t + 2.4192
}

/// A zenith chromaticity (x or y by `matrix`, `ZENITH_X` or `ZENITH_Y`) for turbidity `t` and
/// the sun at `theta_s` radians from the zenith (appendix A.2).
fn zenith_chromaticity(matrix: &[[f64; 4]; 3], t: f64, theta_s: f64) -> f64 {
    let turbidity_powers = [t * t, t, 1.0];
    let angle_powers = [theta_s.powi(3), theta_s.powi(2), theta_s, 1.0];
    matrix
        .iter()
        .zip(turbidity_powers)
        .map(|(row, tp)| {
            tp * row
                .iter()
                .zip(angle_powers)
                .map(|(m, ap)| m * ap)
                .sum::<f64>()
        })
        .sum()
}

/// A colour as CIE chromaticity x, y and luminance Y.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Xyy {
    x: f64,
    y: f64,
    luminance: f64,
}

impl Xyy {
    /// Linear sRGB, negative (out-of-gamut) channels clamped to zero. y > 0 over the model's
    /// valid range (its zenith values are about 0.24 to 0.34 and its Perez factors positive), so
    /// the division is safe.
    fn to_linear_srgb(self) -> Vec3 {
        let Xyy { x, y, luminance } = self;
        let xyz = DVec3::new(x / y, 1.0, (1.0 - x - y) / y) * luminance;
        let [r, g, b] = XYZ_TO_LINEAR_SRGB.map(|row| row.dot(xyz));
        DVec3::new(r, g, b).max(DVec3::ZERO).as_vec3()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TURBIDITIES: [f32; 5] = [1.7, 2.0, 3.0, 5.0, 10.0];
    const ELEVATIONS_DEG: [f32; 5] = [0.5, 5.0, 30.0, 60.0, 89.9];

    /// A unit direction at `elevation_deg` above the horizon and `azimuth_deg` around +Y from +X.
    fn direction(elevation_deg: f32, azimuth_deg: f32) -> Vec3 {
        let (e, a) = (elevation_deg.to_radians(), azimuth_deg.to_radians());
        Vec3::new(e.cos() * a.cos(), e.sin(), e.cos() * a.sin())
    }

    fn sky(turbidity: f32, elevation_deg: f32) -> Sky {
        Sky::new(direction(elevation_deg, 0.0), turbidity).unwrap()
    }

    fn close(actual: f64, expected: f64, relative: f64) -> bool {
        (actual - expected).abs() <= relative * expected.abs()
    }

    fn assert_vec_close(actual: Vec3, expected: [f64; 3], relative: f64) {
        for (a, e) in actual.to_array().into_iter().zip(expected) {
            assert!(close(f64::from(a), e, relative), "{actual} vs {expected:?}");
        }
    }

    #[test]
    fn zenith_gets_the_zenith_values() {
        for t in TURBIDITIES {
            for elevation in ELEVATIONS_DEG {
                let sky = sky(t, elevation);
                let c = sky.xyy(Vec3::Y).unwrap();
                let (t, theta_s) = (f64::from(t), sky.theta_s);
                assert!(close(c.luminance, zenith_luminance(t, theta_s), 1e-9));
                assert!(close(c.x, zenith_chromaticity(&ZENITH_X, t, theta_s), 1e-9));
                assert!(close(c.y, zenith_chromaticity(&ZENITH_Y, t, theta_s), 1e-9));
                // The Rec. 709 luminance weights recover Y from the (rounded) sRGB matrix to
                // about 1e-4.
                let rgb = sky.radiance(Vec3::Y);
                let y = rgb.dot(Vec3::new(0.2126, 0.7152, 0.0722));
                assert!(
                    close(f64::from(y), c.luminance, 1e-3),
                    "{y} vs {}",
                    c.luminance
                );
            }
        }
    }

    #[test]
    fn zenith_values_match_hand_computation() {
        // T = 3, sun 45 degrees up: theta_s = pi / 4.
        let sky = Sky::new(Vec3::new(1.0, 1.0, 0.0), 3.0).unwrap();
        let chi =
            (4.0 / 9.0 - 3.0 / 120.0) * (std::f64::consts::PI - 2.0 * std::f64::consts::FRAC_PI_4);
        // chi = 0.419444... * pi / 2 = 0.658862; tan(chi) = 0.774283.
        let y_z = (4.0453 * 3.0 - 4.9710) * chi.tan() - 0.2155 * 3.0 + 2.4192;
        // = 7.1649 * 0.774283 + 1.7727
        assert!(close(y_z, 7.320358, 1e-6), "{y_z}");
        let zenith = sky.xyy(Vec3::Y).unwrap();
        assert!(close(zenith.luminance, y_z, 1e-6), "{}", zenith.luminance);
        // Chromaticities from an independent f64 implementation of appendix A.2.
        assert!(close(zenith.x, 0.2456783, 1e-6), "{}", zenith.x);
        assert!(close(zenith.y, 0.2514764, 1e-6), "{}", zenith.y);
    }

    #[test]
    fn radiance_matches_an_independent_implementation() {
        // Reference values from a separate f64 implementation of the model and the sRGB matrix.
        let sky = Sky::new(direction(45.0, 0.0), 3.0).unwrap();
        let rgb = sky.radiance(Vec3::new(0.3, 0.5, -0.2));
        assert_vec_close(rgb, [10.259374, 13.515574, 22.874085], 1e-4);
        let sky = Sky::new(direction(20.0, 40.0), 2.5).unwrap();
        let rgb = sky.radiance(direction(10.0, 60.0));
        assert_vec_close(rgb, [24.304554, 22.104920, 20.143058], 1e-4);
    }

    #[test]
    fn zenith_luminance_is_positive_over_the_valid_range() {
        for i in 0..=830 {
            let t = 1.7 + f64::from(i) * 0.01;
            for j in 0..=1000 {
                // Up to a sun 1e-4 degrees above the horizon.
                let theta_s = (90.0 - 1e-4) * f64::from(j) / 1000.0;
                let y_z = zenith_luminance(t, theta_s.to_radians());
                assert!(
                    y_z.is_finite() && y_z > 0.25,
                    "T {t} theta_s {theta_s}: {y_z}"
                );
            }
        }
    }

    #[test]
    fn radiance_is_finite_non_negative_and_black_below_the_horizon() {
        let mut dirs = Vec::new();
        for i in -36..=36 {
            for j in 0..72 {
                dirs.push(direction(i as f32 * 2.5, j as f32 * 5.0));
            }
        }
        for y in [1e-7, f32::MIN_POSITIVE, f32::from_bits(1), 0.0, -0.0, -1e-7] {
            for j in 0..72 {
                let a = (j as f32 * 5.0).to_radians();
                dirs.push(Vec3::new(a.cos(), y, a.sin()));
            }
        }
        for t in TURBIDITIES {
            for elevation in ELEVATIONS_DEG {
                let sky = sky(t, elevation);
                for &dir in &dirs {
                    let rgb = sky.radiance(dir);
                    assert!(rgb.is_finite() && rgb.min_element() >= 0.0, "{dir}: {rgb}");
                    if dir.y > 0.0 {
                        // The model's colour stays physical: a positive luminance and a
                        // chromaticity inside the xy triangle.
                        let c = sky.xyy(dir).unwrap();
                        assert!(c.luminance > 0.0 && c.x > 0.0 && c.y > 0.0 && c.x + c.y < 1.0);
                        assert!(rgb.max_element() > 0.0, "{dir}: {rgb}");
                    } else {
                        assert_eq!(rgb, Vec3::ZERO, "{dir}");
                    }
                }
            }
        }
    }

    #[test]
    fn degenerate_view_directions_get_no_light() {
        let sky = sky(3.0, 45.0);
        for dir in [
            Vec3::ZERO,
            Vec3::new(f32::NAN, 1.0, 0.0),
            Vec3::new(0.0, f32::INFINITY, 0.0),
            Vec3::new(f32::INFINITY, 1.0, 0.0),
        ] {
            assert_eq!(sky.radiance(dir), Vec3::ZERO, "{dir}");
        }
    }

    #[test]
    fn out_of_gamut_channels_are_clamped_to_zero() {
        // Near a low sun in a clear sky the model's colour is outside sRGB: unclamped, blue
        // would be about -7.7 kcd/m^2 here (independent implementation).
        let sky = sky(1.7, 0.5);
        let rgb = sky.radiance(direction(1.5, 0.0));
        assert_eq!(rgb.z, 0.0);
        assert_vec_close(rgb, [576.38915, 396.12701, 0.0], 1e-4);
    }

    #[test]
    fn radiance_is_symmetric_about_the_suns_vertical_plane() {
        let sky = Sky::new(Vec3::new(1.0, 0.7, 2.0), 4.0).unwrap();
        let normal = Vec3::Y.cross(sky.sun_direction()).normalize();
        for i in 1..18 {
            for j in 0..36 {
                let dir = direction(i as f32 * 5.0, j as f32 * 10.0 + 3.0);
                let mirrored = dir - 2.0 * dir.dot(normal) * normal;
                let (a, b) = (sky.radiance(dir), sky.radiance(mirrored));
                assert!(
                    (a - b).abs().max_element() <= 1e-4 * a.max_element(),
                    "{a} vs {b}"
                );
            }
        }
    }

    #[test]
    fn sky_is_brighter_near_the_sun_than_opposite_it() {
        let sky = sky(3.0, 30.0);
        let luminance = |dir| sky.xyy(dir).unwrap().luminance;
        let near = luminance(direction(30.0, 20.0));
        let opposite = luminance(direction(30.0, 180.0));
        // Independent implementation: 18.42 and 5.23 kcd/m^2.
        assert!(near > 3.0 * opposite, "{near} vs {opposite}");
    }

    #[test]
    fn clear_sky_zenith_under_a_high_sun_is_blue() {
        let rgb = sky(2.0, 60.0).radiance(Vec3::Y);
        assert!(rgb.z > 2.0 * rgb.x && rgb.z > rgb.y, "{rgb}");
    }

    #[test]
    fn sun_irradiance_falls_and_reddens_toward_the_horizon_and_with_haze() {
        for (i, &t) in TURBIDITIES.iter().enumerate() {
            for (j, &elevation) in ELEVATIONS_DEG.iter().enumerate() {
                let e = sky(t, elevation).sun_irradiance();
                assert!(e.min_element() > 0.0 && e.max_element() < 128.0, "{e}");
                if j > 0 {
                    let lower = sky(t, ELEVATIONS_DEG[j - 1]).sun_irradiance();
                    assert!(lower.cmplt(e).all(), "{lower} vs {e}");
                    assert!(lower.x / lower.z > e.x / e.z, "{lower} vs {e}");
                }
                if i > 0 {
                    let clearer = sky(TURBIDITIES[i - 1], elevation).sun_irradiance();
                    assert!(e.cmplt(clearer).all(), "{e} vs {clearer}");
                }
            }
        }
        // Independent implementation, T = 3, sun 60 degrees up.
        assert_vec_close(
            sky(3.0, 60.0).sun_irradiance(),
            [100.18590, 90.44004, 72.90496],
            1e-4,
        );
    }

    #[test]
    fn sun_direction_is_normalised() {
        let sky = Sky::new(Vec3::new(3.0, 4.0, 0.0), 2.0).unwrap();
        assert!(
            sky.sun_direction()
                .abs_diff_eq(Vec3::new(0.6, 0.8, 0.0), 1e-7)
        );
        let tiny = Sky::new(Vec3::new(0.0, 1e-40, 0.0), 2.0).unwrap();
        assert_eq!(tiny.sun_direction(), Vec3::Y);
    }

    #[test]
    fn new_accepts_the_ends_of_the_turbidity_range() {
        assert!(Sky::new(Vec3::Y, 1.7).is_ok());
        assert!(Sky::new(Vec3::Y, 10.0).is_ok());
    }

    #[test]
    fn new_rejects_invalid_input() {
        let error = |sun, t| Sky::new(sun, t).unwrap_err();
        for sun in [
            Vec3::ZERO,
            Vec3::new(f32::NAN, 1.0, 0.0),
            Vec3::new(0.0, f32::INFINITY, 0.0),
        ] {
            assert!(error(sun, 3.0).contains("non-zero vector"), "{sun}");
        }
        for sun in [Vec3::X, Vec3::new(1.0, -0.1, 0.0), Vec3::NEG_Y] {
            assert!(error(sun, 3.0).contains("above the horizon"), "{sun}");
        }
        for t in [1.0, 1.69, 10.01, 11.0, f32::NAN, f32::INFINITY] {
            assert!(error(Vec3::Y, t).contains("turbidity"), "{t}");
        }
    }
}
