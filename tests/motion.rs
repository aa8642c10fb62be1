//! Motion blur: an occluder sweeping across a light's shadow ray shadows a floor point for a
//! known fraction of the shutter, a moving emitter lights a floor point by its average over
//! its path, a closed shutter changes nothing, and bad shutter and motion keys are named.

mod common;

use std::f32::consts::PI;

use common::{Dir, FLOOR_OBJ, full_frame_pixels, render_fails, run};
use lightcuts::cuts::CutSettings;
use lightcuts::image::Image;
use lightcuts::render::{Pixels, Prepared, Selection};
use lightcuts::scene::{Method, Scene};

/// The floor's albedo (grey, so that one channel tells all).
const ALBEDO: f32 = 0.5;
/// The omni light's intensity, W/sr, and its height over the floor point at the origin.
const INTENSITY: f32 = 1000.0;
const LIGHT_HEIGHT: f32 = 400.0;

/// A strip 100 wide in z at height 200, from x = `x0` to `x0 + width`, as OBJ text.
fn occluder(x0: f32, width: f32) -> String {
    let x1 = x0 + width;
    format!("v {x0} 200 -50\nv {x0} 200 50\nv {x1} 200 50\nv {x1} 200 -50\nf 1 2 3 4\n")
}

/// The floor seen from 100 above the origin through a 0.5-degree field of view (a pixel
/// covers about 0.3 units of floor), 3 x 3 pixels of `spp` eye rays, `camera` keys added to
/// `[camera]`; a second mesh from `obj` of material `material` with `mesh` keys added to its
/// `[[mesh]]`; then `rest`.
fn floor_scene(
    spp: u32,
    camera: &str,
    obj: &str,
    material: &str,
    mesh: &str,
    rest: &str,
) -> String {
    format!(
        "[film]\nwidth = 3\nheight = 3\nspp = {spp}\n\n\
         [camera]\nposition = [0.0, 100.0, 0.0]\nlook_at = [0.0, 0.0, 0.0]\nup = [0.0, 0.0, -1.0]\nfov_y_deg = 0.5\n{camera}\n\n\
         [[mesh]]\nobj = \"floor.obj\"\nmaterial = \"floor\"\n\n\
         [[mesh]]\nobj = \"{obj}\"\nmaterial = \"{material}\"\n{mesh}\n\n\
         [[material]]\nname = \"floor\"\ntype = \"diffuse\"\nalbedo = [{ALBEDO}, {ALBEDO}, {ALBEDO}]\n\n{rest}"
    )
}

/// [`floor_scene`] lit by one omni light 400 above the origin, the occluder strip between
/// them (out of the camera's view, above it) with `mesh` keys added to its `[[mesh]]`.
fn scene_text(spp: u32, camera: &str, mesh: &str) -> String {
    let light = format!(
        "[[light]]\ntype = \"point\"\nposition = [0.0, {LIGHT_HEIGHT}, 0.0]\nintensity = [{INTENSITY}, {INTENSITY}, {INTENSITY}]\n"
    );
    floor_scene(spp, camera, "occluder.obj", "floor", mesh, &light)
}

fn prepare(dir: &Dir, text: &str, occluder_obj: &str) -> Prepared {
    dir.write("floor.obj", FLOOR_OBJ);
    dir.write("occluder.obj", occluder_obj);
    let path = dir.write("scene.toml", text);
    Prepared::new(Scene::load(&path).unwrap(), 2).unwrap()
}

fn image(prepared: &Prepared, method: Method) -> Image {
    rendered(prepared, method).0
}

/// The image and each pixel's cut size (pairs per pixel for mdlc).
fn rendered(prepared: &Prepared, method: Method) -> (Image, Vec<f32>) {
    let cut = CutSettings {
        threshold: 0.02,
        max_cut: 1000,
    };
    let out = run(prepared, method, Selection::Full, cut);
    match out.pixels {
        Pixels::Image(image) => (image, out.cut_sizes),
        Pixels::Samples(_) => panic!("a full frame gives an image"),
    }
}

/// The centre pixel's radiance over the unshadowed radiance at the origin, rho / pi * I / h^2.
fn lit_fraction(image: &Image) -> f32 {
    let unshadowed = ALBEDO / PI * INTENSITY / (LIGHT_HEIGHT * LIGHT_HEIGHT);
    image.pixels[4][0] / unshadowed
}

