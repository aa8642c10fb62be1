//! Multidimensional lightcuts against brute force with the same gather points, and the thin
//! lens that gives it depth of field to integrate.

mod common;

use common::{Dir, cornell, room, run};
use lightcuts::cuts::CutSettings;
use lightcuts::image::compare;
use lightcuts::render::{Pixels, Prepared, RenderOptions, Selection, render};
use lightcuts::scene::{Lens, Method, Scene};

const EXACT: CutSettings = CutSettings {
    threshold: 0.0,
    max_cut: u32::MAX,
};

fn with_spp(mut prepared: Prepared, spp: u32) -> Prepared {
    prepared.scene.film.spp = spp;
    prepared
}

#[test]
fn with_threshold_zero_mdlc_is_brute_force_over_the_same_gather_points() {
    let mut lens = with_spp(cornell(20, 15), 4);
    // An open aperture focused on the back wall: gather points spread over the scene.
    lens.scene.view.lens = Lens {
        aperture_radius: 30.0,
        focus_distance: 1000.0,
    };
    for prepared in [
        with_spp(cornell(24, 18), 4),
        with_spp(room(16, 12, 2000), 3),
        lens,
    ] {
        let brute = run(&prepared, Method::Brute, Selection::Full, EXACT);
        let mdlc = run(&prepared, Method::Mdlc, Selection::Full, EXACT);
        let (b, m) = (brute.pixels.into_samples(), mdlc.pixels.into_samples());
        let c = compare(&b, &m, 1e-4).unwrap();
        // The same terms summed in another order: float rounding only.
        assert!(
            c.max_relative_error < 1e-4,
            "max relative error {}",
            c.max_relative_error
        );
        // One cut per pixel with gather points.
        assert!(mdlc.counters.cuts <= b.pixels.len() as u64);
    }
}

#[test]
fn mdlc_gives_the_same_bits_with_one_and_two_threads() {
    let prepared = with_spp(cornell(32, 24), 8);
    let image = |threads| {
        let options = RenderOptions {
            threads,
            ..RenderOptions::new(Method::Mdlc, Selection::Full)
        };
        let Pixels::Image(image) = render(&prepared, &options).unwrap().pixels else {
            panic!("a full frame")
        };
        image.pixels
    };
    let bits = |p: Vec<[f32; 3]>| p.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(image(1)), bits(image(2)));
}

#[test]
fn one_cut_per_pixel_is_cheaper_than_a_cut_per_eye_ray_and_stays_close() {
    // 16 gather points per pixel on the Cornell box, default threshold and maximum cut.
    let prepared = with_spp(cornell(64, 48), 16);
    let settings = CutSettings::default();
    let brute = run(&prepared, Method::Brute, Selection::Full, settings);
    let lc = run(&prepared, Method::Lightcuts, Selection::Full, settings);
    let mdlc = run(&prepared, Method::Mdlc, Selection::Full, settings);
    let reference = brute.pixels.into_samples();
    let c = compare(&reference, &mdlc.pixels.into_samples(), 0.02).unwrap();
    let (lc_rays, mdlc_rays) = (lc.counters.shadow_rays, mdlc.counters.shadow_rays);
    eprintln!(
        "mdlc: {mdlc_rays} shadow rays (lightcuts {lc_rays}), relative RMSE {:.4}, {:.2}% over 2%",
        c.relative_rmse,
        100.0 * c.fraction_over_threshold
    );
    // Measured: about a twelfth of the shadow rays, RMSE 1.5%.
    assert!(
        mdlc_rays * 6 < lc_rays,
        "mdlc {mdlc_rays} vs lightcuts {lc_rays}"
    );
    assert!(c.relative_rmse < 0.025, "relative RMSE {}", c.relative_rmse);
    assert!(mdlc.counters.max_cut <= settings.max_cut as u64);
}

/// A plane 800 units below a camera looking straight down: emissive (radiance 1) where
/// x < 0, black elsewhere, so that the image is an edge at the middle column.
fn edge_scene(dir: &Dir, lens: &str) -> Prepared {
    dir.write(
        "bright.obj",
        "v -1000 0 -1000\nv -1000 0 1000\nv 0 0 1000\nv 0 0 -1000\nf 1 2 3 4\n",
    );
    dir.write(
        "dark.obj",
        "v 0 0 -1000\nv 0 0 1000\nv 1000 0 1000\nv 1000 0 -1000\nf 1 2 3 4\n",
    );
    let text = format!(
        "[film]\nwidth = 64\nheight = 4\nspp = 256\n\n\
         [camera]\nposition = [0.0, 800.0, 0.0]\nlook_at = [0.0, 0.0, 0.0]\nup = [0.0, 0.0, -1.0]\nfov_y_deg = 2.0\n{lens}\n\
         [[mesh]]\nobj = \"bright.obj\"\nmaterial = \"bright\"\n\n\
         [[mesh]]\nobj = \"dark.obj\"\nmaterial = \"dark\"\n\n\
         [[material]]\nname = \"bright\"\ntype = \"diffuse\"\nalbedo = [0.0, 0.0, 0.0]\nemission = [1.0, 1.0, 1.0]\n\n\
         [[material]]\nname = \"dark\"\ntype = \"diffuse\"\nalbedo = [0.0, 0.0, 0.0]\n\n\
         [area_lights]\nsamples = 1\n"
    );
    let path = dir.write("scene.toml", text);
    Prepared::new(Scene::load(&path).unwrap(), 2).unwrap()
}

