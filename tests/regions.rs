//! The region-based methods against the exact `brute` integrator: fernandez02 (local
//! illumination environments per tile) and donikian06 (iterative adaptive sampling per
//! block) come closer to brute force as `--samples` grows, close to it at the top of their
//! report range on the room, and give the same bits with one and two threads.

mod common;

use common::{Errors, cornell, room};
use lightcuts::image::PixelSamples;
use lightcuts::render::{Prepared, RenderOptions, RenderOutput, Selection, render};
use lightcuts::scene::{Method, Settings};

/// Renders every pixel of `prepared` by `method` at `samples` on `threads` threads.
fn run(prepared: &Prepared, method: Method, samples: u32, threads: usize) -> RenderOutput {
    let mut settings = Settings {
        method,
        ..Settings::default()
    };
    settings.samples.flag(Some(samples as i64));
    let options = RenderOptions {
        threads,
        ..RenderOptions::new(settings.resolve().expect("valid settings"), Selection::Full)
    };
    render(prepared, &options).expect("render")
}

/// The errors of `method` at each of `samples`.
fn errors(
    prepared: &Prepared,
    reference: &PixelSamples,
    method: Method,
    samples: &[u32],
) -> Vec<Errors> {
    samples
        .iter()
        .map(|&n| {
            let out = run(prepared, method, n, 2);
            let rays = out.counters.shadow_rays as f64 / out.counters.eye_rays as f64;
            let errors = common::errors(reference, &out.pixels.into_samples());
            eprintln!(
                "{}: {n} samples, {errors:?}, {rays:.0} shadow rays per eye ray",
                method.name()
            );
            errors
        })
        .collect()
}

#[test]
fn fernandez02_and_donikian06_converge_to_brute_force_on_the_room() {
    // 3,000 lights among the pillars at 64 x 48: 4 x 3 fernandez02 tiles, 2 x 2 donikian06
    // regions. Measured: fernandez02 relative RMSE 5.9% at 4 samples, 0.28% at 256.
    let prepared = room(64, 48, 3000);
    let reference = run(&prepared, Method::Brute, 1, 2).pixels.into_samples();
    let f = errors(&prepared, &reference, Method::Fernandez02, &[4, 256]);
    assert!(f[1].rmse < 0.05, "fernandez02 at 256 samples: {:?}", f[1]);
    assert!(f[1].rmse < 0.5 * f[0].rmse, "fernandez02: {f:?}");
    // donikian06 draws lights by learnt pdfs mixed with the light trees' importance at the
    // point. With power in that place a light close to a wall but dim was drawn rarely and
    // weighed much when it was, and one pixel decided the RMSE (19% at 256 draws, from one
    // pixel at 11 times its value); the importance sees the distance, and the tail is gone.
    // Measured, one seed: relative RMSE 86% at 1 draw, 2.2% at 256 (the 5% is its
    // target on the 20,000-light room, `cargo bench --bench regions`); median relative
    // error 37% and 0.85%, mean 50% and 1.3%.
    let d = errors(&prepared, &reference, Method::Donikian06, &[1, 256]);
    assert!(
        d[1].rmse < 0.05 && d[1].median < 0.02 && d[1].mean < 0.05,
        "donikian06 at 256 samples: {:?}",
        d[1]
    );
    assert!(d[1].median < 0.1 * d[0].median, "donikian06: {d:?}");
}

#[test]
fn fernandez02_and_donikian06_give_the_same_bits_with_one_and_two_threads() {
    let mut prepared = cornell(40, 30);
    prepared.scene.film.spp = 2;
    for method in [Method::Fernandez02, Method::Donikian06] {
        let bits = |out: RenderOutput| {
            let shadow_rays = out.counters.shadow_rays;
            let samples = out.pixels.into_samples();
            let bits: Vec<u32> = samples
                .pixels
                .iter()
                .flat_map(|p| p.2.map(f32::to_bits))
                .collect();
            (bits, shadow_rays)
        };
        let one = bits(run(&prepared, method, 8, 1));
        let two = bits(run(&prepared, method, 8, 2));
        assert_eq!(one.1, two.1, "{}: shadow rays", method.name());
        assert!(one.0 == two.0, "{}: pixels differ", method.name());
        assert!(
            one.0.iter().any(|&b| f32::from_bits(b) > 0.0),
            "{} renders light",
            method.name()
        );
    }
}
