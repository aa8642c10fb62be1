//! Materials: the BRDFs of the material term M = f_r(x, w_i, w_o) * max(0, n . w_i) of the
//! illumination equation (Walter et al. 2005, section 2; notes section 1).

use std::f32::consts::PI;

use glam::Vec3;

use crate::math::exp_or_zero;

/// The glossy part of a material, on top of its diffuse part.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Lobe {
    /// Diffuse only.
    None,
    /// Energy-normalised Phong: ks (e + 2) / (2 pi) cos^e(alpha), alpha the angle between w_i
    /// and the mirror direction of w_o (Lafortune and Willems 1994).
    Phong {
        /// Specular reflectance.
        ks: Vec3,
        /// Exponent e >= 0.
        exponent: f32,
    },
    /// Isotropic Ward (Ward 1992): ks exp(-tan^2(theta_h) / a^2) / (4 pi a^2
    /// sqrt(cos theta_i cos theta_o)), theta_h the angle of the half vector from the normal.
    Ward {
        /// Specular reflectance.
        ks: Vec3,
        /// RMS microfacet slope a > 0.
        alpha: f32,
    },
}

/// A surface material.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Material {
    /// Name, as in the MTL file or the scene file.
    pub name: String,
    /// Diffuse reflectance, each channel in [0, 1] (multiplied by `kd_texture` where set).
    pub kd: Vec3,
    /// Index of the diffuse texture in `Scene::textures`.
    pub kd_texture: Option<usize>,
    /// The glossy lobe.
    pub lobe: Lobe,
    /// Emitted radiance of the front side, W/(sr m^2) per channel (multiplied by
    /// `emission_texture` where set); non-zero makes every face with this material an area
    /// light.
    pub emission: Vec3,
    /// Index of the emission texture (MTL `map_Ke`) in `Scene::textures`.
    pub emission_texture: Option<usize>,
}

impl Material {
    /// A diffuse material.
    pub fn diffuse(name: &str, kd: Vec3) -> Material {
        Material {
            name: name.to_string(),
            kd,
            kd_texture: None,
            lobe: Lobe::None,
            emission: Vec3::ZERO,
            emission_texture: None,
        }
    }

    /// Whether faces of this material emit light.
    pub fn is_emissive(&self) -> bool {
        self.emission.max_element() > 0.0
    }

