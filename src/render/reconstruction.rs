//! `reconstruction`: Lightcuts' reconstruction cuts (Walter et al. 2005, section 5). Full
//! cuts are made at sparse image samples, and every eye ray's cut takes its visibility from
//! the samples around it where they agree, tracing shadow rays only where they do not.
//!
//! What is implemented:
//! - Image samples at the corners of `spacing` x `spacing` blocks of pixels (film positions
//!   (i spacing, j spacing)), and of their halves down to single pixels where needed
//!   (adaptive, as the paper's image samples are): each a pinhole eye ray (the lens centre,
//!   shutter time 0) with a full lightcut (representative set 0), made once, by the first
//!   thread that needs it, and kept for the render ([`SampleCut`]: per node in or above its
//!   cut, visible, blocked or mixed).
//! - An eye ray's shading point reads the four corners of the largest block around its
//!   pixel whose samples are all *similar* to it: normals within about 26 degrees, and the
//!   sample in the point's tangent plane to within a slope of 1/4 (not across a depth
//!   edge). Its cut is then selected as Lightcuts selects it (the same bounds, threshold and
//!   the eye ray's representatives), asking the samples as each cluster is made
//!   ([`Neighbours`]). Where even a pixel's own corners are not all similar (silhouettes,
//!   fine detail) and for points in a medium, it is the Lightcut, bit for bit. All four,
//!   because samples on one side only extrapolate: with two (a block's upper corners on the
//!   Cornell box's floor, the lower ones past its front edge), the strip of floor between a
//!   shadow and the edge came out black, 100% off. The material does not matter: visibility
//!   is geometry's (it is evaluated at the point, as in Lightcuts).
//!
//! Cost: a full cut per image sample (one per spacing^2 pixels where the surface is smooth,
//! up to one per pixel along edges, shared by the eye rays around it), then per eye ray
//! the Lightcut's bounds and estimates, a hash look-up per sample for each node in or
//! above that sample's cut, and shadow rays only where the samples disagree. What it can get wrong: a shadow edge narrower than the samples' spacing that
//! none of them sees, and the visibility of lights under a sample's cut node taken from
//! that node's one representative. Its picture is biased, not noisy, there.

use std::cell::RefCell;
use std::sync::OnceLock;

use glam::{Vec2, Vec3};

use super::Counters;
use super::integrator::{Integrator, SampleKey};
use super::lightcuts::Lightcuts;
use super::shading::ShadingPoint;
use crate::cuts::{
    MAX_NEIGHBOURS, NeighbourScratch, Neighbours, SampleCut, SampleRecorder, TraceAll,
};
use crate::embree;
use crate::scene::{Camera, Scene};

/// Least cosine between a shading point's normal and a similar sample's (about 26 degrees).
pub const MIN_NORMAL_COS: f32 = 0.9;
/// Largest slope of a similar sample out of the shading point's tangent plane: distance
/// along the normal over distance.
pub const MAX_SLOPE: f32 = 0.25;

/// A full cut at an image sample, and where it was made.
struct Sample {
    /// The shading point's position and normal.
    p: Vec3,
    n: Vec3,
    /// What its cut found.
    cut: SampleCut,
}

impl Sample {
    /// Whether this sample can speak for `sp`'s visibility.
    fn similar(&self, sp: &ShadingPoint) -> bool {
        let d = sp.p - self.p;
        self.n.dot(sp.n) >= MIN_NORMAL_COS && d.dot(self.n).abs() <= MAX_SLOPE * d.length()
    }
}

/// Reconstruction cuts over the light trees.
pub struct Reconstruction<'a> {
    /// Makes every cut.
    lightcuts: Lightcuts<'a>,
    scene: &'a Scene,
    rays: &'a embree::Scene,
    camera: Camera,
    /// Pixels between the coarsest image samples.
    spacing: u32,
    /// Points per row of the finest grid (every pixel corner).
    columns: u32,
    /// The image samples at every pixel corner, row-major, each made when first needed
    /// (`None`: its eye ray saw no surface); boxed, for a small grid of mostly empty cells.
    samples: Vec<OnceLock<Option<Box<Sample>>>>,
}

