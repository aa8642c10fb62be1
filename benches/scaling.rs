//! Lightcuts as the light count grows: the room of `tests/common` (four pillars) lit by N
//! omni and oriented lights of random colour and intensity, rendered at 320 x 240 with
//! lightcuts at threshold 0.02. For each N: tree build seconds, average cut size, shadow rays
//! per eye ray and render seconds (median of `RUNS` renders).
//!
//!     cargo bench --bench scaling -- 1000 10000 100000 1000000

#[path = "../tests/common/mod.rs"]
mod common;

use std::time::Instant;

use lightcuts::cuts::CutSettings;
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
        "| lights | tree build (s) | avg cut size | shadow rays per eye ray | render (s, median of {RUNS}) |"
    );
    println!("|---|---|---|---|---|");
    for n in counts {
        let mut scene = Scene::load(&path).expect("room loads");
        scene.lights = common::room_lights(n, 7);
        let start = Instant::now();
        let trees = LightTrees::build(&scene.lights, 1);
        let build = start.elapsed().as_secs_f64();
        drop(trees);
        let prepared = Prepared::new(scene, 0).expect("room prepares");
        prepared.trees();
        let options = RenderOptions {
            method: Method::Lightcuts,
            seed: 1,
            threads: 0,
            selection: Selection::Full,
            progress: false,
            cut: CutSettings::default(),
        };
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
            "| {n} | {build:.2} | {:.1} | {:.1} | {:.2} |",
            c.cut_nodes as f64 / c.shading_points.max(1) as f64,
            c.shadow_rays as f64 / c.eye_rays.max(1) as f64,
            times[RUNS / 2]
        );
    }
}
