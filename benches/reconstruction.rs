//! Reconstruction cuts against Lightcuts (issue 16): shadow rays per eye ray, render time and
//! relative RMSE against brute force with the same eye rays, at 4 eye rays per pixel.
//!
//! Scenes: the Cornell box (`scenes/cornell-box`, 4,608 area-light samples), the
//! 20,000-light room of `tests/common`, and the tableau (`lightcuts generate tableau`,
//! written to a temporary folder; 3,000 environment lights and 10,000 VPLs at scale 1).
//! Per scene: brute force on `--pixels` seeded pixels (default 1,000) as the reference, then
//! Lightcuts and reconstruction at each of `--spacings` (default 2,4,8) on the full frame
//! at `--width` (default 640; the scenes' aspect), threshold 0.02, max_cut 1,000. The
//! render seconds of Lightcuts and reconstruction come from the same run, one after the
//! other; shadow rays are counted, the same on any machine.
//!
//!     cargo bench --bench reconstruction -- [--width W] [--pixels P] [--spacings 2,4,8] [--scenes cornell,room,tableau]

#[path = "../tests/common/mod.rs"]
mod common;

use std::path::Path;

use lightcuts::cuts::CutSettings;
use lightcuts::image::{PixelSamples, compare};
use lightcuts::render::{Prepared, RenderOptions, RenderOutput, Selection, render};
use lightcuts::scene::{MethodSettings, Scene};

const SPP: u32 = 4;

fn main() {
    let (mut width, mut pixels) = (640u32, 1000usize);
    let mut spacings = vec![2u32, 4, 8];
    let mut scenes = vec!["cornell".to_string(), "room".into(), "tableau".into()];
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().expect("a value after the flag");
        match a.as_str() {
            "--width" => width = value().parse().expect("--width W"),
            "--pixels" => pixels = value().parse().expect("--pixels P"),
            "--spacings" => {
                spacings = value()
                    .split(',')
                    .map(|s| s.parse().expect("--spacings 2,4,8"))
                    .collect()
            }
            "--scenes" => scenes = value().split(',').map(String::from).collect(),
            _ => {}
        }
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = common::Dir::new();
    let cut = CutSettings {
        threshold: 0.02,
        max_cut: 1000,
    };
    println!(
        "{width} wide, {SPP} eye rays per pixel, threshold 0.02, errors on {pixels} seeded pixels"
    );
    println!();
    println!(
        "| scene | lights | method | render s | shadow rays per eye ray | ratio to lightcuts | image samples | interpolated | avg cut | relative RMSE | ratio to lightcuts |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for name in &scenes {
        let scene = match name.as_str() {
            "cornell" => Scene::load(&root.join("scenes/cornell-box/scene.toml"))
                .expect("the Cornell box loads"),
            "room" => {
                dir.write("room.obj", common::room_obj());
                let path = dir.write("scene.toml", common::room_scene(640, 480));
                let mut scene = Scene::load(&path).expect("the room loads");
                scene.lights = common::room_lights(20_000, 7);
                scene
            }
            "tableau" => {
                let sub = dir.path("tableau");
                lightcuts::generate::generate("tableau", &sub, 1.0).expect("tableau generates");
                Scene::load(&sub.join("scene.toml")).expect("the tableau loads")
            }
            other => panic!("unknown scene {other}: cornell, room or tableau"),
        };
        let prepared = Prepared::new(common::resized(scene, width, SPP), 0).expect("prepares");
        prepared.trees();
        let reference = render(
            &prepared,
            &RenderOptions::new(MethodSettings::Brute, Selection::Subset(pixels)),
        )
        .expect("brute force renders")
        .pixels
        .into_samples();
        let mut settings = vec![("lightcuts".to_string(), MethodSettings::Lightcuts(cut))];
        for &spacing in &spacings {
            settings.push((
                format!("reconstruction, spacing {spacing}"),
                MethodSettings::Reconstruction { cut, spacing },
            ));
        }
        let mut base = None;
        for (label, method) in settings {
            let out =
                render(&prepared, &RenderOptions::new(method, Selection::Full)).expect("renders");
            let row = Row::new(&out, &reference);
            let (rays0, error0) = *base.get_or_insert((row.rays, row.error));
            println!(
                "| {name} | {} | {label} | {:.2} | {:.1} | {:.2} | {} | {:.1}% | {:.1} | {:.2}% | {:.2} |",
                prepared.lights.len(),
                out.seconds,
                row.rays,
                row.rays / rays0,
                out.counters.image_samples,
                100.0 * out.counters.interpolated as f64
                    / out.counters.shading_points.max(1) as f64,
                out.counters.cut_nodes as f64 / out.counters.cuts.max(1) as f64,
                100.0 * row.error,
                row.error / error0
            );
        }
    }
}

/// Shadow rays per eye ray and relative RMSE of one render.
struct Row {
    rays: f64,
    error: f64,
}

impl Row {
    fn new(out: &RenderOutput, reference: &PixelSamples) -> Row {
        let c = out.counters;
        Row {
            rays: c.shadow_rays as f64 / c.eye_rays.max(1) as f64,
            error: compare(reference, &out.pixels.clone().into_samples(), 0.02)
                .expect("the frame covers the reference")
                .relative_rmse,
        }
    }
}