impl<'a> Reconstruction<'a> {
    /// Reconstruction cuts with `lightcuts`' trees and settings, over `scene` (its rays
    /// answered by `rays`, its camera `camera`), image samples `spacing` pixels apart at
    /// the coarsest.
    pub fn new(
        lightcuts: Lightcuts<'a>,
        scene: &'a Scene,
        rays: &'a embree::Scene,
        camera: Camera,
        spacing: u32,
    ) -> Reconstruction<'a> {
        let film = scene.film;
        // The last block may reach past the frame's edge.
        let columns = film.width.div_ceil(spacing) * spacing + 1;
        let rows = film.height.div_ceil(spacing) * spacing + 1;
        Reconstruction {
            lightcuts,
            scene,
            rays,
            camera,
            spacing,
            columns,
            samples: (0..columns as usize * rows as usize)
                .map(|_| OnceLock::new())
                .collect(),
        }
    }

    /// The image sample at pixel corner (i, j), made if it is not yet; its shadow rays are
    /// counted in `counters` by the eye ray that makes it.
    fn sample(&self, i: u32, j: u32, counters: &mut Counters) -> Option<&Sample> {
        self.samples[(j * self.columns + i) as usize]
            .get_or_init(|| {
                let film = Vec2::new(i as f32, j as f32);
                let ray = self.camera.lens_ray(film, Vec2::splat(0.5));
                let hit = self.rays.intersect(&ray)?;
                let sp = ShadingPoint::new(self.scene, &ray, &hit);
                // Its cut is not one of the frame's: only its shadow rays count.
                let mut own = Counters::default();
                let mut recorder = SampleRecorder::default();
                self.lightcuts.cut(&sp, 0, &mut recorder, &mut own);
                counters.shadow_rays += own.shadow_rays;
                counters.image_samples += 1;
                Some(Box::new(Sample {
                    p: sp.p,
                    n: sp.n,
                    cut: SampleCut::new(&recorder.made),
                }))
            })
            .as_deref()
    }

    /// The corners of the largest block around pixel (x, y), `spacing` pixels across
    /// and halved down to 1, whose four samples are all similar to `sp`.
    fn corners(
        &self,
        sp: &ShadingPoint,
        (x, y): (u32, u32),
        counters: &mut Counters,
    ) -> Option<[&SampleCut; MAX_NEIGHBOURS]> {
        let mut size = self.spacing;
        loop {
            let (i, j) = (x / size * size, y / size * size);
            let corners = [(i, j), (i + size, j), (i, j + size), (i + size, j + size)];
            let mut near: [Option<&SampleCut>; MAX_NEIGHBOURS] = [None; MAX_NEIGHBOURS];
            for (n, (i, j)) in near.iter_mut().zip(corners) {
                *n = self
                    .sample(i, j, counters)
                    .filter(|s| s.similar(sp))
                    .map(|s| &s.cut);
                if n.is_none() {
                    break;
                }
            }
            if let [Some(a), Some(b), Some(c), Some(d)] = near {
                return Some([a, b, c, d]);
            }
            if size == 1 {
                return None;
            }
            size /= 2;
        }
    }
}

impl Integrator for Reconstruction<'_> {
    fn radiance(&self, sp: &ShadingPoint, key: SampleKey, counters: &mut Counters) -> Vec3 {
        let set = key.sample as usize;
        let near = if sp.volume {
            None
        } else {
            self.corners(sp, (key.x, key.y), counters)
        };
        let Some(near) = near else {
            return self.lightcuts.cut(sp, set, &mut TraceAll, counters);
        };
        counters.interpolated += 1;
        SCRATCH.with_borrow_mut(|scratch| {
            let mut neighbours = Neighbours::new(&near, std::mem::take(scratch));
            let radiance = self.lightcuts.cut(sp, set, &mut neighbours, counters);
            *scratch = neighbours.into_scratch();
            radiance
        })
    }
}

thread_local! {
    static SCRATCH: RefCell<NeighbourScratch> = RefCell::default();
}
