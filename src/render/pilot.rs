//! The pilot `lightcuts prepare` records for the tiles of a render farm: an estimate of each
//! row's work, so that `render --tile I/N --prepared` cuts its bands at equal work
//! ([`Bands::by_work`](crate::image::Bands::by_work)) instead of equal rows. On grand-central
//! equal bands of 60 rows traced from 18% fewer to 18% more shadow rays than an eighth of the
//! frame's (docs/benchmarks.md, "Renders at scale"): the job array waits for its slowest tile.

use serde::{Deserialize, Serialize};

use super::{Pixels, Prepared, RenderOptions, Selection, render};
use crate::error::Result;
use crate::scene::MethodSettings;

/// One pixel in this many is rendered by the pilot: on grand-central (640 x 480) 19,200
/// pixels, about 40 per row, at a sixteenth of the frame's time.
pub const PILOT_SHARE: usize = 16;

/// Each row's estimated work in a frame of `width` x `height` at the prepared eye rays per
/// pixel.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pilot {
    /// The frame's width.
    pub width: u32,
    /// The frame's height.
    pub height: u32,
    /// Each row's estimated seconds on one thread: positive.
    pub rows: Vec<f32>,
}

impl Pilot {
    /// The pilot of `prepared`'s frame by `integrator`: one pixel in [`PILOT_SHARE`], drawn
    /// by the scene's seed, rendered and timed, a row's work taken as the mean time of its
    /// pixels times its width (a row the draw missed: the mean pixel's). Time rather than a
    /// count: on the tableau, seconds per cut node differ by 30% between bands of rows
    /// (materials, the depth of the BVH where the rays go), more than the bands may. The
    /// bands are then not the same from one `prepare` to the next, but every tile of a job
    /// reads the same file, and the pixels do not depend on them.
    /// Renders on `threads` threads (0: one per core).
    pub fn measure(
        prepared: &Prepared,
        integrator: MethodSettings,
        threads: usize,
    ) -> Result<Pilot> {
        let film = prepared.scene.film;
        let (width, height) = (film.width as usize, film.height as usize);
        let n = (width * height / PILOT_SHARE).max(1);
        let options = RenderOptions {
            seed: prepared.scene.seed,
            threads,
            ..RenderOptions::new(integrator, Selection::Subset(n))
        };
        let out = render(prepared, &options)?;
        let Pixels::Samples(samples) = &out.pixels else {
            unreachable!("a subset of pixels gives samples")
        };
        let mut sum = vec![0.0f64; height];
        let mut count = vec![0u32; height];
        for (&(_, y, _), &seconds) in samples.pixels.iter().zip(&out.pixel_seconds) {
            sum[y as usize] += seconds as f64;
            count[y as usize] += 1;
        }
        // A row the draw missed takes the mean pixel.
        let mean = sum.iter().sum::<f64>() / count.iter().sum::<u32>().max(1) as f64;
        let rows: Vec<f32> = sum
            .iter()
            .zip(&count)
            .map(|(&s, &c)| {
                let per_pixel = if c > 0 { s / c as f64 } else { mean };
                // A clock too coarse to see a pixel still weighs it.
                (per_pixel * width as f64).max(1e-9) as f32
            })
            .collect();
        Ok(Pilot {
            width: film.width,
            height: film.height,
            rows,
        })
    }
}
