//! Indirect light as virtual point lights: instant radiosity (Keller 1997; notes section 1).
//!
//! Light paths start at every converted light (area samples, `[[light]]` entries, environment,
//! sun and sky), chosen in proportion to emitted flux, and bounce off the scene's diffuse
//! reflectance. At each hit y with reflectance rho and normal n (turned toward the arriving
//! path), a path of flux Phi leaves an oriented light of intensity Phi * rho / pi: a cosine
//! emitter whose emitted flux is Phi * rho. The first bounce always continues; after it,
//! Russian roulette keeps a path with probability min(1, max rho) and divides by it. Glossy
//! lobes neither leave VPLs nor scatter paths (no caustics, as the lecture says).
//!
//! Clamping: a VPL's geometric term uses max(d, clamp * D) for the distance d to the receiver,
//! D the diagonal of the scene's bounding box, so that VPLs cannot give the receivers next to
//! them spikes; the renderer reports how much light this removed.

use std::f32::consts::PI;

use glam::{Vec2, Vec3};
use serde::Serialize;

use super::sampler::{LightSampler, PowerDistribution};
use crate::color::luminance;
use crate::embree::{self, Ray, offset_scale};
use crate::sampling::{
    Rng, Stream, radical_inverse_base2, square_to_cosine_hemisphere, square_to_disk,
    square_to_sphere, to_frame,
};
use crate::scene::{IndirectSettings, PerType, Scene};
use crate::scene::{LightCounts, LightKind, LightSet, OrientedLight};

/// Where a point light came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
pub enum Source {
    /// A `[[light]]` entry of the scene file.
    Light,
    /// A sample of an area light.
    Area,
    /// A region of the environment map.
    Environment,
    /// The sun.
    Sun,
    /// A region of the sky.
    Sky,
}

/// Lights (or VPLs) counted by where they came from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct SourceCounts {
    /// From `[[light]]` entries.
    pub light: usize,
    /// From area lights.
    pub area: usize,
    /// From the environment map.
    pub environment: usize,
    /// From the sun.
    pub sun: usize,
    /// From the sky.
    pub sky: usize,
}

impl SourceCounts {
    /// Counts `n` more from `source`.
    pub fn add(&mut self, source: Source, n: usize) {
        *match source {
            Source::Light => &mut self.light,
            Source::Area => &mut self.area,
            Source::Environment => &mut self.environment,
            Source::Sun => &mut self.sun,
            Source::Sky => &mut self.sky,
        } += n;
    }
}

/// The sources of a [`LightSet`]'s lights: each type's list is made of runs from one source,
/// in the order they were appended.
#[derive(Clone, Debug, Default, Serialize, serde::Deserialize)]
pub struct Origins {
    /// Per type: the end of each run (one past its last light) and its source.
    runs: PerType<Vec<(usize, Source)>>,
}

impl Origins {
    /// Records that the lights of `set` appended since the last call came from `source`.
    pub fn mark(&mut self, set: &LightSet, source: Source) {
        let lens = set.counts();
        for (runs, &len) in self.runs.as_mut_array().into_iter().zip(lens.as_array()) {
            if runs.last().map_or(0, |r| r.0) < len {
                runs.push((len, source));
            }
        }
    }

    /// How many lights of each source there are.
    pub fn counts(&self) -> SourceCounts {
        let mut counts = SourceCounts::default();
        for runs in self.runs.as_array() {
            let mut start = 0;
            for &(end, source) in runs {
                counts.add(source, end - start);
                start = end;
            }
        }
        counts
    }

    /// Where light `index` of type `kind` came from; `None` for a VPL (instant radiosity
    /// appends them after every marked run).
    pub fn source(&self, kind: LightKind, index: usize) -> Option<Source> {
        let runs = self.runs.get(kind);
        (index < runs.last().map_or(0, |r| r.0)).then(|| Self::of(runs, index))
    }

    fn of(runs: &[(usize, Source)], i: usize) -> Source {
        runs[runs.partition_point(|r| r.0 <= i)].1
    }
}

/// What instant radiosity made, for the statistics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct IndirectStats {
    /// VPLs made.
    pub vpls: usize,
    /// Light paths traced.
    pub paths: u64,
    /// VPLs by the source of their path.
    pub vpls_by_source: SourceCounts,
    /// VPLs by the type of the point light their path started from.
    pub vpls_by_light_type: LightCounts,
    /// The clamp distance, scene units (0: no clamping).
    pub clamp_distance: f32,
}

/// Paths give up after this many times the VPLs asked for, should the lights miss the scene.
const MAX_PATHS_PER_VPL: u64 = 16;

/// One light paths can start from.
struct Emitter {
    source: Source,
    kind: Kind,
    /// Emitted flux, W per channel.
    flux: Vec3,
}

enum Kind {
    Omni(Vec3),
    Oriented(Vec3, Vec3),
    /// Travel direction; paths start on a disk across the scene's bounding sphere.
    Directional(Vec3),
}

