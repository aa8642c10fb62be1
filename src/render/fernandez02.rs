//! `fernandez02`: local illumination environments, after Fernandez, Bala and Greenberg,
//! "Local illumination environments for direct lighting acceleration" (EGWR 2002): for a
//! region of coherent shading points, each light is classified once as fully visible, fully
//! occluded or partially visible, and the partial ones keep the list of the triangles that
//! were seen to block them. A shading point then adds the visible lights without a shadow
//! ray, skips the occluded ones, and tests the partial ones against their few blockers only.
//!
//! What is implemented:
//! - Regions are image tiles of `TILE` x `TILE` pixels (the paper uses the cells of an octree
//!   over the scene; for eye rays an image tile is a region of coherent shading points with
//!   no world-space resolution to tune, as `swz94` does). A region is classified once, by
//!   the first thread that needs it, from the region alone: its result does not depend on
//!   which thread computes it or when.
//! - Classification: N = `--samples` eye rays through the tile (jittered Hammersley points,
//!   seeded by the tile's index), and from each hit a shadow ray to every light whose M * G
//!   is not zero there, traced with Embree's closest hit and continued past each hit for up
//!   to `LAYERS` blockers. A light every one of whose rays got through is visible; one every
//!   ray of which was blocked is occluded; the others are partial, with the union of the
//!   triangles their rays hit as their blocker list. A light no sample point could test
//!   (it lit none of them) keeps an ordinary Embree shadow ray, as does a partial light with
//!   more than `MAX_BLOCKERS` blockers (where Embree's tree beats a linear test).
//! - At a shading point, the partial lights' shadow rays are tested against their blockers
//!   by an exact ray-triangle test (Moller and Trumbore 1997) in Rust.
//!
//! Cost: per region, N eye rays and N x (lights lit there) Embree rays (more where they are
//! blocked, up to `LAYERS` each); per shading point, every light's M * G (as brute force),
//! one blocker-list test per partial light, and an Embree ray per untested light. Memory:
//! a byte per light per region, plus the blocker lists. Both kinds of shadow ray, and the
//! classification's, are counted in `shadow_rays`.
//!
//! Biased: a light's class holds only at the sample points. A light seen unblocked from
//! every one of them can be shadowed elsewhere in the tile, a blocker no sample ray met is
//! missed; both vanish as N grows (every pixel of the tile sampled, the partial lists hold
//! every blocker there).

use std::cell::RefCell;
use std::sync::OnceLock;

use glam::{Vec2, Vec3};

use super::Counters;
use super::batch::ShadowBatch;
use super::integrator::{Integrator, SampleKey};
use super::shading::ShadingPoint;
use crate::color::luminance;
use crate::embree::{self, Ray, ShadowRay, offset_scale};
use crate::lights::LightSet;
use crate::sampling::{Rng, Stream, radical_inverse_base2};
use crate::scene::{Camera, Geometry, Scene};

/// Side of a region, pixels: large enough that N sample points per region cost a fraction
/// of a shadow ray per light per pixel (N / 256 at N = `--samples`).
pub const TILE: u32 = 16;

/// Blockers recorded along one classification ray: a ray through a wall and the pillar
/// behind it must know both, or a shading point's ray that misses the first would pass.
pub const LAYERS: u32 = 4;

/// The longest blocker list tested in Rust; a partial light with more goes to Embree.
pub const MAX_BLOCKERS: usize = 64;

/// A light's class in a region.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
enum Class {
    /// Untested (no sample point was lit by it), or too many blockers: an Embree ray.
    Traced = 0,
    /// Unblocked at every sample point: added without a shadow ray.
    Visible = 1,
    /// Blocked at every sample point: skipped.
    Occluded = 2,
    /// Both: tested against its blockers.
    Partial = 3,
}

/// A partial light and its blockers, `start..end` of the region's list.
#[derive(Clone, Copy, Debug)]
struct Partial {
    flat: u32,
    start: u32,
    end: u32,
}

/// A region's local illumination environment.
#[derive(Clone, Debug, Default)]
struct Environment {
    /// Each light's class, in flat order.
    classes: Vec<Class>,
    /// The partial lights, ascending by flat index.
    partial: Vec<Partial>,
    /// Their blockers' triangle indices.
    blockers: Vec<u32>,
}

impl Environment {
    /// The blockers of partial light `flat`.
    fn blockers_of(&self, flat: u32) -> &[u32] {
        let i = self.partial.partition_point(|p| p.flat < flat);
        match self.partial.get(i) {
            Some(p) if p.flat == flat => &self.blockers[p.start as usize..p.end as usize],
            _ => &[],
        }
    }
}

