//! The tree builders against each other (issue 10): for each scene, Embree's BVH build time (as
//! the render builds it, and of its triangles as triangles, which the build targets name)
//! and, for each builder, the light trees' build time, then lightcuts at threshold 0.02 on
//! seeded pixels of the 640 x 480 frame: average cut, the share of shading points whose cut
//! stopped at `max_cut`, shadow rays per eye ray, and the relative RMSE against brute force on
//! the same pixels.
//!
//!     cargo bench --bench builders -- [SCENE...] [--pixels N] [--greedy] [--radius R,R,...]
//!         [--composition] [--anatomy] [--cache DIR] [--seeds K]
//!
//! Scenes: `room` (the 20,000-light room of tests/common), `kitchen` and `grand-central`
//! (`lightcuts generate`, written to a temporary folder), `cornell-1m` (the Cornell box with
//! 1,000,000 area-light samples), `random-1m` (1,000,000 oriented lights of random normals
//! through the room); all five by default. `--pixels` (default 1,000; a quarter of it for the
//! 1M-light scenes, whose brute force costs a million shadow rays per pixel). The locally-ordered
//! builder runs at each radius (default 8,16,32); `--greedy` adds exact greedy clustering
//! (superlinear: minutes on the kitchen). `--composition` prints, for the default builder, what
//! the cuts of the shading points that stop at `max_cut` spend their shadow rays on, by light
//! source, against the other shading points, and how many of those rays are blocked.
//! `--anatomy` splits the default builder's error at the pixels' centres by tree and by what
//! an estimate gets wrong, M * G or visibility (see [`anatomy`]), for each tree seed.
//! `--cache DIR` keeps brute force's pixels there (`SCENE-PIXELS.sparse`) and reads them back
//! on later runs: the reference does not depend on the builder. `--seeds K` (default 1)
//! renders with K independent sets of representatives (tree seeds 1 to K; the clustering does
//! not depend on the seed) and gives the RMSE's mean and range: one set's RMSE varies by tens
//! of percent from seed to seed where a few pixels dominate it.

#[path = "../tests/common/mod.rs"]
mod common;

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use glam::{Vec2, Vec3};
use lightcuts::color::luminance;
use lightcuts::cuts::{
    CutObserver, CutSettings, Fate, Known, Made, PackedTrees, select_cut, select_cut_observed,
};
use lightcuts::embree::{self, Tracing};
use lightcuts::image::{PixelSamples, compare, read_sparse, write_sparse};
use lightcuts::lights::{LightKind, LightSet, OrientedLight, Source};
use lightcuts::lighttree::{Builder, LightTrees, RADIUS};
use lightcuts::render::{Prepared, RenderOptions, Selection, ShadingPoint, render};
use lightcuts::sampling::{Rng, Stream};
use lightcuts::scene::{Method, Scene};
use rayon::prelude::*;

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
    composition: bool,
    anatomy: bool,
    cache: Option<PathBuf>,
    seeds: u64,
}

