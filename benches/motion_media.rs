//! Motion blur and participating media in multidimensional lightcuts (issue 12): what time
//! samples and scattering points cost in shadow rays, and mdlc's error against brute force
//! with the same gather points.
//!
//! - Time samples: mdlc at 1 and at `--spp` (default 256) gather points per pixel on the
//!   motion-blur scene (`scenes/motion-blur`), on the same with its rolling balls glowing
//!   (moving emitters), and on the 20,000-light room of `tests/common` with two boxes
//!   sliding across it, shadow rays per pixel and their ratio.
//! - Fog: the fog scene (`scenes/fog`) with its 32 scattering points per eye ray against the
//!   same scene and eye rays without the medium, mdlc's shadow rays per pixel and their ratio,
//!   for both placements of the scattering points.
//! - Error: mdlc against brute force on `--pixels` seeded pixels (default 100) at `--error-spp`
//!   eye rays per pixel (default 64 for the motion scenes, the scene's 4 for the fog), relative
//!   RMSE and the share of pixels over 2%, at threshold 0.02 and at `--threshold` (default
//!   0.005).
//!
//! Shadow rays are counted, not timed: the same on any machine. Render seconds are given for
//! orientation (one run each).
//!
//!     cargo bench --bench motion_media -- [--width W] [--spp N] [--pixels P] [--error-spp N] [--threshold T]

#[path = "../tests/common/mod.rs"]
mod common;

use std::path::Path;

use glam::Vec3;
use lightcuts::cuts::CutSettings;
use lightcuts::image::compare;
use lightcuts::render::{Prepared, RenderOptions, RenderOutput, Selection, render};
use lightcuts::scene::{Method, MethodSettings, Placement, Scene};

/// Two 120-unit boxes in the room, sliding 300 units over the shutter.
const SLIDERS: &str = "\
v 180 0 480\nv 300 0 480\nv 300 120 480\nv 180 120 480\nv 180 0 600\nv 300 0 600\nv 300 120 600\nv 180 120 600\n\
f 1 2 3 4\nf 5 8 7 6\nf 1 5 6 2\nf 4 3 7 8\nf 1 4 8 5\nf 2 6 7 3\n\
v 600 0 150\nv 720 0 150\nv 720 120 150\nv 600 120 150\nv 600 0 270\nv 720 0 270\nv 720 120 270\nv 600 120 270\n\
f 9 10 11 12\nf 13 16 15 14\nf 9 13 14 10\nf 12 11 15 16\nf 9 12 16 13\nf 10 14 15 11\n";

