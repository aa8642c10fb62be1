//! The fast tree builder against exact greedy clustering: the room of `tests/common` with
//! 20,000 omni and oriented lights, trees built both ways, lightcuts at threshold 0.02 at
//! 160 x 120. Prints build seconds, average cut size, shadow rays per eye ray and the relative
//! RMSE against brute force on 2,000 seeded pixels.
//!
//!     cargo bench --bench builders

#[path = "../tests/common/mod.rs"]
mod common;

use std::time::Instant;

use lightcuts::image::compare;
use lightcuts::lighttree::{Builder, LightTrees};
use lightcuts::render::{Prepared, RenderOptions, Selection, render};
use lightcuts::scene::{Method, Scene};

fn main() {
    let dir = common::Dir::new();
    dir.write("room.obj", common::room_obj());
    let path = dir.write("scene.toml", common::room_scene(160, 120));
    let prepare = || {
        let mut scene = Scene::load(&path).expect("room loads");
        scene.lights = common::room_lights(20_000, 7);
        Prepared::new(scene, 0).expect("room prepares")
    };
    let samples = |prepared: &Prepared, method, selection| {
        let options = RenderOptions::new(method, selection);
        let o = render(prepared, &options).expect("render");
        (o.pixels.into_samples(), o.counters)
    };
    let (reference, _) = samples(&prepare(), Method::Brute, Selection::Subset(2000));
    println!(
        "| builder | build (s) | avg cut size | shadow rays per eye ray | relative RMSE (2,000 px) |"
    );
    println!("|---|---|---|---|---|");
    for builder in [Builder::KdTree, Builder::Exhaustive] {
        let prepared = prepare();
        let start = Instant::now();
        let trees = LightTrees::build_with(&prepared.lights, 1, 1, builder);
        let seconds = start.elapsed().as_secs_f64();
        prepared.set_trees(trees);
        let (_, c) = samples(&prepared, Method::Lightcuts, Selection::Full);
        let (test, _) = samples(&prepared, Method::Lightcuts, Selection::Subset(2000));
        let error = compare(&reference, &test, 0.02)
            .expect("same frame")
            .relative_rmse;
        println!(
            "| {builder:?} | {seconds:.2} | {:.1} | {:.1} | {:.4} |",
            c.cut_nodes as f64 / c.shading_points.max(1) as f64,
            c.shadow_rays as f64 / c.eye_rays.max(1) as f64,
            error
        );
    }
}
