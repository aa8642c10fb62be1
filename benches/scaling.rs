//! Lightcuts as the light count grows, on two scenes at 320 x 240, threshold 0.02: the Cornell
//! box with its area light as N oriented lights, and the room of `tests/common` (four
//! pillars) lit by N omni and oriented lights of random colour and intensity spread through
//! its volume. For each N: tree build seconds, average cut size, shadow rays per eye ray and
//! render seconds (median of `RUNS` renders).
//!
//!     cargo bench --bench scaling -- 1000 10000 100000 1000000

#[path = "../tests/common/mod.rs"]
mod common;

use std::time::Instant;

use lightcuts::lighttree::LightTrees;
use lightcuts::render::{Prepared, RenderOptions, Selection, render};
use lightcuts::scene::{Method, Scene};

const RUNS: usize = 3;

fn main() {
    let counts: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let counts = if counts.is_empty() {
        vec![1000, 10_000, 100_000]
    } else {
        counts
    };
    let dir = common::Dir::new();
    dir.write("room.obj", common::room_obj());
    let path = dir.write("scene.toml", common::room_scene(320, 240));
    println!(
        "| scene | lights | tree build (s) | avg cut size | shadow rays per eye ray | render (s, median of {RUNS}) |"
    );
    println!("|---|---|---|---|---|---|");
    for name in ["cornell-box", "room"] {
        for &n in &counts {
            let scene = if name == "room" {
                let mut scene = Scene::load(&path).expect("room loads");
                scene.lights = common::room_lights(n, 7);
                scene
            } else {
                let mut scene = Scene::load(&common::cornell_box()).expect("Cornell box loads");
                (
                    scene.film.width,
                    scene.film.height,
                    scene.area_light_samples,
                ) = (320, 240, n as u32);
                scene
            };
            let prepared = Prepared::new(scene, 0).expect("prepares");
            let start = Instant::now();
            let trees = LightTrees::build(&prepared.lights, 1, 1);
            let build = start.elapsed().as_secs_f64();
            prepared.set_trees(trees);
            let options = RenderOptions::new(Method::Lightcuts, Selection::Full);
            let mut times = Vec::new();
            let mut last = None;
            for _ in 0..RUNS {
                let o = render(&prepared, &options).expect("render");
                times.push(o.seconds);
                last = Some(o.counters);
            }
            times.sort_by(f64::total_cmp);
            let c = last.expect("at least one run");
            println!(
                "| {name} | {n} | {build:.2} | {:.1} | {:.1} | {:.2} |",
                c.cut_nodes as f64 / c.shading_points.max(1) as f64,
                c.shadow_rays as f64 / c.eye_rays.max(1) as f64,
                times[RUNS / 2]
            );
        }
    }
}
