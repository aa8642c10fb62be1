//! A pixel's sensor samples: the eye rays through it, at stratified positions in the pixel
//! and, with an open aperture, stratified positions on the lens, each with its filter weight.
//! Every integrator sees the same eye rays for the same seed, so that comparing two methods
//! measures how they shade, not where they look.

use glam::Vec2;

use crate::embree::Ray;
use crate::sampling::{Rng, Stream, radical_inverse, radical_inverse_base2};
use crate::scene::Camera;

/// One eye ray of a pixel.
#[derive(Clone, Copy, Debug)]
pub struct SensorSample {
    /// Index of the eye ray within the pixel, 0 to spp - 1.
    pub sample: u32,
    /// The ray.
    pub ray: Ray,
    /// Its weight in the pixel (the box filter: 1 / spp).
    pub weight: f32,
}

/// The `spp` eye rays of pixel (x, y) of a frame `width` pixels wide, in sample order.
///
/// Film positions: the pixel centre for one ray, else jittered Hammersley points (x
/// stratified, y the base-2 radical inverse, both randomised per pixel) so that any spp is
/// well stratified. Lens positions, when the aperture is open: the Halton sequence in bases
/// 3 and 5 under a per-pixel random shift (Cranley-Patterson rotation), drawn from their own
/// stream so that a pinhole render's film positions do not depend on the lens. Shutter
/// times, when `motion` (the shutter is open and something moves): the base-7 radical
/// inverse under a per-pixel random shift, from a stream of their own likewise; else 0.
pub fn eye_rays(
    camera: &Camera,
    width: u32,
    spp: u32,
    seed: u64,
    (x, y): (u32, u32),
    motion: bool,
) -> impl Iterator<Item = SensorSample> + '_ {
    let index = y as u64 * width as u64 + x as u64;
    let mut rng = Rng::new(seed, Stream::Camera, &[index]);
    let shift = rng.next_f32();
    let lens_shift = camera.lens().is_open().then(|| {
        let mut lens = Rng::new(seed, Stream::Lens, &[index]);
        Vec2::new(lens.next_f32(), lens.next_f32())
    });
    let time_shift = motion.then(|| Rng::new(seed, Stream::Time, &[index]).next_f32());
    let weight = 1.0 / spp as f32;
    (0..spp).map(move |s| {
        let offset = if spp == 1 {
            Vec2::splat(0.5)
        } else {
            Vec2::new(
                (s as f32 + rng.next_f32()) / spp as f32,
                (radical_inverse_base2(s) + shift).fract(),
            )
        };
        let film = Vec2::new(x as f32, y as f32) + offset;
        let lens = match lens_shift {
            Some(shift) => {
                let u = Vec2::new(radical_inverse(3, s), radical_inverse(5, s)) + shift;
                Vec2::new(u.x.fract(), u.y.fract())
            }
            None => Vec2::splat(0.5),
        };
        let mut ray = camera.lens_ray(film, lens);
        if let Some(shift) = time_shift {
            // In [0, 1): the shutter's close is a time the geometry reaches, not one sampled.
            ray.time = (radical_inverse(7, s) + shift).fract();
        }
        SensorSample {
            sample: s,
            ray,
            weight,
        }
    })
}
