//! Portals: the generated interiors declare their exterior openings, and culling the distant
//! lights whose rays miss every opening changes no pixel of brute force (the culled rays were
//! all blocked) while lightcuts traces fewer shadow rays for the same image. Bad `[[portal]]`
//! sections are refused naming their line.

mod common;

use std::path::Path;

use common::{Dir, FLOOR_OBJ, render_fails};
use lightcuts::render::{Pixels, Prepared, RenderOptions, RenderOutput, Selection, render};
use lightcuts::scene::{Method, MethodSettings, Scene};

/// The scene at `path` at 64 x 48, with its portals or without them, prepared.
fn prepared(path: &Path, portals: bool) -> Prepared {
    let mut scene = Scene::load(path).unwrap();
    assert!(
        !scene.portals.is_empty(),
        "{} declares its windows",
        path.display()
    );
    (scene.film.width, scene.film.height) = (64, 48);
    if !portals {
        scene.portals.clear();
    }
    Prepared::new(scene, 2).expect("prepares")
}

fn run(prepared: &Prepared, method: Method) -> (Vec<[f32; 3]>, RenderOutput) {
    let options = RenderOptions {
        threads: 2,
        ..RenderOptions::new(MethodSettings::defaults(method), Selection::Full)
    };
    let output = render(prepared, &options).expect("renders");
    let Pixels::Image(image) = &output.pixels else {
        panic!("a full frame")
    };
    (image.pixels.clone(), output)
}

#[test]
fn the_generated_interiors_portals_cull_only_blocked_rays() {
    for name in ["kitchen", "grand-central"] {
        let dir = Dir::new();
        lightcuts::generate::generate(name, &dir.path(name), 0.01).unwrap();
        let path = dir.path(name).join("scene.toml");
        let (with, without) = (prepared(&path, true), prepared(&path, false));

        // Brute force: every culled ray was blocked, so every pixel has the same bits.
        let (a, a_out) = run(&with, Method::Brute);
        let (b, b_out) = run(&without, Method::Brute);
        assert!(a.iter().flatten().any(|&x| x > 0.0), "{name} is lit");
        assert!(a == b, "{name}: brute force changed by the portals");
        assert!(a_out.counters.shadow_rays < b_out.counters.shadow_rays);

        // Lightcuts: the cuts are the same but where rounding in the running estimate flips
        // a stop at the threshold (an estimate taken away when its ray is found blocked
        // rounds differently from one that was never added), which changes a pixel by at
        // most the refined cluster's bound, 2% of it; and the sky's blocked rays are not
        // traced.
        let (a, a_out) = run(&with, Method::Lightcuts);
        let (b, b_out) = run(&without, Method::Lightcuts);
        let same = a.iter().zip(&b).filter(|(x, y)| x == y).count();
        assert!(
            same * 100 >= a.len() * 99,
            "{name}: {same} of {} pixels the same",
            a.len()
        );
        for (x, y) in a.iter().zip(&b) {
            for c in 0..3 {
                assert!(
                    (x[c] - y[c]).abs() <= 0.02 * y[c],
                    "{name}: {x:?} for {y:?}"
                );
            }
        }
        let (rays, before) = (a_out.counters.shadow_rays, b_out.counters.shadow_rays);
        assert!(
            rays < before,
            "{name}: {rays} shadow rays with portals, {before} without"
        );
    }
}

#[test]
fn a_portal_without_area_or_with_a_non_finite_corner_is_refused_naming_its_line() {
    let dir = Dir::new();
    dir.write("floor.obj", FLOOR_OBJ);
    let scene = common::floor_scene(8, 6, "");
    for (portal, says) in [
        (
            "[[portal]]\ncorner = [0, 1, 0]\nu = [1, 0, 0]\nv = [2, 0, 0]\n",
            "not along one line",
        ),
        (
            "[[portal]]\ncorner = [0, 1, 0]\nu = [0, 0, 0]\nv = [0, 0, 1]\n",
            "non-zero",
        ),
        (
            "[[portal]]\ncorner = [nan, 1, 0]\nu = [1, 0, 0]\nv = [0, 0, 1]\n",
            "corner: must be finite",
        ),
        (
            "[[portal]]\ncorner = [0, 1, 0]\nu = [1e30, 0, 0]\nv = [0, 0, 1]\n",
            "u: ",
        ),
        (
            "[[portal]]\ncorner = [0, 1, 0]\nu = [1, 0, 0]\nw = [0, 0, 1]\n",
            "unknown field",
        ),
    ] {
        let path = dir.write("scene.toml", format!("{scene}\n{portal}"));
        let err = render_fails(&path, &dir.path("out.exr"), &[]);
        assert!(err.contains(says), "{portal}: {err}");
        assert!(
            err.contains("scene.toml:"),
            "names the file and line: {err}"
        );
    }
}
