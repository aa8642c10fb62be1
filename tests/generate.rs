//! `lightcuts generate`: each scene, at tiny scales, loads, prepares every kind of light it
//! promises and renders; the files are the same bytes every time; triangle and light counts
//! follow the scale as documented, and at scale 1 the light counts are the paper's exactly;
//! bad names, scales and output folders are refused with exit code 2.

mod common;

use std::path::Path;

use common::Dir;
use lightcuts::generate::{Lights, NAMES, Summary, generate, lights};
use lightcuts::render::{Pixels, Prepared, Selection};
use lightcuts::scene::{Lobe, Method, Scene, SceneFile};

/// The light counts the paper gives for its three scenes.
const TOTALS: [(&str, u64); 3] = [
    ("kitchen", 59_672),
    ("tableau", 13_000),
    ("grand-central", 143_464),
];

/// The light counts a written scene.toml asks for, read back with the scene-file parser.
fn written_lights(scene_toml: &Path) -> Lights {
    let text = std::fs::read_to_string(scene_toml).expect("read scene.toml");
    let file = SceneFile::parse(scene_toml, &text).expect("parse scene.toml");
    let count = |n: i64| u32::try_from(n).expect("count");
    let sun = file.sun.map(|s| s.into_inner());
    Lights {
        area: *file.area_lights.samples.get_ref(),
        sun: u32::from(sun.is_some()),
        sky: sun.map_or(0, |s| count(s.sky_lights.into_inner())),
        environment: file
            .environment
            .map_or(0, |e| count(e.into_inner().lights.into_inner())),
        vpls: file
            .indirect
            .map_or(0, |i| count(i.into_inner().vpls.into_inner())),
    }
}

fn make(name: &str, dir: &Path, scale: f64) -> Summary {
    generate(name, dir, scale).unwrap_or_else(|e| panic!("generate {name} at {scale}: {e}"))
}

#[test]
fn each_tiny_scene_loads_has_every_kind_of_light_it_promises_and_renders() {
    for name in NAMES {
        let dir = Dir::new();
        let out = dir.path(name);
        let summary = make(name, &out, 0.002);
        let mut scene = Scene::load(&out.join("scene.toml")).expect("load");
        assert_eq!(scene.geometry.triangles.len(), summary.triangles, "{name}");
        assert_eq!(
            written_lights(&out.join("scene.toml")),
            summary.lights,
            "{name}"
        );
        assert_eq!((scene.film.width, scene.film.height), (640, 480), "{name}");
        assert_eq!(scene.settings.method, Method::Lightcuts, "{name}");
        let has = |f: fn(&Lobe) -> bool| scene.materials.iter().any(|m| f(&m.lobe));
        assert!(
            has(|l| matches!(l, Lobe::Phong { .. })),
            "{name}: no Phong surface"
        );
        assert!(
            has(|l| matches!(l, Lobe::Ward { .. })),
            "{name}: no Ward surface"
        );
        (scene.film.width, scene.film.height) = (16, 12);
        let prepared = Prepared::new(scene, 1).expect("prepare");
        let from = prepared.origins.counts();
        let expect_area = name != "tableau";
        assert_eq!(
            from.area > 0,
            expect_area,
            "{name}: area lights {}",
            from.area
        );
        assert_eq!(from.area, summary.lights.area as usize, "{name}");
        assert_eq!(from.sun, summary.lights.sun as usize, "{name}");
        assert_eq!(from.sky, summary.lights.sky as usize, "{name}");
        assert_eq!(
            from.environment, summary.lights.environment as usize,
            "{name}"
        );
        assert_eq!(
            from.sun > 0 && from.sky > 0,
            name != "tableau",
            "{name}: sun and sky"
        );
        assert_eq!(
            from.environment > 0,
            name == "tableau",
            "{name}: environment"
        );
        assert!(prepared.indirect.vpls > 0, "{name}: no VPLs");
        assert!(
            prepared.indirect.vpls >= summary.lights.vpls as usize,
            "{name}"
        );
        let cut = prepared.scene.settings.resolve().unwrap().cut().unwrap();
        let output = common::run(&prepared, Method::Lightcuts, Selection::Full, cut);
        let Pixels::Image(image) = output.pixels else {
            panic!("{name}: a full render gives an image")
        };
        assert_eq!(image.pixels.len(), 16 * 12);
        assert!(
            image
                .pixels
                .iter()
                .flatten()
                .all(|c| c.is_finite() && *c >= 0.0),
            "{name}: NaN, infinite or negative pixels"
        );
        assert!(
            image.pixels.iter().flatten().any(|&c| c > 0.0),
            "{name}: a black image"
        );
    }
}