fn args() -> Args {
    let mut args = Args {
        scenes: Vec::new(),
        pixels: 1000,
        greedy: false,
        radii: vec![8, RADIUS, 32],
        composition: false,
        anatomy: false,
        cache: None,
        seeds: 1,
    };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--bench" => {}
            "--pixels" => args.pixels = it.next().and_then(|v| v.parse().ok()).expect("--pixels N"),
            "--greedy" => args.greedy = true,
            "--composition" => args.composition = true,
            "--anatomy" => args.anatomy = true,
            "--seeds" => args.seeds = it.next().and_then(|v| v.parse().ok()).expect("--seeds K"),
            "--cache" => args.cache = Some(it.next().expect("--cache DIR").into()),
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
            // Written once: every builder and seed prepares its own copy from the same files.
            let sub = dir.path(name);
            if !sub.join("scene.toml").exists() {
                lightcuts::generate::generate(name, &sub, 1.0).expect("scene generates");
            }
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

/// The sources a shadow ray's light can come from, in report order.
const SOURCES: [&str; 6] = ["area", "sun", "sky", "environment", "scene light", "VPL"];

fn source_index(prepared: &Prepared, kind: LightKind, light: u32) -> usize {
    match prepared.origins.source(kind, light as usize) {
        Some(Source::Area) => 0,
        Some(Source::Sun) => 1,
        Some(Source::Sky) => 2,
        Some(Source::Environment) => 3,
        Some(Source::Light) => 4,
        None => 5,
    }
}

/// Shadow rays per shading point by source, and the share of them blocked, for the cuts that
/// stop at `max_cut` and for the others, at the pixels' centres.
fn composition(name: &str, prepared: &Prepared, pixels: usize) {
    let film = prepared.scene.film;
    let camera = prepared.scene.camera();
    let packed = PackedTrees::new(prepared.trees());
    let settings = CutSettings::default();
    // [at max_cut?][source] = (rays, blocked); and shading points per class.
    let mut rays = [[(0u64, 0u64); 6]; 2];
    let mut points = [0u64; 2];
    let chosen = Selection::Subset(pixels)
        .pixels(film.width, film.height, 1)
        .expect("pixels fit");
    for (x, y) in chosen {
        let ray = camera.ray(Vec2::new(x as f32 + 0.5, y as f32 + 0.5));
        let Some(hit) = prepared.rays.intersect(&ray) else {
            continue;
        };
        let sp = ShadingPoint::new(&prepared.scene, &ray, &hit);
        let (mut sources, mut blocked_all) = (Vec::new(), Vec::new());
        let (_, cut) = select_cut(
            &packed,
            &sp.point_receiver(),
            settings,
            0,
            |kind, light| {
                let t = sp.cut_term(&prepared.lights, kind, light, None)?;
                if t.2.is_some() {
                    sources.push(source_index(prepared, kind, light));
                }
                Some(t)
            },
            |batch, blocked| {
                prepared.rays.occluded_by(Tracing::Single, batch, blocked);
                blocked_all.extend_from_slice(blocked);
            },
        );
        let traced = sources.into_iter().zip(blocked_all);
        let class = cut.at_max_cut as usize;
        points[class] += 1;
        for (source, blocked) in traced {
            rays[class][source].0 += 1;
            rays[class][source].1 += blocked as u64;
        }
    }
    println!("\n{name}: shadow rays per shading point by source (share blocked)\n");
    println!("| shading points | count | {} |", SOURCES.join(" | "));
    println!("|---|---|{}", "---|".repeat(SOURCES.len()));
    for (class, label) in [(1, "at max_cut"), (0, "below max_cut")] {
        let n = points[class].max(1) as f64;
        let cells: Vec<String> = rays[class]
            .iter()
            .map(|&(r, b)| {
                format!(
                    "{:.1} ({:.0}%)",
                    r as f64 / n,
                    100.0 * b as f64 / r.max(1) as f64
                )
            })
            .collect();
        println!("| {label} | {} | {} |", points[class], cells.join(" | "));
    }
}

/// The estimators [`anatomy`] sets against the exact sums, in report order.
const ESTIMATORS: [&str; 3] = [
    "the cut's",
    "M * G exact",
    "M * G exact, lights through no portal left out",
];

/// One shading point's final cut under each estimator: per tree (in [`LightKind`] order) the
/// exact sum over its clusters' lights, each estimator's sum, and the light terms the exact
/// M * G costs beyond the cut's.
struct PointAnatomy {
    at: (u32, u32),
    exact: [Vec3; 3],
    estimates: [[Vec3; 3]; ESTIMATORS.len()],
    extra_terms: u64,
}

/// What the cut's clusters at one shading point `sp` give under each estimator.
fn point_anatomy(
    prepared: &Prepared,
    packed: &PackedTrees,
    sp: &ShadingPoint,
    at: (u32, u32),
) -> PointAnatomy {
    let lights = &prepared.lights;
    let mut made = Recorder(Vec::new());
    select_cut_observed(
        packed,
        &sp.point_receiver(),
        CutSettings::default(),
        0,
        |kind, light| sp.cut_term(lights, kind, light, None),
        |batch, blocked| prepared.rays.occluded_by(Tracing::Single, batch, blocked),
        &mut made,
    );
    let mut a = PointAnatomy {
        at,
        exact: [Vec3::ZERO; 3],
        estimates: [[Vec3::ZERO; 3]; ESTIMATORS.len()],
        extra_terms: 0,
    };
    for (slot, m) in made.0.iter().enumerate() {
        // Refined clusters are not in the cut; a cluster outside the portals has no light
        // that can reach the point.
        if matches!(m.fate, Fate::Refined | Fate::Outside) {
            continue;
        }
        let tree = packed.tree(m.tree as usize).tree;
        let t = m.tree as usize;
        // Each light of the cluster: its unshadowed contribution, whether its ray passes
        // through a portal (it has one), and whether it is visible.
        let mut stack = vec![m.node];
        let mut terms = Vec::new();
        let mut rays = Vec::new();
        while let Some(n) = stack.pop() {
            if let Some(children) = tree.nodes[n as usize].children {
                stack.extend(children);
            } else if let Some((mg, _, ray)) = sp.cut_term(lights, tree.kind, n, None) {
                terms.push((mg * tree.nodes[n as usize].intensity, ray.is_some()));
                rays.extend(ray);
            }
        }
        let mut blocked = vec![false; rays.len()];
        prepared
            .rays
            .occluded_by(Tracing::Single, &rays, &mut blocked);
        let mut blocked = blocked.into_iter();
        let members: Vec<Member> = terms
            .into_iter()
            .map(|(contribution, through)| Member {
                contribution,
                through,
                visible: through && !blocked.next().unwrap_or(true),
            })
            .collect();
        a.exact[t] += members
            .iter()
            .filter(|l| l.visible)
            .map(|l| l.contribution)
            .sum::<Vec3>();
        // The cut's estimate: the representative's M * G times the cluster's intensity, if
        // the representative is visible.
        if m.fate == Fate::Visible {
            let rep = tree.representative(m.node, 0);
            let (mg, _, _) = sp
                .cut_term(lights, tree.kind, rep, None)
                .expect("a visible representative has a term");
            a.estimates[0][t] += mg * tree.nodes[m.node as usize].intensity;
        }
        if tree.nodes[m.node as usize].children.is_some() {
            a.extra_terms += members.len() as u64;
        }
        // The exact unshadowed sum times the visibility of one light drawn in proportion to
        // the luminance of its unshadowed contribution: in luminance, the expected value is
        // the exact sum of the visible contributions, whatever M * G does over the cluster.
        let seed = prepared.scene.seed;
        for (e, through_only) in [(1, false), (2, true)] {
            let pool: Vec<&Member> = members
                .iter()
                .filter(|l| l.through || !through_only)
                .collect();
            let total: Vec3 = pool.iter().map(|l| l.contribution).sum();
            let weight = luminance(total);
            if weight <= 0.0 {
                continue;
            }
            let key = [at.0 as u64, at.1 as u64, slot as u64, e as u64];
            let mut u = Rng::new(seed, Stream::LightTree, &key).next_f32() * weight;
            let drawn = pool
                .iter()
                .find(|l| {
                    u -= luminance(l.contribution);
                    u < 0.0
                })
                .unwrap_or(pool.last().expect("a positive weight has lights"));
            if drawn.visible {
                a.estimates[e][t] += total;
            }
        }
    }
    a
}

/// A light of a cluster in the cut, as [`point_anatomy`] sees it.
struct Member {
    /// Its unshadowed contribution: M * G times its intensity.
    contribution: Vec3,
    /// Whether its shadow ray passes through a portal (always, in a scene without portals).
    through: bool,
    /// Whether it is seen.
    visible: bool,
}

/// Keeps what became of every cluster a cut made.
struct Recorder(Vec<Made>);

impl CutObserver for Recorder {
    fn known(&mut self, _: u32, _: Option<u32>, _: usize, _: u32) -> Known {
        Known::Unknown
    }
    const RECORDS: bool = true;
    fn finished(&mut self, made: &mut dyn Iterator<Item = Made>) {
        self.0.extend(made);
    }
}

/// Where the cut's error at the pixels' centres comes from (issue 10: grand-central's error
/// target). Each cluster of the final cut is set against the exact sum over its lights
/// (every light's shadow ray traced; what brute force gives at that point) under three
/// estimators: the cut's own (the representative's M * G and visibility times the cluster's
/// intensity); M * G exact (the sum of the lights' unshadowed contributions, times the
/// visibility of one light drawn in proportion to its unshadowed contribution: unbiased,
/// its error visibility's alone); and that with the lights whose shadow ray passes through
/// no portal left out of the sum and the draw (they are known blocked). The relative RMSE of
/// each, with every tree's error and with one tree's alone (the others exact).
fn anatomy(name: &str, seed: u64, prepared: &Prepared, pixels: usize) {
    let film = prepared.scene.film;
    let camera = prepared.scene.camera();
    let packed = PackedTrees::new(prepared.trees());
    let mut chosen = Selection::Subset(pixels)
        .pixels(film.width, film.height, 1)
        .expect("pixels fit");
    chosen.sort_by_key(|&(x, y)| (y, x));
    let points: Vec<PointAnatomy> = chosen
        .par_iter()
        .filter_map(|&(x, y)| {
            let ray = camera.ray(Vec2::new(x as f32 + 0.5, y as f32 + 0.5));
            let hit = prepared.rays.intersect(&ray)?;
            let sp = ShadingPoint::new(&prepared.scene, &ray, &hit);
            Some(point_anatomy(prepared, &packed, &sp, (x, y)))
        })
        .collect();
    let image = |f: &dyn Fn(&PointAnatomy) -> Vec3| PixelSamples {
        frame_width: film.width as usize,
        frame_height: film.height as usize,
        pixels: points
            .iter()
            .map(|p| (p.at.0, p.at.1, f(p).to_array()))
            .collect(),
    };
    let exact = image(&|p| p.exact.iter().sum());
    let rmse = |test: PixelSamples| {
        100.0
            * compare(&exact, &test, 0.02)
                .expect("same frame")
                .relative_rmse
    };
    let n = points.len().max(1) as f64;
    if seed == 1 {
        println!(
            "\n{name}: the cut's relative RMSE at {} pixels' centres against the exact sums, by estimator and by tree whose error counts\n",
            points.len()
        );
        println!(
            "| tree seed | estimator | all trees | omni only | oriented only | directional only | light terms per shading point beyond the cut's |"
        );
        println!("|---|---|---|---|---|---|---|");
    }
    for (e, label) in ESTIMATORS.iter().enumerate() {
        let all = rmse(image(&|p| p.estimates[e].iter().sum()));
        let one: Vec<String> = (0..3)
            .map(|t| {
                let only =
                    image(&|p| p.exact.iter().sum::<Vec3>() - p.exact[t] + p.estimates[e][t]);
                format!("{:.2}%", rmse(only))
            })
            .collect();
        let terms = if e == 0 {
            0.0
        } else {
            points.iter().map(|p| p.extra_terms).sum::<u64>() as f64 / n
        };
        println!(
            "| {seed} | {label} | {all:.2}% | {} | {terms:.0} |",
            one.join(" | ")
        );
    }
}

fn main() {
    let args = args();
    let dir = common::Dir::new();
    println!(
        "| scene | lights | builder | BVH build (s) | BVH of the triangles as triangles (s) | tree build (s) | tree / BVH | avg cut | at max_cut | shadow rays per eye ray | relative RMSE |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for name in &args.scenes {
        let (prepared, pixels) = prepare(name, &dir, args.pixels);
        if args.composition {
            composition(name, &prepared, pixels);
            continue;
        }
        if args.anatomy {
            for seed in 1..=args.seeds.max(1) {
                let (run, _) = prepare(name, &dir, args.pixels);
                run.set_trees(LightTrees::build_with(
                    &run.lights,
                    seed,
                    1,
                    Builder::default(),
                ));
                anatomy(name, seed, &run, pixels);
            }
            continue;
        }
        let bvh = prepared.bvh_seconds;
        // The BVH of the scene's triangles as triangles, which the build targets were set
        // against (the render gives Embree pairs of them as quads).
        let bvh_triangles = {
            let start = Instant::now();
            let device = Arc::new(embree::Device::new(0).expect("an Embree device"));
            let g = &prepared.scene.geometry;
            let scene = embree::Scene::unpaired(device, &g.positions, &g.triangles, &g.motion)
                .expect("the triangles' BVH");
            let seconds = start.elapsed().as_secs_f64();
            drop(scene);
            seconds
        };
        let cached = args
            .cache
            .as_ref()
            .map(|dir| dir.join(format!("{name}-{pixels}.sparse")));
        let reference = match cached.as_deref().map(read_sparse) {
            Some(Ok(reference)) => reference,
            _ => {
                let start = Instant::now();
                let (reference, _, _) = samples(&prepared, Method::Brute, pixels);
                eprintln!(
                    "{name}: brute force on {pixels} pixels in {:.1} s",
                    start.elapsed().as_secs_f64()
                );
                if let Some(path) = &cached {
                    write_sparse(path, &reference).expect("write the cached reference");
                }
                reference
            }
        };
        let mut builders: Vec<Builder> = args
            .radii
            .iter()
            .map(|&r| Builder::LocallyOrdered(r))
            .collect();
        if args.greedy {
            builders.push(Builder::Greedy);
        }
        for builder in builders {
            let mut errors = Vec::new();
            let mut first = None;
            for seed in 1..=args.seeds.max(1) {
                let start = Instant::now();
                let trees = LightTrees::build_with(&prepared.lights, seed, 1, builder);
                let seconds = start.elapsed().as_secs_f64();
                // A fresh copy of the prepared scene per tree: its trees are set once.
                let (run, _) = prepare(name, &dir, args.pixels);
                run.set_trees(trees);
                let (test, _, figures) = samples(&run, Method::Lightcuts, pixels);
                let error = compare(&reference, &test, 0.02)
                    .expect("same frame")
                    .relative_rmse;
                errors.push(100.0 * error);
                first.get_or_insert((seconds, figures));
            }
            let (seconds, [cut, at_max, rays]) = first.expect("at least one seed");
            let label = match builder {
                Builder::LocallyOrdered(r) => format!("locally ordered, radius {r}"),
                b => format!("{b:?}"),
            };
            let mean = errors.iter().sum::<f64>() / errors.len() as f64;
            let error = if errors.len() > 1 {
                let (lo, hi) = errors
                    .iter()
                    .fold((f64::INFINITY, 0.0f64), |(l, h), &e| (l.min(e), h.max(e)));
                format!("{mean:.2}% ({lo:.2} to {hi:.2}, {} seeds)", errors.len())
            } else {
                format!("{mean:.2}%")
            };
            println!(
                "| {name} | {} | {label} | {bvh:.3} | {bvh_triangles:.3} | {seconds:.3} | {:.2} | {cut:.1} | {:.1}% | {rays:.1} | {error} |",
                prepared.lights.len(),
                seconds / bvh,
                100.0 * at_max,
            );
        }
    }
}
