//! The shading point of an eye ray's hit, and the unoccluded M * G * I of each light type
//! there (notes section 1), with the shadow ray that decides V.

use glam::Vec3;

use crate::color::luminance;
use crate::cuts::{PointReceiver, PortalCones, Term};
use crate::embree::{Hit, Ray, ShadowRay};
use crate::lights::{DirectionalLight, LightSet, OmniLight, OrientedLight};
use crate::lighttree::LightKind;
use crate::scene::{
    ISOTROPIC_PHASE, Material, Medium, Portals, Scene, VOLUME_MATERIAL, may_reach_infinity,
};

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
    /// Shutter time of the eye ray (a fraction of the shutter, 0 without motion blur): its
    /// shadow rays are traced at the same time, so that a moving occluder is where the eye
    /// ray saw the scene (Walter et al. 2006, section 5: pairs interact at matching times).
    pub time: f32,
    /// The transmittance from the eye to the point, per channel (1 without a medium):
    /// everything the point sends toward the viewer is attenuated by it.
    pub tint: Vec3,
    /// The medium, if the scene has one: every shadow ray is attenuated by its
    /// transmittance.
    pub medium: Option<&'a Medium>,
    /// The scene's portals ([`Portals`](crate::scene::Portals)): a directional light whose
    /// shadow ray passes through none of them is blocked without tracing it. Empty: every
    /// such ray is traced.
    pub portals: &'a Portals,
    /// Whether this is a scattering point in the medium rather than a surface point. Its M
    /// is sigma_s times the isotropic phase function, with no cosine (see
    /// [`ShadingPoint::in_medium`]).
    pub volume: bool,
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
        let medium = scene.medium.as_ref();
        let tint = medium.map_or(Vec3::ONE, |m| m.transmittance(ray.origin, ray.dir, hit.t));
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
            time: ray.time,
            tint,
            medium,
            portals: &scene.portals,
            volume: false,
        }
    }

    /// A scattering point at `p` in `medium`, on an eye ray of direction `dir` at shutter
    /// time `time`, `tint` the transmittance from the eye to it. Single scattering toward
    /// the eye from a light is sigma_s * phase * G * I * V * T(light to p) (PBRT 3rd ed.,
    /// section 15.1), so M is sigma_s / (4 pi) in every direction. As a receiver it is a
    /// diffuse surface of reflectance kd = pi * sigma_s / (4 pi) = sigma_s / 4 (M = kd / pi)
    /// whose cosine is always 1: the bounds of surfaces hold for it with the normal's cosine
    /// bounded by 1 (Walter et al. 2006, section 5: the phase function as the material
    /// term, over the whole sphere of directions).
    pub fn in_medium(
        p: Vec3,
        dir: Vec3,
        time: f32,
        tint: Vec3,
        medium: &'a Medium,
        portals: &'a Portals,
    ) -> ShadingPoint<'a> {
        ShadingPoint {
            p,
            n: Vec3::ZERO,
            wo: -dir,
            kd: medium.sigma_s * (std::f32::consts::PI * ISOTROPIC_PHASE),
            emission: Vec3::ZERO,
            material: &VOLUME_MATERIAL,
            front: false,
            time,
            tint,
            medium: Some(medium),
            portals,
            volume: true,
        }
    }

    /// Radiance emitted toward the viewer, as it reaches the viewer.
    pub fn emitted(&self) -> Vec3 {
        if self.front {
            self.emission * self.tint
        } else {
            Vec3::ZERO
        }
    }

    /// What reaches the viewer of light arriving along unit `wi` from `distance` away
    /// (infinity for a directional light), per channel: the transmittance of the medium
    /// between the light and the point, and from the point to the viewer.
    fn attenuation(&self, wi: Vec3, distance: f32) -> Vec3 {
        match self.medium {
            None => Vec3::ONE,
            Some(m) => self.tint * m.transmittance(self.p, wi, distance),
        }
    }

    /// The receiver the lightcut at this point sees (its frames computed once per cut).
    pub fn point_receiver(&self) -> PointReceiver<'a> {
        PointReceiver::new(
            self.p,
            self.n,
            self.wo,
            self.material,
            self.kd,
            self.volume,
            self.portals,
        )
    }

    /// M * G of light `index` of `kind` in `lights`.
    #[inline]
    pub fn term(&self, lights: &LightSet, kind: LightKind, index: u32) -> Option<LightTerm> {
        let i = index as usize;
        match kind {
            LightKind::Omni => self.omni(&lights.omni[i]),
            LightKind::Oriented => self.oriented(&lights.oriented_at(i, self.time)),
            LightKind::Directional => self.directional(&lights.directional[i]),
        }
    }

    /// [`term`](Self::term) as a cut takes it: M * G, the luminance clamping took from it,
    /// and the shadow ray, `None` for a directional light whose ray passes through none of
    /// the portals (known blocked: a reconstruction cut's samples must say so, not abstain).
    /// The ray is tested against the portals' `cones` from this point where the cut has them
    /// ([`PointReceiver::portal_cones`]), the same verdict for a dot product per portal.
    /// Inlined, as [`term`](Self::term) is: a cut calls it once per refinement, and each
    /// call level copies the term with its shadow ray.
    #[inline]
    pub fn cut_term(
        &self,
        lights: &LightSet,
        kind: LightKind,
        index: u32,
        cones: Option<&PortalCones>,
    ) -> Option<Term> {
        match kind {
            LightKind::Directional => self
                .directional_seen(&lights.directional[index as usize], cones)
                .map(|(t, out)| (t.mg, luminance(t.clamped), out.then_some(t.ray))),
            _ => self
                .term(lights, kind, index)
                .map(|t| (t.mg, luminance(t.clamped), Some(t.ray))),
        }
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
        for i in 0..lights.oriented.len() {
            let l = lights.oriented_at(i, self.time);
            visit(self.oriented(&l), l.intensity);
        }
        for l in &lights.directional {
            visit(self.directional(l), l.intensity);
        }
    }

    /// The material term M = f_r(w_i, w_o) max(0, n . w_i) for unit `wi` toward the light.
    /// For a point in the medium, sigma_s times the phase function (see
    /// [`in_medium`](Self::in_medium)).
    pub fn material_term(&self, wi: Vec3) -> Vec3 {
        if self.volume {
            return self.kd * std::f32::consts::FRAC_1_PI;
        }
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
        let dist = dist2.sqrt();
        let wi = d / dist;
        let mg = self.material_term(wi) / dist2 * self.attenuation(wi, dist);
        nonzero(mg).then(|| LightTerm {
            mg,
            clamped: Vec3::ZERO,
            ray: ShadowRay::to_point(self.p, self.n, light.position).at_time(self.time),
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
        let dist = dist2.sqrt();
        let wi = d / dist;
        let emitter_cos = light.normal.dot(-wi);
        if emitter_cos <= 0.0 {
            return None;
        }
        let m = self.material_term(wi) * self.attenuation(wi, dist);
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
            ray: ShadowRay::to_point(self.p, self.n, light.position).at_time(self.time),
        })
    }

    /// M * G of a directional light (G = 1), and the shadow ray toward it; none where M * G
    /// is zero or the ray passes through none of the scene's portals (then it is blocked:
    /// no ray need be traced to know).
    pub fn directional(&self, light: &DirectionalLight) -> Option<LightTerm> {
        self.directional_seen(light, None)
            .and_then(|(term, out)| out.then_some(term))
    }

    /// M * G of a directional light and its shadow ray, none where M * G is zero, and
    /// whether the ray passes through one of the scene's portals (always, in a scene without
    /// them), tested through their `cones` from this point where given.
    fn directional_seen(
        &self,
        light: &DirectionalLight,
        cones: Option<&PortalCones>,
    ) -> Option<(LightTerm, bool)> {
        let wi = -light.direction;
        let mg = self.material_term(wi) * self.attenuation(wi, f32::INFINITY);
        if !nonzero(mg) {
            return None;
        }
        let ray = ShadowRay::to_direction(self.p, self.n, wi).at_time(self.time);
        let out = match cones {
            Some(cones) => cones.admit(self.portals, ray.origin(), wi),
            None => may_reach_infinity(self.portals, ray.origin(), wi),
        };
        let term = LightTerm {
            mg,
            clamped: Vec3::ZERO,
            ray,
        };
        Some((term, out))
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
