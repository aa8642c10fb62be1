//! The three point-light types of Lightcuts (Walter et al. 2005, section 3) and the set of
//! them a scene is lit by.

use std::f32::consts::PI;

use glam::Vec3;
use serde::Serialize;

/// A light radiating equally in all directions. G = 1 / d^2.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct OmniLight {
    /// Position, scene units.
    pub position: Vec3,
    /// Radiant intensity, W/sr per channel; never negative.
    pub intensity: Vec3,
}

/// A cosine emitter: one sample of an area light, or a virtual point light.
/// G = max(0, n . (x - p) / |x - p|) / |x - p|^2.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct OrientedLight {
    /// Position, scene units.
    pub position: Vec3,
    /// Unit normal: the direction of peak emission.
    pub normal: Vec3,
    /// Radiant intensity along the normal, W/sr per channel; never negative.
    pub intensity: Vec3,
    /// Clamping of a virtual point light (instant radiosity): G uses max(d^2, this), scene
    /// units squared, so that a VPL next to a receiver cannot give it a spike. 0 for every
    /// other oriented light.
    pub clamp_distance_squared: f32,
}

/// A light at infinity. G = 1.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct DirectionalLight {
    /// Unit direction the light travels in.
    pub direction: Vec3,
    /// Irradiance on a surface facing the light, W/m^2 per channel; never negative.
    pub intensity: Vec3,
}

impl OmniLight {
    /// Emitted flux, W per channel: 4 pi I, the intensity over the whole sphere.
    pub fn flux(&self) -> Vec3 {
        self.intensity * (4.0 * PI)
    }
}

impl OrientedLight {
    /// Emitted flux, W per channel: pi I, the integral of I cos(theta) over the hemisphere.
    pub fn flux(&self) -> Vec3 {
        self.intensity * PI
    }
}

impl DirectionalLight {
    /// The flux that reaches a scene inside a sphere of radius `radius` (scene units), W per
    /// channel: the irradiance times the sphere's cross-section, E pi R^2.
    pub fn flux(&self, radius: f32) -> Vec3 {
        self.intensity * (PI * radius * radius)
    }
}

/// All the point lights of a scene, by type.
#[derive(Clone, Debug, Default, Serialize, serde::Deserialize)]
pub struct LightSet {
    /// Omni lights.
    pub omni: Vec<OmniLight>,
    /// Oriented lights.
    pub oriented: Vec<OrientedLight>,
    /// Directional lights.
    pub directional: Vec<DirectionalLight>,
    /// Empty where no light moves; else one displacement per oriented light, scene units:
    /// oriented light i is at `oriented[i].position` at shutter open and moves linearly to
    /// `position + motion[i]` at shutter close (the area lights of a moving emitter, which
    /// move with its triangles; zero for every other light).
    pub motion: Vec<Vec3>,
}

/// One value for each of the three light types: the trees, the counts, where each light
/// came from. Its fields have the types' names, so that it serialises as a struct of them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct PerType<T> {
    /// For the omni lights.
    pub omni: T,
    /// For the oriented lights.
    pub oriented: T,
    /// For the directional lights.
    pub directional: T,
}

impl<T> PerType<T> {
    /// The value for `kind`.
    pub fn get(&self, kind: LightKind) -> &T {
        match kind {
            LightKind::Omni => &self.omni,
            LightKind::Oriented => &self.oriented,
            LightKind::Directional => &self.directional,
        }
    }

    /// The three values: omni, oriented, directional.
    pub fn as_array(&self) -> [&T; 3] {
        [&self.omni, &self.oriented, &self.directional]
    }

    /// The three values, omni, oriented, directional, to change.
    pub fn as_mut_array(&mut self) -> [&mut T; 3] {
        [&mut self.omni, &mut self.oriented, &mut self.directional]
    }
}

/// How many lights of each type, as the stats report them.
pub type LightCounts = PerType<usize>;

impl LightCounts {
    /// The type and the index within its type of light `flat`, numbering every light of the
    /// set: the omni lights first, then the oriented ones, then the directional ones.
    pub fn locate(&self, flat: u32) -> (LightKind, u32) {
        let (omni, oriented) = (self.omni as u32, self.oriented as u32);
        if flat < omni {
            (LightKind::Omni, flat)
        } else if flat < omni + oriented {
            (LightKind::Oriented, flat - omni)
        } else {
            (LightKind::Directional, flat - omni - oriented)
        }
    }

    /// The flat number of light `index` of type `kind`: the inverse of [`Self::locate`].
    pub fn flat(&self, kind: LightKind, index: u32) -> u32 {
        index
            + match kind {
                LightKind::Omni => 0,
                LightKind::Oriented => self.omni as u32,
                LightKind::Directional => (self.omni + self.oriented) as u32,
            }
    }
}

impl LightSet {
    /// The type and the index within its type of light `flat` ([`LightCounts::locate`]).
    pub fn locate(&self, flat: u32) -> (LightKind, u32) {
        self.counts().locate(flat)
    }

    /// The counts by type.
    pub fn counts(&self) -> LightCounts {
        LightCounts {
            omni: self.omni.len(),
            oriented: self.oriented.len(),
            directional: self.directional.len(),
        }
    }

    /// The number of lights of all types.
    pub fn len(&self) -> usize {
        self.omni.len() + self.oriented.len() + self.directional.len()
    }

    /// Whether there are no lights at all.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Oriented light `i` at shutter time `time` (a fraction of the shutter, 0 to 1): where
    /// its emitter has carried it. At time 0, or with nothing moving, the light as stored.
    #[inline]
    pub fn oriented_at(&self, i: usize, time: f32) -> OrientedLight {
        let mut light = self.oriented[i];
        if let Some(&d) = self.motion.get(i) {
            // Rounding is monotone: p + fl(t d) stays within [p, p + d] per component for t
            // in [0, 1], so the light tree's box over both ends holds it at every time.
            light.position += time * d;
        }
        light
    }

    /// Appends oriented lights with their displacements over the shutter (`motion` empty,
    /// or one per light: see [`LightSet::motion`]).
    pub fn extend_oriented(&mut self, lights: Vec<OrientedLight>, motion: Vec<Vec3>) {
        debug_assert!(motion.is_empty() || motion.len() == lights.len());
        if !motion.is_empty() || !self.motion.is_empty() {
            self.motion.resize(self.oriented.len(), Vec3::ZERO);
            if motion.is_empty() {
                self.motion
                    .resize(self.oriented.len() + lights.len(), Vec3::ZERO);
            } else {
                self.motion.extend(motion);
            }
        }
        self.oriented.extend(lights);
    }

    /// Whether any light moves during the shutter.
    pub fn moves(&self) -> bool {
        self.motion.iter().any(|d| *d != Vec3::ZERO)
    }
}

/// The three light types, as the trees and the bounds tell them apart.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
pub enum LightKind {
    /// G = 1 / d^2.
    Omni,
    /// G = cos / d^2.
    Oriented,
    /// G = 1; boxes bound travel directions.
    Directional,
}