#[test]
fn a_sweeping_occluder_shadows_for_its_share_of_the_shutter() {
    // The shadow ray of the origin runs along x = 0, z = 0. The strip [x0, x0 + width] moved
    // by dx over the shutter covers x = 0 for shutter fractions s in [-(x0 + width) / dx,
    // -x0 / dx]: width / dx of the shutter.
    for (x0, width, dx) in [
        (-150.0, 100.0, 200.0),
        (-125.0, 50.0, 200.0),
        (-60.0, 30.0, 100.0),
    ] {
        let shadowed = width / dx;
        let dir = Dir::new();
        let text = scene_text(
            256,
            "shutter = [0.0, 0.04]",
            &format!("translate_end = [{dx}, 0.0, 0.0]"),
        );
        let prepared = prepare(&dir, &text, &occluder(x0, width));
        for method in [Method::Brute, Method::Lightcuts, Method::Mdlc] {
            let (image, cuts) = rendered(&prepared, method);
            let lit = lit_fraction(&image);
            // Brute force and lightcuts trace every eye ray's shadow ray at its own time, 256
            // times stratified over the shutter (a shifted radical inverse): the shadowed
            // share is found to within a few 1/256. mdlc traces one shadow ray per pair of
            // its cut at a representative gather point drawn by strength, each deciding the
            // visibility of its pair's share of the pixel (about 1 / pairs): an unbiased
            // estimate with the binomial spread sqrt(p (1 - p) / pairs), allowed 3 of them.
            let tolerance = match method {
                Method::Mdlc => 3.0 * (shadowed * (1.0 - shadowed) / cuts[4]).sqrt(),
                _ => 0.012,
            };
            assert!(
                (lit - (1.0 - shadowed)).abs() < tolerance,
                "{method:?}, strip from {x0} wide {width} moved by {dx}: lit for {lit} of the shutter, expected {} within {tolerance}",
                1.0 - shadowed
            );
        }
        // The same strip at rest, where it starts, does not cover the origin: fully lit.
        let still = prepare(&dir, &scene_text(256, "", ""), &occluder(x0, width));
        let lit = lit_fraction(&image(&still, Method::Brute));
        assert!((lit - 1.0).abs() < 1e-4, "{lit}");
    }
}

/// The lamp's side (a square facing down), its height over the floor point at the origin,
/// its emitted radiance (W/(sr m^2), grey) and its area-light samples.
const LAMP_SIDE: f32 = 10.0;
const LAMP_HEIGHT: f32 = 200.0;
const LAMP_RADIANCE: f32 = 50.0;
const LAMP_SAMPLES: u32 = 4096;

/// The lamp centred at x = `x0`, z = 0, as OBJ text (counter-clockwise seen from below: its
/// front faces the floor).
fn lamp(x0: f32) -> String {
    let (a, b, h) = (x0 - LAMP_SIDE / 2.0, x0 + LAMP_SIDE / 2.0, LAMP_HEIGHT);
    let s = LAMP_SIDE / 2.0;
    format!("v {a} {h} -{s}\nv {b} {h} -{s}\nv {b} {h} {s}\nv {a} {h} {s}\nf 1 2 3 4\n")
}

/// [`floor_scene`] lit only by the lamp of [`lamp`], with `mesh` keys added to the lamp's
/// `[[mesh]]`.
fn lamp_scene(spp: u32, camera: &str, mesh: &str) -> String {
    let lamp = format!(
        "[[material]]\nname = \"lamp\"\ntype = \"diffuse\"\nalbedo = [0.0, 0.0, 0.0]\nemission = [{LAMP_RADIANCE}, {LAMP_RADIANCE}, {LAMP_RADIANCE}]\n\n\
         [area_lights]\nsamples = {LAMP_SAMPLES}\n"
    );
    floor_scene(spp, camera, "lamp.obj", "lamp", mesh, &lamp)
}

fn prepare_lamp(dir: &Dir, text: &str, x0: f32) -> Prepared {
    dir.write("floor.obj", FLOOR_OBJ);
    dir.write("lamp.obj", lamp(x0));
    let path = dir.write("scene.toml", text);
    Prepared::new(Scene::load(&path).unwrap(), 2).unwrap()
}

