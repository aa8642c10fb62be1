//! Lightcuts against brute force at 640 x 480 on the two scenes of the lightcuts tests: the
//! Cornell box (4,608 area-light samples) and the room with 20,000 omni and oriented lights.
//! Brute force runs on `PIXELS` seeded pixels only (its full-frame time is that time scaled by
//! the pixel count, and stated as such); lightcuts on the full frame (median of RUNS), then
//! on the same pixels for the error figures (RUNS 0: timed on those pixels too, and scaled).
//! SPP eye rays per pixel (default 1), each with its own representative set, for both.
//!
//!     cargo bench --bench accuracy -- [SPP [RUNS]]

#[path = "../tests/common/mod.rs"]
mod common;

use lightcuts::image::compare;
use lightcuts::render::{Prepared, RenderOptions, Selection, render};
use lightcuts::scene::{Method, Scene};

const PIXELS: usize = 4000;

fn main() {
    // Criterion-style arguments (`--bench`) are not ours.
    let args: Vec<u32> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .map(|a| a.parse().expect("SPP and RUNS are integers"))
        .collect();
    let spp = args.first().copied().unwrap_or(1).max(1);
    let runs = args.get(1).copied().unwrap_or(3) as usize;
    let dir = common::Dir::new();
    dir.write("room.obj", common::room_obj());
    let room = dir.write("scene.toml", common::room_scene(640, 480));
    println!(
        "| scene | lights | eye rays per pixel | brute s/px x 307,200 (scaled) | lightcuts s ({}) | speed-up | shadow rays per eye ray (brute, lightcuts) | avg cut | relative RMSE | pixels over 2% |",
        if runs == 0 {
            "* scaled likewise".to_string()
        } else {
            format!("median of {runs}")
        }
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for name in ["cornell-box", "room-20k"] {
        let mut scene = if name == "cornell-box" {
            Scene::load(&common::cornell_box()).expect("loads")
        } else {
            Scene::load(&room).expect("loads")
        };
        if name == "room-20k" {
            scene.lights = common::room_lights(20_000, 7);
        }
        (scene.film.width, scene.film.height, scene.film.spp) = (640, 480, spp);
        let prepared = Prepared::new(scene, 0).expect("prepares");
        prepared.trees();
        let run = |method, selection| {
            let options = RenderOptions::new(method, selection);
            render(&prepared, &options).expect("render")
        };
        let brute = run(Method::Brute, Selection::Subset(PIXELS));
        let brute_full = brute.seconds * (640.0 * 480.0) / PIXELS as f64;
        let brute_rays = brute.counters.shadow_rays as f64 / brute.counters.eye_rays as f64;
        let reference = brute.pixels.into_samples();
        let test = run(Method::Lightcuts, Selection::Subset(PIXELS));
        // RUNS 0: lightcuts, too, is timed on the pixels only and scaled (marked *).
        let (seconds, c, scaled) = if runs == 0 {
            (
                test.seconds * (640.0 * 480.0) / PIXELS as f64,
                test.counters,
                "*",
            )
        } else {
            let mut times = Vec::new();
            let mut counters = None;
            for _ in 0..runs {
                let o = run(Method::Lightcuts, Selection::Full);
                times.push(o.seconds);
                counters = Some(o.counters);
            }
            times.sort_by(f64::total_cmp);
            (times[runs / 2], counters.expect("one run"), "")
        };
        let test = test.pixels.into_samples();
        let e = compare(&reference, &test, 0.02).expect("same frame");
        println!(
            "| {name} | {} | {spp} | {brute_full:.1} | {seconds:.2}{scaled} | {:.1} | {brute_rays:.1}, {:.1} | {:.1} | {:.2}% | {:.2}% |",
            prepared.lights.len(),
            brute_full / seconds,
            c.shadow_rays as f64 / c.eye_rays as f64,
            c.cut_nodes as f64 / c.shading_points.max(1) as f64,
            100.0 * e.relative_rmse,
            100.0 * e.fraction_over_threshold
        );
    }
}