/// A thread's scratch for classifying a region, kept between regions.
#[derive(Default)]
struct Scratch {
    /// Per light: rays that got through, and rays that were blocked.
    through: Vec<u32>,
    blocked: Vec<u32>,
    /// (flat index, triangle) of every blocker seen.
    hits: Vec<(u32, u32)>,
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

/// Local illumination environments per image tile.
pub struct Fernandez02<'a> {
    lights: &'a LightSet,
    scene: &'a Scene,
    rays: &'a embree::Scene,
    camera: Camera,
    samples: u32,
    seed: u64,
    tiles_x: u32,
    regions: Vec<OnceLock<Environment>>,
}

impl<'a> Fernandez02<'a> {
    /// The integrator for `scene`'s film, classifying each region from `samples` points,
    /// seeded by `seed`.
    pub fn new(
        scene: &'a Scene,
        lights: &'a LightSet,
        rays: &'a embree::Scene,
        samples: u32,
        seed: u64,
    ) -> Fernandez02<'a> {
        let tiles_x = scene.film.width.div_ceil(TILE);
        let tiles = tiles_x as usize * scene.film.height.div_ceil(TILE) as usize;
        Fernandez02 {
            lights,
            scene,
            rays,
            camera: scene.camera(),
            samples,
            seed,
            tiles_x,
            regions: (0..tiles).map(|_| OnceLock::new()).collect(),
        }
    }

    /// The environment of `key`'s tile, classified on first use (its rays counted in
    /// `counters` of the call that classifies it, so that the totals do not depend on the
    /// schedule).
    fn environment(&self, key: SampleKey, counters: &mut Counters) -> &Environment {
        let (tx, ty) = (key.x / TILE, key.y / TILE);
        let id = ty * self.tiles_x + tx;
        let mut spent = 0;
        let env = self.regions[id as usize].get_or_init(|| {
            let (env, rays) = self.classify(tx, ty, id);
            spent = rays;
            env
        });
        counters.shadow_rays += spent;
        env
    }

    /// The environment of tile (`tx`, `ty`), index `id`, and the Embree rays it took.
    fn classify(&self, tx: u32, ty: u32, id: u32) -> (Environment, u64) {
        let film = self.scene.film;
        let (x0, y0) = (tx * TILE, ty * TILE);
        let size = Vec2::new(
            ((x0 + TILE).min(film.width) - x0) as f32,
            ((y0 + TILE).min(film.height) - y0) as f32,
        );
        let n = self.lights.len();
        let mut rng = Rng::new(self.seed, Stream::Environments, &[id as u64]);
        let shift = rng.next_f32();
        let mut rays = 0u64;
        SCRATCH.with_borrow_mut(
            |Scratch {
                 through,
                 blocked,
                 hits,
             }| {
                through.clear();
                through.resize(n, 0);
                blocked.clear();
                blocked.resize(n, 0);
                hits.clear();
                for s in 0..self.samples {
                    let u = Vec2::new(
                        (s as f32 + rng.next_f32()) / self.samples as f32,
                        (radical_inverse_base2(s) + shift).fract(),
                    );
                    let ray = self.camera.ray(Vec2::new(x0 as f32, y0 as f32) + u * size);
                    let Some(hit) = self.rays.intersect(&ray) else {
                        continue;
                    };
                    let sp = ShadingPoint::new(self.scene, &ray, &hit);
                    sp.for_each_term(self.lights, |flat, t, _| {
                        let before = hits.len();
                        rays += self.blockers_along(&t.ray, |tri| hits.push((flat, tri)));
                        if hits.len() > before {
                            blocked[flat as usize] += 1;
                        } else {
                            through[flat as usize] += 1;
                        }
                    });
                }
                hits.sort_unstable();
                hits.dedup();
                let mut env = Environment {
                    classes: Vec::with_capacity(n),
                    ..Environment::default()
                };
                let mut next = 0;
                for flat in 0..n as u32 {
                    let (t, b) = (through[flat as usize], blocked[flat as usize]);
                    let start = next;
                    while next < hits.len() && hits[next].0 == flat {
                        next += 1;
                    }
                    let class = match (t > 0, b > 0) {
                        (false, false) => Class::Traced,
                        (true, false) => Class::Visible,
                        (false, true) => Class::Occluded,
                        (true, true) if next - start > MAX_BLOCKERS => Class::Traced,
                        (true, true) => {
                            let first = env.blockers.len() as u32;
                            env.blockers.extend(hits[start..next].iter().map(|h| h.1));
                            env.partial.push(Partial {
                                flat,
                                start: first,
                                end: env.blockers.len() as u32,
                            });
                            Class::Partial
                        }
                    };
                    env.classes.push(class);
                }
                (env, rays)
            },
        )
    }

    /// Calls `blocker(triangle)` for each of the first `LAYERS` triangles along `ray`, and
    /// returns the Embree calls it took.
    fn blockers_along(&self, ray: &ShadowRay, mut blocker: impl FnMut(u32)) -> u64 {
        if ray.is_empty() {
            return 0;
        }
        let (mut origin, dir, tfar) = (ray.origin(), ray.dir(), ray.tfar());
        let mut travelled = 0.0f32;
        let mut calls = 0;
        for _ in 0..LAYERS {
            calls += 1;
            let Some(hit) = self.rays.intersect(&Ray {
                origin,
                dir,
                time: 0.0,
            }) else {
                break;
            };
            if travelled + hit.t >= tfar {
                break;
            }
            blocker(hit.prim);
            // Past the hit by the offset rule, so that the next query cannot find it again.
            let p = origin + dir * hit.t;
            let step = offset_scale(p);
            travelled += hit.t + step;
            origin = p + dir * step;
        }
        calls
    }
}