fn main() {
    let (mut width, mut spp, mut pixels, mut error_spp, mut threshold) =
        (320u32, 256u32, 100usize, 64u32, 0.005f32);
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().expect("a value after the flag");
        match a.as_str() {
            "--width" => width = value().parse().expect("--width W"),
            "--spp" => spp = value().parse().expect("--spp N"),
            "--pixels" => pixels = value().parse().expect("--pixels P"),
            "--error-spp" => error_spp = value().parse().expect("--error-spp N"),
            "--threshold" => threshold = value().parse().expect("--threshold T"),
            _ => {}
        }
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = common::Dir::new();
    dir.write("room.obj", common::room_obj());
    dir.write("sliders.obj", SLIDERS);
    let room_text = common::room_scene(320, 240).replace(
        "fov_y_deg = 50.0\n",
        "fov_y_deg = 50.0\nshutter = [0.0, 1.0]\n",
    ) + "\n[[mesh]]\nobj = \"sliders.obj\"\nmaterial = \"wall\"\ntranslate_end = [300.0, 0.0, 0.0]\n";
    let room_path = dir.write("scene.toml", room_text);
    let room = || {
        let mut scene = Scene::load(&room_path).expect("the room loads");
        scene.lights = common::room_lights(20_000, 7);
        scene
    };
    let motion_blur = || {
        Scene::load(&root.join("scenes/motion-blur/scene.toml")).expect("the motion scene loads")
    };
    // The same table with its three rolling balls glowing: moving emitters among the
    // lamps, their area lights carried along (emitted radiance per channel).
    let glowing = || {
        let mut scene = motion_blur();
        for m in scene.materials.iter_mut().filter(|m| m.name == "ivory") {
            m.emission = Vec3::new(20.0, 12.0, 6.0);
        }
        scene
    };
    let fog = || Scene::load(&root.join("scenes/fog/scene.toml")).expect("the fog scene loads");
    let sized = |scene: Scene, spp: u32| common::resized(scene, width, spp);
    let default_cut = CutSettings {
        threshold: 0.02,
        max_cut: 1000,
    };

    println!("Time samples: mdlc, full frame at {width} wide, threshold 0.02");
    println!();
    println!(
        "| scene | lights | gather points per pixel | render s | shadow rays per pixel | pairs per pixel | at max_cut | ratio to 1 |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for (name, scene) in [
        ("motion-blur", &motion_blur as &dyn Fn() -> Scene),
        ("motion-blur, the balls glowing", &glowing),
        ("room (20,000 lights), two boxes sliding", &room),
    ] {
        let mut one = 0.0;
        for n in [1, spp] {
            let prepared = Prepared::new(sized(scene(), n), 0).expect("prepares");
            let out = mdlc(&prepared, default_cut, Selection::Full);
            let rays = out.counters.shadow_rays as f64 / out.counters.pixels as f64;
            if n == 1 {
                one = rays;
            }
            println!(
                "| {name} | {} | {n} | {:.2} | {rays:.1} | {:.1} | {:.1}% | {:.2} |",
                prepared.lights.len(),
                out.seconds,
                out.counters.cut_nodes as f64 / out.counters.pixels as f64,
                100.0 * out.counters.at_max_cut as f64 / out.counters.cuts.max(1) as f64,
                rays / one
            );
        }
    }

    println!();
    println!(
        "Fog: mdlc, full frame at {width} wide, the scene's eye rays, threshold 0.02, against the same scene without the medium"
    );
    println!();
    println!(
        "| placement | gather points per pixel | render s | shadow rays per pixel | pairs per pixel | ratio to no medium |"
    );
    println!("|---|---|---|---|---|---|");
    let mut clear = fog();
    clear.medium = None;
    let prepared = Prepared::new(sized(clear, fog().film.spp), 0).expect("prepares");
    let out = mdlc(&prepared, default_cut, Selection::Full);
    let none = out.counters.shadow_rays as f64 / out.counters.pixels as f64;
    println!(
        "| no medium | {:.1} | {:.2} | {none:.1} | {:.1} | 1 |",
        out.counters.shading_points as f64 / out.counters.pixels as f64,
        out.seconds,
        out.counters.cut_nodes as f64 / out.counters.pixels as f64,
    );
    for placement in [Placement::Transmittance, Placement::Distance] {
        let mut scene = fog();
        if let Some(m) = scene.medium.as_mut() {
            m.placement = placement;
        }
        let prepared = Prepared::new(sized(scene, fog().film.spp), 0).expect("prepares");
        let out = mdlc(&prepared, default_cut, Selection::Full);
        let rays = out.counters.shadow_rays as f64 / out.counters.pixels as f64;
        println!(
            "| {placement:?} | {:.1} | {:.2} | {rays:.1} | {:.1} | {:.2} |",
            out.counters.shading_points as f64 / out.counters.pixels as f64,
            out.seconds,
            out.counters.cut_nodes as f64 / out.counters.pixels as f64,
            rays / none
        );
    }

    println!();
    println!(
        "Error: mdlc against brute force with the same gather points, {pixels} seeded pixels at {width} wide"
    );
    println!();
    println!(
        "| scene | eye rays per pixel | threshold | shadow rays per pixel (brute, mdlc) | relative RMSE | pixels over 2% |"
    );
    println!("|---|---|---|---|---|---|");
    let fog_transmittance = || fog();
    let fog_distance = || {
        let mut scene = fog();
        if let Some(m) = scene.medium.as_mut() {
            m.placement = Placement::Distance;
        }
        scene
    };
    for (name, scene, n) in [
        ("motion-blur", &motion_blur as &dyn Fn() -> Scene, error_spp),
        ("motion-blur, the balls glowing", &glowing, error_spp),
        ("room, two boxes sliding", &room, error_spp),
        ("fog (transmittance)", &fog_transmittance, fog().film.spp),
        ("fog (distance)", &fog_distance, fog().film.spp),
    ] {
        let prepared = Prepared::new(sized(scene(), n), 0).expect("prepares");
        let selection = Selection::Subset(pixels);
        let options = RenderOptions::new(Method::Brute, selection);
        let brute = render(&prepared, &options).expect("brute force renders");
        let brute_rays = brute.counters.shadow_rays as f64 / brute.counters.pixels as f64;
        let reference = brute.pixels.into_samples();
        for t in [0.02, threshold] {
            let cut = CutSettings {
                threshold: t,
                max_cut: 16_000,
            };
            let out = mdlc(&prepared, cut, selection);
            let rays = out.counters.shadow_rays as f64 / out.counters.pixels as f64;
            let e = compare(&reference, &out.pixels.into_samples(), 0.02).expect("same frame");
            println!(
                "| {name} | {n} | {t} | {brute_rays:.0}, {rays:.1} | {:.2}% | {:.1}% |",
                100.0 * e.relative_rmse,
                100.0 * e.fraction_over_threshold
            );
        }
    }
}

fn mdlc(prepared: &Prepared, cut: CutSettings, selection: Selection) -> RenderOutput {
    let options = RenderOptions::new(MethodSettings::Mdlc(cut), selection);
    render(prepared, &options).expect("mdlc renders")
}
