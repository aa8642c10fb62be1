//! Motion blur: an occluder sweeping across a light's shadow ray shadows a floor point for a
//! known fraction of the shutter, a closed shutter changes nothing, and bad shutter and
//! motion keys are named.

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
/// covers about 0.3 units of floor), 3 x 3 pixels of `spp` eye rays, lit by one omni light
/// 400 above the origin; the occluder strip between them (out of the camera's view, above
/// it) with `mesh` keys added to its `[[mesh]]`, and `camera` keys added to `[camera]`.
fn scene_text(spp: u32, camera: &str, mesh: &str) -> String {
    format!(
        "[film]\nwidth = 3\nheight = 3\nspp = {spp}\n\n\
         [camera]\nposition = [0.0, 100.0, 0.0]\nlook_at = [0.0, 0.0, 0.0]\nup = [0.0, 0.0, -1.0]\nfov_y_deg = 0.5\n{camera}\n\n\
         [[mesh]]\nobj = \"floor.obj\"\nmaterial = \"floor\"\n\n\
         [[mesh]]\nobj = \"occluder.obj\"\nmaterial = \"floor\"\n{mesh}\n\n\
         [[material]]\nname = \"floor\"\ntype = \"diffuse\"\nalbedo = [{ALBEDO}, {ALBEDO}, {ALBEDO}]\n\n\
         [[light]]\ntype = \"point\"\nposition = [0.0, {LIGHT_HEIGHT}, 0.0]\nintensity = [{INTENSITY}, {INTENSITY}, {INTENSITY}]\n"
    )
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
    // A moving emitter, and instant radiosity with motion: refused, not silently wrong.
    let emissive = scene_text(4, "shutter = [0.0, 1.0]", "translate_end = [1.0, 0.0, 0.0]")
        .replace(
            "[[mesh]]\nobj = \"occluder.obj\"\nmaterial = \"floor\"",
            "[[mesh]]\nobj = \"occluder.obj\"\nmaterial = \"lamp\"",
        )
        + "\n[[material]]\nname = \"lamp\"\ntype = \"diffuse\"\nalbedo = [0.5, 0.5, 0.5]\nemission = [1.0, 1.0, 1.0]\n";
    let err = fails(&dir, &emissive, &[]);
    assert!(
        err.contains("translate_end") && err.contains("emissive"),
        "{err}"
    );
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