#[test]
fn the_same_name_and_scale_give_the_same_bytes() {
    for name in NAMES {
        let (a, b) = (Dir::new(), Dir::new());
        let first = make(name, &a.path("out"), 0.003);
        let second = make(name, &b.path("out"), 0.003);
        assert_eq!(first.triangles, second.triangles);
        assert!(first.files.len() >= 3, "{name}: {:?}", first.files);
        for (x, y) in first.files.iter().zip(&second.files) {
            assert_eq!(x.file_name(), y.file_name());
            let (x, y) = (std::fs::read(x).unwrap(), std::fs::read(y).unwrap());
            assert!(x == y, "{name}: {:?} differs", first.files);
        }
    }
}

#[test]
fn triangle_and_light_counts_follow_the_scale() {
    for (name, total) in TOTALS {
        // The paper's light counts exactly, from the function that chooses them.
        let full = lights(name, 1.0).unwrap();
        assert_eq!(full.total(), total, "{name}: {full:?}");
        // Quadrupling the scale quadruples the triangles, within 10% (small shapes have
        // a minimum tessellation, so the count is a little above proportional when tiny).
        let dir = Dir::new();
        let small = make(name, &dir.path("a"), 0.05);
        let large = make(name, &dir.path("b"), 0.2);
        let ratio = large.triangles as f64 / small.triangles as f64;
        assert!(
            (ratio - 4.0).abs() < 0.4,
            "{name}: triangles {small:?} {large:?}"
        );
        // Light counts: the scale-1 counts times the scale, rounded, in scene.toml.
        for summary in [&small, &large] {
            assert_eq!(written_lights(&summary.files[0]), summary.lights, "{name}");
            assert_eq!(summary.lights, lights(name, summary.scale).unwrap());
            let want = total as f64 * summary.scale;
            let got = summary.lights.total() as f64;
            assert!(
                (got - want).abs() <= 10.0 + 0.01 * want,
                "{name}: {got} for {want}"
            );
        }
    }
    // The kitchen's and the grand hall's area lights are the paper's too.
    assert_eq!(lights("kitchen", 1.0).unwrap().area, 4608);
    assert_eq!(lights("grand-central", 1.0).unwrap().area, 8200);
    // The smallest scales still have at least one light of every kind used.
    let tiny = lights("grand-central", 1e-9).unwrap();
    assert_eq!((tiny.area, tiny.sun, tiny.sky, tiny.vpls), (10, 1, 1, 1));
}

#[test]
fn the_full_size_kitchen_is_written_with_the_papers_light_counts() {
    let dir = Dir::new();
    let summary = make("kitchen", &dir.path("kitchen"), 1.0);
    let written = written_lights(&summary.files[0]);
    assert_eq!(written.total(), 59_672);
    assert_eq!((written.area, written.sun, written.sky), (4608, 1, 1000));
    assert!(summary.triangles > 300_000, "{summary:?}");
}

#[test]
fn bad_names_scales_and_folders_are_refused_with_exit_code_2() {
    let dir = Dir::new();
    let out = dir.path("out");
    let out = out.to_str().unwrap();
    let refused = |args: &[&str], says: &[&str]| {
        let o = common::lightcuts(args);
        let err = common::stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        for s in says {
            assert!(err.contains(s), "{args:?}: '{err}' does not say '{s}'");
        }
    };
    refused(
        &["generate", "kitchn", "-o", out],
        &["unknown scene 'kitchn'", "kitchen, tableau, grand-central"],
    );
    for scale in ["0", "-1", "nan", "inf", "1e9"] {
        refused(
            &["generate", "kitchen", "-o", out, "--scale", scale],
            &["--scale must be a finite number > 0"],
        );
    }
    let file = dir.write("a-file", "not a folder");
    refused(
        &[
            "generate",
            "tableau",
            "-o",
            file.to_str().unwrap(),
            "--scale",
            "0.001",
        ],
        &["a-file", "not a directory"],
    );
    assert!(!Path::new(out).exists(), "nothing is written for bad input");
    let ok = common::lightcuts(&["generate", "tableau", "-o", out, "--scale", "0.001"]);
    assert_eq!(ok.status.code(), Some(0), "{}", common::stderr(&ok));
    let line = common::stderr(&ok);
    assert!(
        line.contains("tableau") && line.contains("triangles"),
        "{line}"
    );
    assert_eq!(line.trim().lines().count(), 1, "{line}");
}
