//! Lightcuts' shadow-ray tracing, measured in one run: the default (`auto`), one ray per
//! Embree call (`--no-batch`) and packets of 4, 8 and 16, on the Cornell box and the 20,000-light
//! room of `tests/common` at 320 x 240, threshold 0.02, and on any scene files given. The
//! renders of each scene alternate between the ways `RUNS` times; the table gives medians,
//! the time inside Embree's occlusion calls (summed over threads) as a share of the render's
//! thread time, and the speed-up over `--no-batch`. (The cut before batches, which this
//! benchmark measured against until it was removed: docs/benchmarks.md, "Shadow-ray
//! batches".)
//!
//!     cargo bench --bench batches -- [SCENE.toml ...] [--width W] [--runs R]

#[path = "../tests/common/mod.rs"]
mod common;

use std::path::PathBuf;

use lightcuts::embree::Tracing;
use lightcuts::render::{Prepared, RenderOptions, RenderOutput, Selection, render};
use lightcuts::scene::{Method, Scene};

/// A way of tracing: its name and the tracing.
type Way = (&'static str, Tracing);

const WAYS: [Way; 5] = [
    ("--no-batch", Tracing::Single),
    ("auto (default)", Tracing::Auto),
    ("--packet 4", Tracing::Packet4),
    ("--packet 8", Tracing::Packet8),
    ("--packet 16", Tracing::Packet16),
];

fn main() {
    let mut paths = Vec::new();
    let (mut width, mut runs) = (320u32, 3usize);
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--width" => width = args.next().and_then(|v| v.parse().ok()).expect("--width W"),
            "--runs" => runs = args.next().and_then(|v| v.parse().ok()).expect("--runs R"),
            "--bench" => {}
            _ => paths.push(PathBuf::from(a)),
        }
    }
    let dir = common::Dir::new();
    dir.write("room.obj", common::room_obj());
    let room = dir.write("scene.toml", common::room_scene(320, 240));
    let mut scenes: Vec<(String, Scene)> = vec![
        (
            "cornell-box".into(),
            Scene::load(&common::cornell_box()).expect("the Cornell box loads"),
        ),
        ("room (20,000 lights)".into(), {
            let mut scene = Scene::load(&room).expect("the room loads");
            scene.lights = common::room_lights(20_000, 7);
            scene
        }),
    ];
    for p in &paths {
        let scene = Scene::load(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        scenes.push((p.display().to_string(), scene));
    }
    println!(
        "| scene | triangles | way | render (s, median of {runs}) | inside Embree | shadow rays per eye ray | avg cut size | speed-up over --no-batch |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for (name, mut scene) in scenes {
        let aspect = scene.film.height as f32 / scene.film.width as f32;
        scene.film.width = width;
        scene.film.height = ((width as f32 * aspect).round() as u32).max(1);
        let triangles = scene.geometry.triangles.len();
        let prepared = Prepared::new(scene, 0).expect("the scene prepares");
        prepared.trees();
        let mut times: Vec<Vec<(f64, f64)>> = vec![Vec::new(); WAYS.len()];
        let mut last: Vec<Option<RenderOutput>> = vec![None; WAYS.len()];
        for _ in 0..runs {
            for (i, &(_, tracing)) in WAYS.iter().enumerate() {
                let options = RenderOptions {
                    tracing,
                    ..RenderOptions::new(Method::Lightcuts, Selection::Full)
                };
                let out = render(&prepared, &options).expect("render");
                let share = out.shadow_ray_seconds / (out.seconds * out.threads as f64);
                times[i].push((out.seconds, share));
                last[i] = Some(out);
            }
        }
        let median = |v: &[(f64, f64)]| {
            let mut v = v.to_vec();
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
            v[v.len() / 2]
        };
        let single = median(&times[0]).0;
        for (i, (way, _)) in WAYS.iter().enumerate() {
            let (seconds, share) = median(&times[i]);
            let c = last[i].as_ref().expect("rendered").counters;
            println!(
                "| {name} | {triangles} | {way} | {seconds:.3} | {:.0}% | {:.1} | {:.1} | {:.2}x |",
                share * 100.0,
                c.shadow_rays as f64 / c.eye_rays.max(1) as f64,
                c.cut_nodes as f64 / c.cuts.max(1) as f64,
                single / seconds
            );
        }
    }
}