    /// The BRDF f_r(w_i, w_o), 1/sr, for diffuse reflectance `kd` (the texture already applied),
    /// unit normal `n` on the side of `w_o`, unit `w_i` toward the light and `w_o` toward the
    /// viewer. Zero when `w_i` is below the surface.
    pub fn brdf(&self, kd: Vec3, n: Vec3, wi: Vec3, wo: Vec3) -> Vec3 {
        let cos_i = n.dot(wi);
        if cos_i <= 0.0 {
            return Vec3::ZERO;
        }
        let diffuse = kd * (1.0 / PI);
        match self.lobe {
            Lobe::None => diffuse,
            Lobe::Phong { ks, exponent } => {
                let mirror = 2.0 * n.dot(wo) * n - wo;
                let cos_alpha = mirror.dot(wi).max(0.0);
                diffuse + ks * ((exponent + 2.0) / (2.0 * PI) * cos_alpha.powf(exponent))
            }
            Lobe::Ward { ks, alpha } => {
                let cos_o = n.dot(wo);
                if cos_o <= 0.0 {
                    return diffuse;
                }
                let h = (wi + wo).normalize_or_zero();
                let cos_h = n.dot(h);
                if cos_h <= 0.0 {
                    return diffuse;
                }
                let cos2 = cos_h * cos_h;
                let tan2 = (1.0 - cos2) / cos2;
                let a2 = alpha * alpha;
                let spec = exp_or_zero(-tan2 / a2) / (4.0 * PI * a2 * (cos_i * cos_o).sqrt());
                diffuse + ks * spec
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::{Rng, Stream};

    /// Directional albedo: the integral of f_r cos over the hemisphere, by stratified Monte
    /// Carlo over uniformly distributed directions (512 x 512 strata).
    fn albedo(m: &Material, wo: Vec3) -> Vec3 {
        let n = Vec3::Z;
        let k = 512;
        let mut sum = Vec3::ZERO;
        let mut rng = Rng::new(3, Stream::Camera, &[]);
        for i in 0..k {
            for j in 0..k {
                let u1 = (i as f32 + rng.next_f32()) / k as f32;
                let u2 = (j as f32 + rng.next_f32()) / k as f32;
                let z = u1;
                let r = (1.0 - z * z).max(0.0).sqrt();
                let phi = 2.0 * PI * u2;
                let wi = Vec3::new(r * phi.cos(), r * phi.sin(), z);
                sum += m.brdf(m.kd, n, wi, wo) * z;
            }
        }
        sum * (2.0 * PI / (k * k) as f32)
    }

    #[test]
    fn diffuse_albedo_is_kd() {
        let m = Material::diffuse("d", Vec3::new(0.2, 0.5, 0.8));
        let a = albedo(&m, Vec3::new(0.3, 0.1, 0.9).normalize());
        assert!((a - m.kd).abs().max_element() < 2e-3, "{a}");
    }

    #[test]
    fn phong_lobe_at_normal_incidence_reflects_at_most_ks() {
        // At normal incidence the normalised lobe integrates to ks * (e+2)/(e+1)... * cos, which
        // stays within ks for every exponent; at e = 0 it is exactly ks.
        for e in [0.0f32, 1.0, 10.0, 100.0] {
            let m = Material {
                lobe: Lobe::Phong {
                    ks: Vec3::splat(1.0),
                    exponent: e,
                },
                ..Material::diffuse("p", Vec3::ZERO)
            };
            let a = albedo(&m, Vec3::Z).x;
            assert!(a <= 1.0 + 5e-3, "exponent {e}: albedo {a}");
            assert!(a > 0.9, "exponent {e}: albedo {a}");
        }
    }

    /// Ward's albedo at normal incidence in closed form: h bisects w_i and n, so theta_h =
    /// theta_i / 2 and the albedo is (1 / (2 a^2)) * integral over [0, pi/2] of
    /// exp(-tan^2(theta / 2) / a^2) sqrt(cos theta) sin theta d theta (Simpson's rule).
    fn ward_normal_albedo(alpha: f64) -> f64 {
        let n = 20_000;
        let h = std::f64::consts::FRAC_PI_2 / n as f64;
        let f = |t: f64| {
            (-(t / 2.0).tan().powi(2) / (alpha * alpha)).exp() * t.cos().max(0.0).sqrt() * t.sin()
        };
        let sum: f64 = (0..=n)
            .map(|i| {
                f(i as f64 * h)
                    * if i == 0 || i == n {
                        1.0
                    } else if i % 2 == 1 {
                        4.0
                    } else {
                        2.0
                    }
            })
            .sum();
        sum * h / 3.0 / (2.0 * alpha * alpha)
    }

    #[test]
    fn ward_lobe_matches_its_closed_form_albedo() {
        // Ward's normalisation is exact only as alpha -> 0; rougher lobes lose energy.
        for alpha in [0.1f32, 0.3, 0.6] {
            let m = Material {
                lobe: Lobe::Ward {
                    ks: Vec3::splat(1.0),
                    alpha,
                },
                ..Material::diffuse("w", Vec3::ZERO)
            };
            let a = albedo(&m, Vec3::Z).x as f64;
            let want = ward_normal_albedo(alpha as f64);
            assert!(
                want <= 1.0 && (a - want).abs() < 0.01 * want,
                "alpha {alpha}: albedo {a}, closed form {want}"
            );
        }
    }

    #[test]
    fn no_light_from_below() {
        let m = Material {
            lobe: Lobe::Phong {
                ks: Vec3::ONE,
                exponent: 5.0,
            },
            ..Material::diffuse("p", Vec3::ONE)
        };
        assert_eq!(m.brdf(m.kd, Vec3::Z, -Vec3::Z, Vec3::Z), Vec3::ZERO);
    }
}
