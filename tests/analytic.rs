//! Renders of scenes with closed-form answers: one light over a diffuse plane, per pixel,
//! against rho / pi * I * G * cos; and an occluder, whose shadow must be exactly black.

mod common;

use std::f32::consts::PI;

use common::{ALBEDO, Dir, FLOOR_OBJ, OCCLUDER_OBJ, floor_scene, run};
use glam::{Vec2, Vec3};
use lightcuts::cuts::CutSettings;
use lightcuts::image::Image;
use lightcuts::render::{Pixels, Prepared, Selection};
use lightcuts::scene::{Method, Scene};

/// Renders `scene_text` (with the floor, and the occluder if asked) at full frame.
fn render_floor(width: u32, height: u32, lights: &str, occluder: bool) -> (Scene, Image) {
    let dir = Dir::new();
    dir.write("floor.obj", FLOOR_OBJ);
    let mut extra = lights.to_string();
    if occluder {
        dir.write("occluder.obj", OCCLUDER_OBJ);
        extra += "\n[[mesh]]\nobj = \"occluder.obj\"\nmaterial = \"floor\"\n";
    }
    let path = dir.write("scene.toml", floor_scene(width, height, &extra));
    let prepared = Prepared::new(Scene::load(&path).unwrap(), 2).unwrap();
    let out = run(
        &prepared,
        Method::Brute,
        Selection::Full,
        CutSettings::default(),
    );
    let Pixels::Image(image) = out.pixels else {
        panic!("full frame gives an image")
    };
    (prepared.scene, image)
}

/// The floor point each pixel centre sees, if the eye ray reaches the floor without crossing
/// the occluder square (y = 150, |x|, |z| < 100).
fn floor_points(scene: &Scene, occluder: bool) -> Vec<Option<Vec3>> {
    let camera = scene.camera();
    let (w, h) = (scene.film.width, scene.film.height);
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let ray = camera.ray(Vec2::new(x as f32 + 0.5, y as f32 + 0.5));
            let at = |height: f32| ray.origin + ray.dir * ((height - ray.origin.y) / ray.dir.y);
            let o = at(150.0);
            let blocked = occluder && o.x.abs() < 100.0 && o.z.abs() < 100.0;
            (!blocked).then(|| at(0.0))
        })
        .collect()
}

/// Asserts every pixel against `expected` (per channel, within 1e-4 relative), where it is
/// given; returns how many pixels were checked.
fn check(
    image: &Image,
    points: &[Option<Vec3>],
    mut expected: impl FnMut(Vec3) -> Option<Vec3>,
) -> usize {
    let mut checked = 0;
    for (i, p) in points.iter().enumerate() {
        let Some(p) = p else { continue };
        let Some(want) = expected(*p) else { continue };
        let got = Vec3::from(image.pixels[i]);
        for c in 0..3 {
            if want[c] == 0.0 {
                assert_eq!(
                    got[c], 0.0,
                    "pixel {i} at {p}: channel {c} must be exactly 0"
                );
            } else {
                let rel = (got[c] - want[c]).abs() / want[c];
                assert!(
                    rel <= 1e-4,
                    "pixel {i} at {p}: channel {c} is {}, expected {} (relative error {rel:e})",
                    got[c],
                    want[c]
                );
            }
        }
        checked += 1;
    }
    checked
}

fn kd() -> Vec3 {
    Vec3::from(ALBEDO) / PI
}

#[test]
fn point_light_over_a_diffuse_plane() {
    let (light, intensity) = (Vec3::new(100.0, 300.0, -50.0), Vec3::new(1e5, 2e5, 3e5));
    let lights = format!(
        "[[light]]\ntype = \"point\"\nposition = [{}, {}, {}]\nintensity = [{}, {}, {}]\n",
        light.x, light.y, light.z, intensity.x, intensity.y, intensity.z
    );
    let (scene, image) = render_floor(64, 48, &lights, false);
    let points = floor_points(&scene, false);
    let n = check(&image, &points, |p| {
        let d = light - p;
        let cos = d.y / d.length();
        Some(kd() * intensity * cos / d.length_squared())
    });
    assert_eq!(n, 64 * 48);
}

