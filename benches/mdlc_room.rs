//! Multidimensional lightcuts on the 20,000-light room of `tests/common` (issue 11's targets
//! there): at 16 and 64 eye rays per pixel, brute force on `--pixels` seeded pixels (default
//! 1,000) of the 640 x 480 frame, then on the same pixels and eye rays mdlc at thresholds from
//! 0.02 down to 0.001 (max_cut 16,000 pairs), per-eye-ray lightcuts at 0.02 and light-bvh at
//! 1, 4 and 16 descents: render seconds (median of `--runs`, default 3), shadow rays per
//! pixel, relative RMSE against brute force and the share of pixels over 2%; and mdlc's shadow
//! rays at 1 eye ray per pixel, against which the gather points' cost is measured.
//!
//!     cargo bench --bench mdlc_room -- [--pixels P] [--runs R]

#[path = "../tests/common/mod.rs"]
mod common;

use lightcuts::cuts::CutSettings;
use lightcuts::image::compare;
use lightcuts::render::{Prepared, RenderOptions, RenderOutput, Selection, render};
use lightcuts::scene::{MethodSettings, Scene};

fn main() {
    let (mut pixels, mut runs) = (1000usize, 3usize);
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().expect("a value after the flag");
        match a.as_str() {
            "--pixels" => pixels = value().parse().expect("--pixels P"),
            "--runs" => runs = value().parse::<usize>().expect("--runs R").max(1),
            _ => {}
        }
    }
    let dir = common::Dir::new();
    dir.write("room.obj", common::room_obj());
    let path = dir.write("scene.toml", common::room_scene(640, 480));
    let room = |spp: u32| {
        let mut scene = Scene::load(&path).expect("the room loads");
        scene.lights = common::room_lights(20_000, 7);
        scene.film.spp = spp;
        Prepared::new(scene, 0).expect("the room prepares")
    };
    let selection = Selection::Subset(pixels);
    let cut = |threshold: f32, max_cut: u32| CutSettings { threshold, max_cut };

    let one = render(
        &room(1),
        &RenderOptions::new(MethodSettings::Mdlc(cut(0.02, 1000)), selection),
    )
    .expect("mdlc renders");
    let one_rays = per_pixel(&one, one.counters.shadow_rays);
    println!("mdlc at 1 eye ray per pixel, threshold 0.02: {one_rays:.1} shadow rays per pixel");
    println!();
    println!(
        "| eye rays per pixel | method | render s (median of {runs}) | shadow rays per pixel | against 1 eye ray | relative RMSE | pixels over 2% | speed-up over lightcuts |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for spp in [16, 64] {
        let prepared = room(spp);
        let brute = render(
            &prepared,
            &RenderOptions::new(MethodSettings::Brute, selection),
        )
        .expect("brute force renders");
        let reference = brute.pixels.into_samples();
        let mut settings: Vec<(String, MethodSettings)> = vec![(
            "lightcuts 0.02".into(),
            MethodSettings::Lightcuts(cut(0.02, 1000)),
        )];
        for t in [0.02, 0.005, 0.002, 0.0015, 0.001] {
            settings.push((format!("mdlc {t}"), MethodSettings::Mdlc(cut(t, 16_000))));
        }
        for samples in [1, 4, 16] {
            settings.push((
                format!("light-bvh {samples}"),
                MethodSettings::LightBvh { samples },
            ));
        }
        let mut lightcuts_seconds = f64::NAN;
        for (name, method) in settings {
            let options = RenderOptions::new(method, selection);
            let mut seconds = Vec::new();
            let mut last = None;
            for _ in 0..runs {
                let out = render(&prepared, &options).expect("renders");
                seconds.push(out.seconds);
                last = Some(out);
            }
            seconds.sort_by(f64::total_cmp);
            let median = seconds[runs / 2];
            if name.starts_with("lightcuts") {
                lightcuts_seconds = median;
            }
            let out = last.expect("at least one run");
            let rays = per_pixel(&out, out.counters.shadow_rays);
            let e = compare(&reference, &out.pixels.into_samples(), 0.02).expect("same frame");
            println!(
                "| {spp} | {name} | {median:.3} | {rays:.1} | {:.2} | {:.2}% | {:.1}% | {:.2} |",
                rays / one_rays,
                100.0 * e.relative_rmse,
                100.0 * e.fraction_over_threshold,
                lightcuts_seconds / median
            );
        }
    }
}

/// `count` per rendered pixel.
fn per_pixel(out: &RenderOutput, count: u64) -> f64 {
    count as f64 / out.counters.pixels as f64
}