/// The VPLs of instant radiosity for `lights` in `scene`, traced with `rays`.
pub fn instant_radiosity(
    scene: &Scene,
    rays: &embree::Scene,
    lights: &LightSet,
    origins: &Origins,
    settings: &IndirectSettings,
    seed: u64,
) -> (Vec<OrientedLight>, IndirectStats) {
    let bounds = scene.geometry.bounds();
    let mut stats = IndirectStats::default();
    if settings.vpls == 0 || settings.max_bounces == 0 || scene.geometry.triangles.is_empty() {
        return (Vec::new(), stats);
    }
    let (centre, radius) = (bounds.centre(), scene.geometry.bounding_radius());
    stats.clamp_distance = settings.clamp * 2.0 * radius;
    let clamp_distance_squared = stats.clamp_distance * stats.clamp_distance;

    // The emitter from the lights' power distribution, pbrt-v4's choice of light for light
    // paths (the same distribution the `power` baseline draws from).
    let power = PowerDistribution::new(lights, radius);
    let total = power.total();
    if total <= 0.0 {
        return (Vec::new(), stats);
    }

    let target = settings.vpls as usize;
    let mut vpls = Vec::with_capacity(target + settings.max_bounces as usize);
    let shift = Rng::new(seed, Stream::Indirect, &[u64::MAX]).next_f32() as f64;
    let mut paths = 0u64;
    while vpls.len() < target && paths < MAX_PATHS_PER_VPL * target as u64 {
        let mut rng = Rng::new(seed, Stream::Indirect, &[paths]);
        // The emitter from a randomly shifted van der Corput sequence: any prefix of the
        // paths is stratified over the lights' flux.
        let u = (radical_inverse_base2(paths as u32) as f64 + shift).fract();
        let chosen = power.sample(u).expect("the lights have power");
        let e = emitter(lights, origins, chosen.kind, chosen.index, radius);
        // Flux / p, p the light's share of the total power, from the light's own power
        // rather than the CDF's difference (`chosen.p`), whose rounding differs.
        let mut flux = e.flux * (total as f32 / luminance(e.flux));
        paths += 1;
        let mut ray = emit(&e, &mut rng, centre, radius);
        for bounce in 1..=settings.max_bounces {
            let Some(hit) = rays.intersect(&ray) else {
                break;
            };
            let y = ray.origin + ray.dir * hit.t;
            let rho = scene.diffuse_at(hit.prim as usize, hit.u, hit.v);
            if rho.max_element() <= 0.0 || hit.ng == Vec3::ZERO {
                break;
            }
            let n = if hit.ng.dot(ray.dir) < 0.0 {
                hit.ng
            } else {
                -hit.ng
            };
            vpls.push(OrientedLight {
                position: y,
                normal: n,
                intensity: flux * rho / PI,
                clamp_distance_squared,
            });
            stats.vpls_by_source.add(e.source, 1);
            match e.kind {
                Kind::Omni(_) => stats.vpls_by_light_type.omni += 1,
                Kind::Oriented(..) => stats.vpls_by_light_type.oriented += 1,
                Kind::Directional(_) => stats.vpls_by_light_type.directional += 1,
            }
            if bounce == settings.max_bounces {
                break;
            }
            let keep = if bounce == 1 {
                1.0
            } else {
                rho.max_element().min(1.0)
            };
            if rng.next_f32() >= keep {
                break;
            }
            flux *= rho / keep;
            let dir = to_frame(n, square_to_cosine_hemisphere(next2(&mut rng)));
            ray = Ray::leaving(y, hit.ng, dir, 0.0);
        }
    }
    // Each path carried the whole flux; the VPLs share it among the paths.
    for v in &mut vpls {
        v.intensity /= paths as f32;
    }
    stats.vpls = vpls.len();
    stats.paths = paths;
    (vpls, stats)
}

fn next2(rng: &mut Rng) -> Vec2 {
    Vec2::new(rng.next_f32(), rng.next_f32())
}

/// Light `index` of type `kind` as an emitter, with its emitted flux: 4 pi I (omni), pi I
/// (oriented: a cosine emitter), E pi R^2 (directional: what crosses the scene's bounding
/// sphere of radius `radius`).
fn emitter(
    lights: &LightSet,
    origins: &Origins,
    kind: LightKind,
    index: u32,
    radius: f32,
) -> Emitter {
    let i = index as usize;
    match kind {
        LightKind::Omni => Emitter {
            source: Origins::of(&origins.runs.omni, i),
            kind: Kind::Omni(lights.omni[i].position),
            flux: lights.omni[i].flux(),
        },
        LightKind::Oriented => {
            let l = &lights.oriented[i];
            Emitter {
                source: Origins::of(&origins.runs.oriented, i),
                kind: Kind::Oriented(l.position, l.normal),
                flux: l.flux(),
            }
        }
        LightKind::Directional => {
            let l = &lights.directional[i];
            Emitter {
                source: Origins::of(&origins.runs.directional, i),
                kind: Kind::Directional(l.direction),
                flux: l.flux(radius),
            }
        }
    }
}

/// The first ray of a path from `e`, its direction distributed as the light emits.
fn emit(e: &Emitter, rng: &mut Rng, centre: Vec3, radius: f32) -> Ray {
    match e.kind {
        Kind::Omni(p) => Ray {
            origin: p,
            dir: square_to_sphere(next2(rng)),
            time: 0.0,
        },
        Kind::Oriented(p, n) => Ray::leaving(
            p,
            n,
            to_frame(n, square_to_cosine_hemisphere(next2(rng))),
            0.0,
        ),
        Kind::Directional(d) => {
            let disk = square_to_disk(next2(rng)) * radius;
            let (t, b) = d.any_orthonormal_pair();
            // Start just outside the bounding sphere, so that every triangle is ahead.
            let back = radius + offset_scale(centre + Vec3::splat(radius));
            Ray {
                origin: centre - d * back + t * disk.x + b * disk.y,
                dir: d,
                time: 0.0,
            }
        }
    }
}