#[test]
fn oriented_light_over_a_diffuse_plane() {
    let (light, normal, intensity) = (
        Vec3::new(-40.0, 200.0, 30.0),
        Vec3::new(0.3, -1.0, 0.1).normalize(),
        Vec3::new(5e4, 1e4, 2e4),
    );
    let lights = format!(
        "[[light]]\ntype = \"oriented\"\nposition = [{}, {}, {}]\nnormal = [{}, {}, {}]\nintensity = [{}, {}, {}]\n",
        light.x,
        light.y,
        light.z,
        normal.x,
        normal.y,
        normal.z,
        intensity.x,
        intensity.y,
        intensity.z
    );
    let (scene, image) = render_floor(64, 48, &lights, false);
    let points = floor_points(&scene, false);
    let mut dark = 0;
    let n = check(&image, &points, |p| {
        let d = light - p;
        let dist = d.length();
        let emitter_cos = normal.dot(-d / dist);
        // Points where the emitter cosine is near 0 are too ill-conditioned for 1e-4.
        if emitter_cos.abs() < 1e-3 {
            return None;
        }
        dark += (emitter_cos < 0.0) as usize;
        Some(kd() * intensity * emitter_cos.max(0.0) * (d.y / dist) / (dist * dist))
    });
    assert!(n > 64 * 48 - 10, "checked {n}");
    assert!(
        dark > 0,
        "the plane should reach behind the emitter somewhere"
    );
}

#[test]
fn directional_light_over_a_diffuse_plane() {
    let (direction, intensity) = (
        Vec3::new(0.3, -1.0, 0.2).normalize(),
        Vec3::new(1.0, 2.0, 3.0),
    );
    let lights = format!(
        "[[light]]\ntype = \"directional\"\ndirection = [0.3, -1.0, 0.2]\nintensity = [{}, {}, {}]\n",
        intensity.x, intensity.y, intensity.z
    );
    let (scene, image) = render_floor(64, 48, &lights, false);
    let points = floor_points(&scene, false);
    let n = check(&image, &points, |_| Some(kd() * intensity * -direction.y));
    assert_eq!(n, 64 * 48);
}

#[test]
fn occluded_lights_give_exactly_zero() {
    // Point light straight above the occluder's centre: the umbra on the floor is the square
    // |x|, |z| < 200 (similar triangles, 300 / 150).
    let light = Vec3::new(0.0, 300.0, 0.0);
    let intensity = Vec3::splat(1e5);
    let lights =
        "[[light]]\ntype = \"point\"\nposition = [0.0, 300.0, 0.0]\nintensity = [1e5, 1e5, 1e5]\n";
    let (scene, image) = render_floor(128, 96, lights, true);
    let points = floor_points(&scene, true);
    let mut in_shadow = 0;
    check(&image, &points, |p| {
        let m = p.x.abs().max(p.z.abs());
        if m < 190.0 {
            in_shadow += 1;
            Some(Vec3::ZERO)
        } else if m > 210.0 {
            let d = light - p;
            Some(kd() * intensity * (d.y / d.length()) / d.length_squared())
        } else {
            None
        }
    });
    assert!(
        in_shadow > 100,
        "only {in_shadow} visible floor pixels in the umbra"
    );

    // A slanted directional light: the shadow is the square shifted by 150 * 0.5 in +x.
    let lights = "[[light]]\ntype = \"directional\"\ndirection = [0.5, -1.0, 0.0]\nintensity = [1.0, 1.0, 1.0]\n";
    let (scene, image) = render_floor(128, 96, lights, true);
    let points = floor_points(&scene, true);
    let cos = 1.0 / 1.25f32.sqrt();
    let mut in_shadow = 0;
    check(&image, &points, |p| {
        let (x, z) = (p.x - 75.0, p.z);
        let m = x.abs().max(z.abs());
        if m < 95.0 {
            in_shadow += 1;
            Some(Vec3::ZERO)
        } else if m > 105.0 {
            Some(kd() * cos)
        } else {
            None
        }
    });
    assert!(
        in_shadow > 20,
        "only {in_shadow} visible floor pixels in the shadow"
    );
}