/// The middle row of the edge scene rendered by brute force.
fn edge_row(prepared: &Prepared) -> Vec<f32> {
    let out = run(prepared, Method::Brute, Selection::Full, EXACT);
    let Pixels::Image(image) = out.pixels else {
        panic!("a full frame")
    };
    (0..64).map(|x| image.pixels[64 + x][0]).collect()
}

#[test]
fn a_thin_lens_keeps_its_plane_of_focus_sharp_and_blurs_by_the_circle_of_confusion() {
    let dir = Dir::new();
    let pinhole = edge_row(&edge_scene(&dir, ""));
    let focused = edge_row(&edge_scene(
        &dir,
        "aperture_radius = 5.0\nfocus_distance = 800.0\n",
    ));
    // In focus: the pinhole's pixels, but for eye rays that land within rounding of the edge
    // (each eye ray is 1/256 of a pixel).
    for (x, (p, f)) in pinhole.iter().zip(&focused).enumerate() {
        assert!(
            (p - f).abs() <= 2.0 / 256.0,
            "column {x}: pinhole {p}, focused {f}"
        );
    }
    assert_eq!(pinhole[..31], [1.0; 31][..]);
    assert_eq!(pinhole[33..], [0.0; 31][..]);

    // Focused at 400: a point of the plane at 800 spreads over a disk of radius
    // R * |800 - 400| / 400 = R. The image spans 2 * 800 * tan(1 deg) * 16 world units.
    let radius = 5.0f32;
    let blurred = edge_row(&edge_scene(
        &dir,
        &format!("aperture_radius = {radius}\nfocus_distance = 400.0\n"),
    ));
    let half_width = 800.0 * 1f32.to_radians().tan() * 16.0;
    let units_per_pixel = 2.0 * half_width / 64.0;
    // The emitted share of a pixel whose pinhole point is at x: the part of the disk of
    // confusion around x that lies over x < 0, averaged across the pixel.
    let covered = |x: f32| {
        let d = (x / radius).clamp(-1.0, 1.0);
        // The circular segment beyond the chord at signed distance d (radius 1), over pi.
        (d.acos() - d * (1.0 - d * d).sqrt()) / std::f32::consts::PI
    };
    for (i, &value) in blurred.iter().enumerate() {
        let expected = (0..64)
            .map(|k| covered((i as f32 + (k as f32 + 0.5) / 64.0) * units_per_pixel - half_width))
            .sum::<f32>()
            / 64.0;
        assert!(
            (value - expected).abs() < 0.03,
            "column {i}: {value}, the circle of confusion gives {expected}"
        );
    }
    // And it is wider than the pinhole's edge: the blur spans 2R of the plane.
    let partial = blurred.iter().filter(|&&v| v > 0.01 && v < 0.99).count() as f32;
    assert!(
        partial >= 2.0 * radius / units_per_pixel - 1.0,
        "{partial} partial columns"
    );
}

#[test]
fn the_depth_of_field_scene_renders_with_per_pixel_statistics_and_a_pair_count_picture() {
    let dir = Dir::new();
    let scene =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/depth-of-field/scene.toml");
    let (out, stats, aov) = (dir.path("o.exr"), dir.path("s.json"), dir.path("cut.png"));
    let o = common::lightcuts(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--width",
        "32",
        "--height",
        "24",
        "--spp",
        "8",
        "--stats",
        stats.to_str().unwrap(),
        "--aov",
        &format!("cut-size={}", aov.display()),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();
    // The scene's own method, and its lens's gather points: up to 8 per pixel (eye rays that
    // miss the scene make none).
    assert_eq!(s["method"], "mdlc");
    assert_eq!(s["lights"]["oriented"], 16384);
    let gather = s["gather_points_per_pixel"].as_f64().unwrap();
    assert!(gather > 4.0 && gather <= 8.0, "{gather}");
    let pixels = 32.0 * 24.0;
    let rays = s["shadow_rays"].as_f64().unwrap();
    assert!((s["shadow_rays_per_pixel"].as_f64().unwrap() - rays / pixels).abs() < 1e-6);
    // A cut per pixel: its pairs are at most max_cut.
    let cut = s["avg_cut_size"].as_f64().unwrap();
    assert!(cut > 1.0 && cut <= 1000.0, "{cut}");
    assert!(s["nodes_visited_per_pixel"].as_f64().unwrap() >= cut);
    assert_eq!(&std::fs::read(&aov).unwrap()[1..4], b"PNG");
}
