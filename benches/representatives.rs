//! Where lightcuts' per-pixel error comes from, and what representative sets do about it: the
//! room of `tests/common` (20,000 omni and oriented lights) at 48 x 36, lightcuts at 0.02
//! against brute force with the same eye rays, on the full frame. Prints, as Markdown:
//! - one eye ray per pixel, the mean of lightcuts images whose trees drew their
//!   representatives from seeds 1001 to 1000 + k, for k = 1 to 16;
//! - 16 and 32 eye rays per pixel with one representative set, and with one set per eye ray
//!   (trees from seeds 1, 2 and 3).
//!
//!     cargo bench --bench representatives

#[path = "../tests/common/mod.rs"]
mod common;

use lightcuts::image::{PixelSamples, compare};
use lightcuts::lighttree::LightTrees;
use lightcuts::render::{Prepared, Selection};
use lightcuts::scene::Method;

const WIDTH: u32 = 48;
const HEIGHT: u32 = 36;

fn room(spp: u32) -> Prepared {
    let mut prepared = common::room(WIDTH, HEIGHT, 20_000);
    prepared.scene.film.spp = spp;
    prepared
}

fn render(prepared: &Prepared, method: Method) -> PixelSamples {
    let cut = lightcuts::cuts::CutSettings::default();
    common::run(prepared, method, Selection::Full, cut)
        .pixels
        .into_samples()
}

/// Lightcuts of the room with `spp` eye rays per pixel and trees of `sets` representative
/// sets drawn from `seed`.
fn lightcuts(spp: u32, seed: u64, sets: usize) -> PixelSamples {
    let prepared = room(spp);
    prepared.set_trees(LightTrees::build(&prepared.lights, seed, sets));
    render(&prepared, Method::Lightcuts)
}

fn main() {
    println!("| trees averaged (one eye ray per pixel) | pixels over 2% | relative RMSE |");
    println!("|---|---|---|");
    let reference = render(&room(1), Method::Brute);
    let mut sum: Vec<[f64; 3]> = vec![[0.0; 3]; reference.pixels.len()];
    for k in 1..=16u64 {
        let image = lightcuts(1, 1000 + k, 1);
        for (s, p) in sum.iter_mut().zip(&image.pixels) {
            for (sc, pc) in s.iter_mut().zip(p.2) {
                *sc += pc as f64;
            }
        }
        let mut mean = image;
        for (p, s) in mean.pixels.iter_mut().zip(&sum) {
            p.2 = s.map(|v| (v / k as f64) as f32);
        }
        let e = compare(&reference, &mean, 0.02).expect("same frame");
        println!(
            "| {k} | {:.2}% | {:.2}% |",
            100.0 * e.fraction_over_threshold,
            100.0 * e.relative_rmse
        );
    }

    println!();
    println!(
        "| eye rays per pixel | representative sets | tree seed | pixels over 2% | relative RMSE |"
    );
    println!("|---|---|---|---|---|");
    for spp in [16, 32] {
        let reference = render(&room(spp), Method::Brute);
        for (sets, seed) in [
            (1, 1),
            (spp as usize, 1),
            (spp as usize, 2),
            (spp as usize, 3),
        ] {
            let e = compare(&reference, &lightcuts(spp, seed, sets), 0.02).expect("same frame");
            println!(
                "| {spp} | {sets} | {seed} | {:.2}% | {:.2}% |",
                100.0 * e.fraction_over_threshold,
                100.0 * e.relative_rmse
            );
        }
    }
}
