//! fernandez02 and donikian06 on the 20,000-light room (issue 16's target: relative RMSE at
//! most 5% at the high end of their `--samples` range): each at 4, 16, 64 and 256 samples
//! against brute force on every pixel, with shadow rays per eye ray and render seconds,
//! and power at the same shadow rays as a yardstick. The relative RMSE of one render is
//! decided by its worst pixels where a method draws lights at random (donikian06, power):
//! the median and mean relative errors are given beside it.
//!
//!     cargo bench --bench regions -- [--width 64] [--lights 20000]

#[path = "../tests/common/mod.rs"]
mod common;

use lightcuts::image::PixelSamples;
use lightcuts::render::{Prepared, RenderOptions, Selection, render};
use lightcuts::scene::{Method, Settings};

fn main() {
    let (mut width, mut lights) = (64u32, 20_000usize);
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().expect("a value after the flag");
        match a.as_str() {
            "--width" => width = value().parse().expect("--width W"),
            "--lights" => lights = value().parse().expect("--lights N"),
            _ => {}
        }
    }
    let prepared = common::room(width, width * 3 / 4, lights);
    let reference = run(&prepared, Method::Brute, 1).0;
    println!(
        "The room of `tests/common`, {lights} lights, {width} x {}, 1 eye ray per pixel, every pixel",
        width * 3 / 4
    );
    println!();
    println!(
        "| method | samples | render s | shadow rays per eye ray | relative RMSE | mean relative error | median relative error |"
    );
    println!("|---|---|---|---|---|---|---|");
    for method in [Method::Fernandez02, Method::Donikian06, Method::Power] {
        for samples in [4, 16, 64, 256] {
            let (pixels, seconds, rays) = run(&prepared, method, samples);
            let e = common::errors(&reference, &pixels);
            println!(
                "| {} | {samples} | {seconds:.2} | {rays:.0} | {:.2}% | {:.2}% | {:.2}% |",
                method.name(),
                100.0 * e.rmse,
                100.0 * e.mean,
                100.0 * e.median
            );
        }
    }
}

/// Every pixel of `prepared` by `method` at `samples`: the pixels, render seconds and
/// shadow rays per eye ray.
fn run(prepared: &Prepared, method: Method, samples: u32) -> (PixelSamples, f64, f64) {
    let mut settings = Settings {
        method,
        ..Settings::default()
    };
    settings.samples.flag(Some(samples as i64));
    let options = RenderOptions::new(settings.resolve().expect("valid"), Selection::Full);
    let out = render(prepared, &options).expect("renders");
    let c = out.counters;
    (
        out.pixels.into_samples(),
        out.seconds,
        c.shadow_rays as f64 / c.eye_rays.max(1) as f64,
    )
}
