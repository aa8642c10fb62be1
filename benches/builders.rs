//! The tree builders against each other (issue 10): for each scene, Embree's BVH build time
//! and, for each builder, the light trees' build time, then lightcuts at threshold 0.02 on
//! seeded pixels of the 640 x 480 frame: average cut, the share of shading points whose cut
//! stopped at `max_cut`, shadow rays per eye ray, and the relative RMSE against brute force on
//! the same pixels.
//!
//!     cargo bench --bench builders -- [SCENE...] [--pixels N] [--greedy] [--radius R,R,...]
//!
//! Scenes: `room` (the 20,000-light room of tests/common), `kitchen` and `grand-central`
//! (`lightcuts generate`, written to a temporary folder), `cornell-1m` (the Cornell box with
//! 1,000,000 area-light samples), `random-1m` (1,000,000 oriented lights of random normals
//! through the room); all five by default. `--pixels` (default 1,000; a quarter of it for the
//! 1M-light scenes, whose brute force costs a million shadow rays per pixel). The locally-ordered
//! builder runs at each radius (default 8,16,32); `--greedy` adds exact greedy clustering
//! (superlinear: minutes on the kitchen).

#[path = "../tests/common/mod.rs"]
mod common;

use std::path::PathBuf;
use std::time::Instant;

use glam::Vec3;
use lightcuts::image::{PixelSamples, compare};
use lightcuts::lights::{LightSet, OrientedLight};
use lightcuts::lighttree::{Builder, LightTrees, RADIUS};
use lightcuts::render::{Prepared, RenderOptions, Selection, render};
use lightcuts::sampling::{Rng, Stream};
use lightcuts::scene::{Method, Scene};

const SCENES: [&str; 5] = [
    "room",
    "kitchen",
    "grand-central",
    "cornell-1m",
    "random-1m",
];

struct Args {
    scenes: Vec<String>,
    pixels: usize,
    greedy: bool,
    radii: Vec<usize>,
}

fn args() -> Args {
    let mut args = Args {
        scenes: Vec::new(),
        pixels: 1000,
        greedy: false,
        radii: vec![8, RADIUS, 32],
    };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--bench" => {}
            "--pixels" => args.pixels = it.next().and_then(|v| v.parse().ok()).expect("--pixels N"),
            "--greedy" => args.greedy = true,
            "--radius" => {
                args.radii = it
                    .next()
                    .expect("--radius R,R")
                    .split(',')
                    .map(|r| r.parse().expect("--radius: whole numbers"))
                    .collect()
            }
            s if SCENES.contains(&s) => args.scenes.push(s.into()),
            s => panic!("unknown argument {s}: scenes are {SCENES:?}"),
        }
    }
    if args.scenes.is_empty() {
        args.scenes = SCENES.iter().map(|s| s.to_string()).collect();
    }
    args
}

/// A scene made ready, and how many of its pixels to measure.
fn prepare(name: &str, dir: &common::Dir, pixels: usize) -> (Prepared, usize) {
    let load = |path: PathBuf| {
        let mut scene = Scene::load(&path).expect("scene loads");
        (scene.film.width, scene.film.height, scene.film.spp) = (640, 480, 1);
        scene
    };
    let (scene, pixels) = match name {
        "room" | "random-1m" => {
            dir.write("room.obj", common::room_obj());
            let mut scene = load(dir.write("scene.toml", common::room_scene(640, 480)));
            if name == "room" {
                scene.lights = common::room_lights(20_000, 7);
                (scene, pixels)
            } else {
                scene.lights = random_normals(1_000_000);
                (scene, pixels / 4)
            }
        }
        "kitchen" | "grand-central" => {
            let sub = dir.path(name);
            lightcuts::generate::generate(name, &sub, 1.0).expect("scene generates");
            (load(sub.join("scene.toml")), pixels)
        }
        "cornell-1m" => {
            let mut scene = load(common::cornell_box());
            scene.area_light_samples = 1_000_000;
            (scene, pixels / 4)
        }
        _ => unreachable!("checked in args()"),
    };
    (
        Prepared::new(scene, 0).expect("scene prepares"),
        pixels.max(1),
    )
}

/// `n` oriented lights of random position (through the room's volume), normal (uniform over
/// the sphere) and colour.
fn random_normals(n: usize) -> LightSet {
    let mut rng = Rng::new(5, Stream::Camera, &[0x4e]);
    let mut f = || rng.next_f32();
    LightSet {
        oriented: (0..n)
            .map(|_| {
                let position =
                    Vec3::new(20.0 + 960.0 * f(), 30.0 + 540.0 * f(), 20.0 + 960.0 * f());
                let z = 2.0 * f() - 1.0;
                let phi = std::f32::consts::TAU * f();
                let r = (1.0 - z * z).max(0.0).sqrt();
                OrientedLight {
                    position,
                    normal: Vec3::new(r * phi.cos(), r * phi.sin(), z),
                    intensity: Vec3::new(0.2 + f(), 0.2 + f(), 0.2 + f()) * (6e6 / n as f32),
                    clamp_distance_squared: 0.0,
                }
            })
            .collect(),
        ..LightSet::default()
    }
}

fn samples(prepared: &Prepared, method: Method, pixels: usize) -> (PixelSamples, f64, [f64; 3]) {
    let o = render(
        prepared,
        &RenderOptions::new(method, Selection::Subset(pixels)),
    )
    .expect("render");
    let c = o.counters;
    let points = c.shading_points.max(1) as f64;
    (
        o.pixels.into_samples(),
        o.seconds,
        [
            c.cut_nodes as f64 / points,
            c.at_max_cut as f64 / points,
            c.shadow_rays as f64 / c.eye_rays.max(1) as f64,
        ],
    )
}

fn main() {
    let args = args();
    let dir = common::Dir::new();
    println!(
        "| scene | lights | builder | BVH build (s) | tree build (s) | tree / BVH | avg cut | at max_cut | shadow rays per eye ray | relative RMSE |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for name in &args.scenes {
        let (prepared, pixels) = prepare(name, &dir, args.pixels);
        let bvh = prepared.bvh_seconds;
        let start = Instant::now();
        let (reference, _, _) = samples(&prepared, Method::Brute, pixels);
        eprintln!(
            "{name}: brute force on {pixels} pixels in {:.1} s",
            start.elapsed().as_secs_f64()
        );
        let mut builders: Vec<Builder> = args
            .radii
            .iter()
            .map(|&r| Builder::LocallyOrderedRadius(r))
            .collect();
        if args.greedy {
            builders.push(Builder::Greedy);
        }
        for builder in builders {
            let start = Instant::now();
            let trees = LightTrees::build_with(&prepared.lights, prepared.scene.seed, 1, builder);
            let seconds = start.elapsed().as_secs_f64();
            // A fresh copy of the prepared scene per builder: its trees are set once.
            let (run, _) = prepare(name, &dir, args.pixels);
            run.set_trees(trees);
            let (test, _, [cut, at_max, rays]) = samples(&run, Method::Lightcuts, pixels);
            let error = compare(&reference, &test, 0.02)
                .expect("same frame")
                .relative_rmse;
            let label = match builder {
                Builder::LocallyOrderedRadius(r) => format!("locally ordered, radius {r}"),
                b => format!("{b:?}"),
            };
            println!(
                "| {name} | {} | {label} | {bvh:.3} | {seconds:.3} | {:.2} | {cut:.1} | {:.1}% | {rays:.1} | {:.2}% |",
                prepared.lights.len(),
                seconds / bvh,
                100.0 * at_max,
                100.0 * error
            );
        }
    }
}