/// The radiance at the origin under the lamp centred at x = `x0` moving by `dx` along x,
/// averaged over the shutter: rho / pi times the time average of the integral over the lamp
/// of L cos cos / r^2 = L h^2 / r^4, by the midpoint rule (400 times, 40 x 40 points over the
/// lamp: the integrand is smooth and its error far under the tolerances below).
fn lamp_reference(x0: f32, dx: f32) -> f64 {
    let (times, cells) = (400, 40);
    let (h, side) = (LAMP_HEIGHT as f64, LAMP_SIDE as f64);
    let cell = side / cells as f64;
    let mut sum = 0.0;
    for k in 0..times {
        let centre = x0 as f64 + dx as f64 * (k as f64 + 0.5) / times as f64;
        for i in 0..cells {
            for j in 0..cells {
                let x = centre - side / 2.0 + (i as f64 + 0.5) * cell;
                let z = -side / 2.0 + (j as f64 + 0.5) * cell;
                let r2 = x * x + z * z + h * h;
                sum += h * h / (r2 * r2) * cell * cell;
            }
        }
    }
    ALBEDO as f64 / std::f64::consts::PI * LAMP_RADIANCE as f64 * sum / times as f64
}

#[test]
fn a_moving_emitter_lights_by_its_average_over_the_shutter() {
    // From x = -100 to 100 straight over the origin, from 100 to 300 off to one side, and a
    // shorter way toward it: the average differs from the lamp at rest at either end.
    for (x0, dx) in [(-100.0, 200.0), (100.0, 200.0), (-150.0, 100.0)] {
        let dir = Dir::new();
        let expected = lamp_reference(x0, dx);
        let at_open = lamp_reference(x0, 0.0);
        assert!(
            (expected - at_open).abs() > 0.1 * expected,
            "a path that shows"
        );
        let moving = |spp| {
            let mesh = format!("translate_end = [{dx}, 0.0, 0.0]");
            prepare_lamp(&dir, &lamp_scene(spp, "shutter = [0.0, 1.0]", &mesh), x0)
        };
        // Brute force: 4,096 stratified samples over the lamp at each of 1,024 times (the
        // base-7 radical inverse under a random shift: its discrepancy, not strata, sets the
        // error, about 0.5% at 256 times where the integrand varies sevenfold along the
        // path) sum a smooth integrand, to within 0.3%.
        let got = image(&moving(1024), Method::Brute).pixels[4][0] as f64;
        assert!(
            (got / expected - 1.0).abs() < 0.003,
            "brute force, lamp from {x0} moved by {dx}: {got}, expected {expected}"
        );
        // Lightcuts and mdlc against brute force with the same 64 eye rays: nothing blocks
        // the lamp, so only the representatives err, each cluster's (pair's) error under its
        // bound of 2% of the estimate. A shading point has one time, where its lights are; a
        // pair's gather cluster spans an eighth of the shutter at most (`TIME_SLOTS`), over
        // which the bound follows the lamp. (Bounding the lamp over the whole shutter and
        // clustering gather points across it gave mdlc 13% here, whatever the threshold.)
        let prepared = moving(64);
        let brute = image(&prepared, Method::Brute).pixels[4][0] as f64;
        for method in [Method::Lightcuts, Method::Mdlc] {
            let got = image(&prepared, method).pixels[4][0] as f64;
            assert!(
                (got / brute - 1.0).abs() < 0.02,
                "{method:?}, lamp from {x0} moved by {dx}: {got}, brute force {brute}"
            );
        }
    }
}

#[test]
fn a_moving_emitter_behind_a_closed_shutter_is_the_emitter_at_rest_bit_for_bit() {
    let dir = Dir::new();
    let wide = |text: String| text.replace("fov_y_deg = 0.5", "fov_y_deg = 120.0");
    let renders = |camera: &str, mesh: &str| {
        let prepared = prepare_lamp(&dir, &wide(lamp_scene(4, camera, mesh)), -30.0);
        [Method::Brute, Method::Lightcuts, Method::Mdlc].map(|m| image(&prepared, m).pixels)
    };
    let at_rest = renders("", "");
    assert_eq!(
        renders("shutter = [0.0, 0.0]", "translate_end = [100.0, 0.0, 0.0]"),
        at_rest
    );
    // Open, the lamp moves.
    let prepared = prepare_lamp(
        &dir,
        &wide(lamp_scene(
            4,
            "shutter = [0.0, 1.0]",
            "translate_end = [100.0, 0.0, 0.0]",
        )),
        -30.0,
    );
    for (method, rest) in [Method::Brute, Method::Lightcuts, Method::Mdlc]
        .iter()
        .zip(&at_rest)
    {
        assert_ne!(&image(&prepared, *method).pixels, rest, "{method:?}");
    }
    // One and two threads.
    for method in [Method::Brute, Method::Lightcuts, Method::Mdlc] {
        let with = |threads| full_frame_pixels(&prepared, method, threads);
        assert_eq!(with(1), with(2), "{method:?}");
    }
}

