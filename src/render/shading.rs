//! The shading point of an eye ray's hit, and the unoccluded M * G * I of each light type
//! there (notes section 1), with the shadow ray that decides V.

use glam::Vec3;

use crate::color::luminance;
use crate::cuts::{PointReceiver, Term};
use crate::embree::{Hit, Ray, ShadowRay};
use crate::lights::{DirectionalLight, LightSet, OmniLight, OrientedLight};
use crate::lighttree::LightKind;
use crate::scene::{Material, Scene};

/// A point being shaded.
#[derive(Clone, Copy, Debug)]
pub struct ShadingPoint<'a> {
    /// Position.
    pub p: Vec3,
    /// Unit geometric normal, turned to the viewer's side (surfaces are two-sided).
    pub n: Vec3,
    /// Unit direction toward the viewer.
    pub wo: Vec3,
    /// Diffuse reflectance with the texture applied.
    pub kd: Vec3,
    /// Emitted radiance of the front side with the texture applied.
    pub emission: Vec3,
    /// The material.
    pub material: &'a Material,
    /// Whether the viewer sees the front side of the triangle (where emitters emit).
    pub front: bool,
}

/// M * G of one light toward a shading point (per channel; times the light's intensity, its
/// contribution if visible), what clamping took away from it, and the shadow ray deciding V.
#[derive(Clone, Copy, Debug)]
pub struct LightTerm {
    /// M * G, with G clamped for virtual point lights.
    pub mg: Vec3,
    /// The unclamped M * G minus `mg`: zero for every light but a VPL close to the receiver.
    pub clamped: Vec3,
    /// The shadow ray to the light.
    pub ray: ShadowRay,
}

impl<'a> ShadingPoint<'a> {
    /// The shading point of `hit` along `ray`.
    pub fn new(scene: &'a Scene, ray: &Ray, hit: &Hit) -> ShadingPoint<'a> {
        let tri = hit.prim as usize;
        let material = &scene.materials[scene.geometry.triangle_materials[tri] as usize];
        let p = ray.origin + ray.dir * hit.t;
        let wo = -ray.dir;
        let front = hit.ng.dot(wo) >= 0.0;
        let n = if front { hit.ng } else { -hit.ng };
        let kd = scene.diffuse_at(tri, hit.u, hit.v);
        let emission = match material.emission_texture {
            Some(t) if front => {
                material.emission * scene.textures[t].sample(scene.geometry.uv(tri, hit.u, hit.v))
            }
            _ => material.emission,
        };
        ShadingPoint {
            p,
            n,
            wo,
            kd,
            emission,
            material,
            front,
        }
    }

    /// Radiance emitted toward the viewer.
    pub fn emitted(&self) -> Vec3 {
        if self.front {
            self.emission
        } else {
            Vec3::ZERO
        }
    }

    /// The receiver the lightcut at this point sees (its frames computed once per cut).
    pub fn point_receiver(&self) -> PointReceiver<'a> {
        PointReceiver::new(self.p, self.n, self.wo, self.material, self.kd)
    }

    /// M * G of light `index` of `kind` in `lights`.
    pub fn term(&self, lights: &LightSet, kind: LightKind, index: u32) -> Option<LightTerm> {
        let i = index as usize;
        match kind {
            LightKind::Omni => self.omni(&lights.omni[i]),
            LightKind::Oriented => self.oriented(&lights.oriented[i]),
            LightKind::Directional => self.directional(&lights.directional[i]),
        }
    }

    /// [`term`](Self::term) as a cut takes it: M * G, the luminance clamping took from it,
    /// and the shadow ray.
    pub fn cut_term(&self, lights: &LightSet, kind: LightKind, index: u32) -> Option<Term> {
        self.term(lights, kind, index)
            .map(|t| (t.mg, luminance(t.clamped), t.ray))
    }

    /// Calls `f(flat, term, intensity)` for every light of `lights` whose M * G is not exactly
    /// zero here, in flat order (see [`LightSet::locate`]).
    pub fn for_each_term(&self, lights: &LightSet, mut f: impl FnMut(u32, LightTerm, Vec3)) {
        let mut flat = 0u32;
        let mut visit = |term: Option<LightTerm>, intensity: Vec3| {
            if let Some(t) = term {
                f(flat, t, intensity);
            }
            flat += 1;
        };
        for l in &lights.omni {
            visit(self.omni(l), l.intensity);
        }
        for l in &lights.oriented {
            visit(self.oriented(l), l.intensity);
        }
        for l in &lights.directional {
            visit(self.directional(l), l.intensity);
        }
    }

    /// The material term M = f_r(w_i, w_o) max(0, n . w_i) for unit `wi` toward the light.
    pub fn material_term(&self, wi: Vec3) -> Vec3 {
        let cos = self.n.dot(wi);
        if cos <= 0.0 {
            return Vec3::ZERO;
        }
        self.material.brdf(self.kd, self.n, wi, self.wo) * cos
    }

    /// M * G of an omni light (per channel; times its intensity, its contribution if
    /// visible), and the shadow ray to it; `None` where it is exactly zero.
    pub fn omni(&self, light: &OmniLight) -> Option<LightTerm> {
        let d = light.position - self.p;
        let dist2 = d.length_squared();
        if dist2.is_nan() || dist2 <= 0.0 {
            return None;
        }
        let wi = d / dist2.sqrt();
        let mg = self.material_term(wi) / dist2;
        nonzero(mg).then(|| LightTerm {
            mg,
            clamped: Vec3::ZERO,
            ray: ShadowRay::to_point(self.p, self.n, light.position),
        })
    }

    /// M * G of an oriented light (cosine emitter), G = cos / max(d^2, the light's clamp
    /// distance squared), and the shadow ray to it.
    pub fn oriented(&self, light: &OrientedLight) -> Option<LightTerm> {
        let d = light.position - self.p;
        let dist2 = d.length_squared();
        if dist2.is_nan() || dist2 <= 0.0 {
            return None;
        }
        let wi = d / dist2.sqrt();
        let emitter_cos = light.normal.dot(-wi);
        if emitter_cos <= 0.0 {
            return None;
        }
        let m = self.material_term(wi);
        let clamped_dist2 = dist2.max(light.clamp_distance_squared);
        let mg = m * (emitter_cos / clamped_dist2);
        let clamped = if clamped_dist2 > dist2 {
            m * (emitter_cos / dist2) - mg
        } else {
            Vec3::ZERO
        };
        nonzero(mg).then(|| LightTerm {
            mg,
            clamped,
            ray: ShadowRay::to_point(self.p, self.n, light.position),
        })
    }

    /// M * G of a directional light (G = 1), and the shadow ray toward it.
    pub fn directional(&self, light: &DirectionalLight) -> Option<LightTerm> {
        let wi = -light.direction;
        let mg = self.material_term(wi);
        nonzero(mg).then(|| LightTerm {
            mg,
            clamped: Vec3::ZERO,
            ray: ShadowRay::to_direction(self.p, self.n, wi),
        })
    }
}

/// The intensity of light `index` of `kind` (W/sr, or W/m^2 for directional lights).
pub fn intensity(lights: &LightSet, kind: LightKind, index: u32) -> Vec3 {
    let i = index as usize;
    match kind {
        LightKind::Omni => lights.omni[i].intensity,
        LightKind::Oriented => lights.oriented[i].intensity,
        LightKind::Directional => lights.directional[i].intensity,
    }
}

fn nonzero(v: Vec3) -> bool {
    v.max_element() > 0.0
}