/// Whether `ray` hits any of `triangles` of `geometry` within its length.
fn blocked_by(geometry: &Geometry, triangles: &[u32], ray: &ShadowRay) -> bool {
    if ray.is_empty() {
        return false;
    }
    let (origin, dir, tfar) = (ray.origin(), ray.dir(), ray.tfar());
    triangles.iter().any(|&tri| {
        let [a, b, c] = geometry.triangles[tri as usize].map(|v| geometry.positions[v as usize]);
        hit_distance(origin, dir, a, b, c).is_some_and(|t| t > 0.0 && t < tfar)
    })
}

/// The distance along unit `dir` from `origin` at which the ray meets triangle (a, b, c),
/// if it does (Moller and Trumbore, "Fast, minimum storage ray/triangle intersection",
/// 1997).
fn hit_distance(origin: Vec3, dir: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<f32> {
    let (e1, e2) = (b - a, c - a);
    let p = dir.cross(e2);
    let det = e1.dot(p);
    // A ray in the triangle's plane cannot be blocked by it (Embree agrees: no hit).
    if det.abs() <= f32::MIN_POSITIVE {
        return None;
    }
    let inv = 1.0 / det;
    let s = origin - a;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = dir.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    Some(e2.dot(q) * inv)
}

impl Integrator for Fernandez02<'_> {
    fn radiance(&self, sp: &ShadingPoint, key: SampleKey, counters: &mut Counters) -> Vec3 {
        let env = self.environment(key, counters);
        let n = self.lights.len() as u64;
        counters.record_cut(n, n, false);
        let geometry = &self.scene.geometry;
        ShadowBatch::with(|batch| {
            let (mut sum, mut clamped) = (Vec3::ZERO, 0.0f64);
            sp.for_each_term(self.lights, |flat, t, i| {
                let (value, lost) = (t.mg * i, luminance(t.clamped * i));
                let visible = match env.classes[flat as usize] {
                    Class::Visible => true,
                    Class::Occluded => false,
                    Class::Partial => {
                        counters.shadow_rays += 1;
                        !blocked_by(geometry, env.blockers_of(flat), &t.ray)
                    }
                    Class::Traced => {
                        counters.shadow_rays += 1;
                        batch.push(self.rays, value, lost, t.ray);
                        false
                    }
                };
                if visible {
                    sum += value;
                    clamped += lost as f64;
                }
            });
            let (traced, traced_clamped) = batch.finish(self.rays);
            counters.clamped_luminance += clamped + traced_clamped;
            sum + traced
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ray_triangle_test_finds_hits_inside_and_only_inside() {
        let (a, b, c) = (Vec3::ZERO, Vec3::X, Vec3::Y);
        let down = Vec3::NEG_Z;
        let t = hit_distance(Vec3::new(0.25, 0.25, 2.0), down, a, b, c);
        assert!((t.unwrap() - 2.0).abs() < 1e-6, "{t:?}");
        // Outside each edge, and in the plane.
        for o in [
            Vec3::new(-0.1, 0.5, 2.0),
            Vec3::new(0.5, -0.1, 2.0),
            Vec3::new(0.6, 0.6, 2.0),
        ] {
            assert_eq!(hit_distance(o, down, a, b, c), None, "{o}");
        }
        assert_eq!(
            hit_distance(Vec3::new(-1.0, 0.2, 0.0), Vec3::X, a, b, c),
            None
        );
        // Behind the origin: a negative distance, which `blocked_by` refuses.
        let t = hit_distance(Vec3::new(0.25, 0.25, -1.0), down, a, b, c).unwrap();
        assert!(t < 0.0);
    }
}