#[test]
fn a_closed_shutter_renders_the_scene_at_rest_bit_for_bit() {
    let dir = Dir::new();
    // 16 eye rays per pixel over a wider view, so that edges and penumbrae count.
    let wide = |text: String| text.replace("fov_y_deg = 0.5", "fov_y_deg = 120.0");
    let strip = occluder(-30.0, 40.0);
    let renders = |camera: &str, mesh: &str| {
        let prepared = prepare(&dir, &wide(scene_text(16, camera, mesh)), &strip);
        [Method::Brute, Method::Lightcuts, Method::Mdlc].map(|m| image(&prepared, m).pixels)
    };
    let at_rest = renders("", "");
    for (camera, mesh) in [
        ("shutter = [0.0, 0.0]", "translate_end = [100.0, 0.0, 0.0]"),
        ("shutter = [2.0, 2.0]", ""),
        ("", "translate_end = [100.0, 0.0, 0.0]"),
        // An open shutter with nothing moving: no times are drawn.
        ("shutter = [0.0, 1.0]", ""),
    ] {
        assert_eq!(renders(camera, mesh), at_rest, "{camera} {mesh}");
    }
    // And an open shutter with motion does change the picture.
    assert_ne!(
        renders("shutter = [0.0, 1.0]", "translate_end = [100.0, 0.0, 0.0]"),
        at_rest
    );
}

#[test]
fn motion_blur_gives_the_same_bits_on_one_and_two_threads() {
    let dir = Dir::new();
    let text = scene_text(
        16,
        "shutter = [0.0, 1.0]",
        "translate_end = [100.0, 0.0, 0.0]",
    )
    .replace("fov_y_deg = 0.5", "fov_y_deg = 120.0");
    let prepared = prepare(&dir, &text, &occluder(-30.0, 40.0));
    for method in [Method::Brute, Method::Lightcuts, Method::Mdlc] {
        let with = |threads| full_frame_pixels(&prepared, method, threads);
        assert_eq!(with(1), with(2), "{method:?}");
    }
}

/// Runs `lightcuts render` on `text`, expecting exit code 2; returns stderr.
fn fails(dir: &Dir, text: &str, args: &[&str]) -> String {
    dir.write("floor.obj", FLOOR_OBJ);
    dir.write("occluder.obj", occluder(-30.0, 40.0));
    let path = dir.write("scene.toml", text);
    render_fails(&path, &dir.path("out.exr"), args)
}

#[test]
fn bad_shutters_and_motions_name_the_key() {
    let dir = Dir::new();
    for (camera, mesh, key) in [
        ("shutter = [1.0, 0.5]", "", "shutter"),
        ("shutter = [0.0]", "", "shutter"),
        ("shutter = [0.0, 1.0, 2.0]", "", "shutter"),
        ("shutter = [0.0, inf]", "", "shutter"),
        ("shutter = [nan, 1.0]", "", "shutter"),
        (
            "shutter = [0.0, 1.0]",
            "translate_end = [nan, 0.0, 0.0]",
            "translate_end",
        ),
        (
            "shutter = [0.0, 1.0]",
            "translate_end = [1e30, 0.0, 0.0]",
            "translate_end",
        ),
        (
            "shutter = [0.0, 1.0]",
            "translate_end = [1.0, 0.0]",
            "3 numbers",
        ),
    ] {
        let err = fails(&dir, &scene_text(4, camera, mesh), &[]);
        assert!(
            err.contains("scene.toml:") && err.contains(key),
            "{camera} {mesh}: {err}"
        );
    }
    // Instant radiosity with motion: refused, not silently wrong.
    let indirect = scene_text(4, "shutter = [0.0, 1.0]", "translate_end = [1.0, 0.0, 0.0]")
        + "\n[indirect]\nvpls = 100\n";
    let err = fails(&dir, &indirect, &[]);
    assert!(err.contains("[indirect]"), "{err}");
    // The region baselines trace eye rays of their own, without times, and reconstruction
    // cuts' image samples are at time 0.
    let moving = scene_text(4, "shutter = [0.0, 1.0]", "translate_end = [1.0, 0.0, 0.0]");
    for method in ["swz94", "fernandez02", "donikian06", "reconstruction"] {
        let err = fails(&dir, &moving, &["--method", method]);
        assert!(err.contains(method) && err.contains("motion"), "{err}");
    }
}
