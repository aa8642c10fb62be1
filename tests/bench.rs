//! `lightcuts bench`: the report's files, and its bad input.

mod common;

use common::{Dir, cornell_box, lightcuts, stderr};

#[test]
fn bench_writes_the_table_the_json_and_a_plot() {
    let dir = Dir::new();
    let out = dir.path("report");
    let o = tiny_bench(&out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for label in [
        "lightcuts 0.005",
        "lightcuts 0.02",
        "lightcuts 0.1",
        "mdlc 0.002",
        "mdlc 0.05",
        "reconstruction 0.005",
        "reconstruction 0.05",
        "power 1",
        "power 256",
        "light-bvh 64",
        "ward91 0.3",
        "ward91 0.03",
        "swz94 16",
        "fernandez02 4",
        "donikian06 256",
    ] {
        assert!(md.contains(&format!("| {label} |")), "{label}: {md}");
    }
    // Lightcuts at 0.02 against each baseline.
    for method in [
        "mdlc",
        "reconstruction",
        "power",
        "light-bvh",
        "ward91",
        "swz94",
        "fernandez02",
        "donikian06",
    ] {
        assert!(md.contains(&format!("| {method} | ")), "{md}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let scene = &json[0];
    assert_eq!(scene["name"], "cornell-box");
    assert_eq!(scene["pixels"], 60);
    assert_eq!(scene["lights"], 4608);
    let rows = scene["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 44);
    let rmse = |label: &str| {
        rows.iter()
            .find(|r| r["label"] == label)
            .unwrap_or_else(|| panic!("{label}"))["relative_rmse"]
            .as_f64()
            .unwrap()
    };
    // Errors shrink with effort: a tighter threshold, more samples.
    assert!(rmse("lightcuts 0.005") <= rmse("lightcuts 0.1"));
    assert!(rmse("mdlc 0.002") <= rmse("mdlc 0.05"));
    assert!(rmse("reconstruction 0.005") <= rmse("reconstruction 0.05"));
    assert!(rmse("power 256") < rmse("power 1"));
    assert!(rmse("light-bvh 64") < rmse("light-bvh 1"));
    assert!(rmse("fernandez02 256") < rmse("fernandez02 4"));
    assert!(rmse("donikian06 256") < rmse("donikian06 4"));
    assert_eq!(scene["lightcuts_002_versus"].as_array().unwrap().len(), 8);
    // Brute force's shadow rays: every light that can contribute, under 4,608 per eye ray.
    let brute = scene["brute_shadow_rays_per_eye_ray"].as_f64().unwrap();
    assert!(brute > 1000.0 && brute <= 4608.0, "{brute}");
    let png = std::fs::read(out.join("cornell-box.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

#[test]
fn bench_refuses_bad_arguments() {
    let dir = Dir::new();
    let scene = cornell_box();
    let scene = scene.to_str().unwrap();
    for args in [
        vec!["bench", scene, "--pixels", "0"],
        vec!["bench", scene, "--runs", "0"],
        vec!["bench", scene, "--max-seconds", "-1"],
        vec!["bench", scene, "--skip-seconds", "0"],
        vec![
            "bench",
            "nowhere.toml",
            "--out",
            dir.path("o").to_str().unwrap(),
        ],
    ] {
        let o = lightcuts(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    }
    // The output folder is a file.
    let file = dir.write("taken", "x");
    let o = lightcuts(&["bench", scene, "--out", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

/// `lightcuts bench` on the Cornell box at 24 x 18 with 60 reference pixels and one run
/// (unless `extra` says how many), into `out`, with `extra` arguments.
/// `lightcuts bench` on the Cornell box at 24 x 18 with 60 reference pixels, one run per
/// setting unless `extra` says otherwise, into `out`.
fn tiny_bench(out: &std::path::Path, extra: &[&str]) -> std::process::Output {
    tiny_bench_of(&cornell_box(), out, extra)
}

/// [`tiny_bench`] on the scene at `scene`.
fn tiny_bench_of(
    scene: &std::path::Path,
    out: &std::path::Path,
    extra: &[&str],
) -> std::process::Output {
    let mut args = vec![
        "bench",
        scene.to_str().unwrap(),
        "--pixels",
        "60",
        "--width",
        "24",
        "--height",
        "18",
        "--out",
        out.to_str().unwrap(),
    ];
    if !extra.contains(&"--runs") {
        args.extend(["--runs", "1"]);
    }
    args.extend_from_slice(extra);
    lightcuts(&args)
}

fn report_json(out: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap()
}

fn labels(scene: &serde_json::Value) -> Vec<String> {
    scene["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["label"].as_str().unwrap().to_string())
        .collect()
}

const POWER: [&str; 7] = [
    "power 1",
    "power 4",
    "power 16",
    "power 64",
    "power 256",
    "power 1024",
    "power 4096",
];
const LIGHTCUTS: [&str; 5] = [
    "lightcuts 0.005",
    "lightcuts 0.01",
    "lightcuts 0.02",
    "lightcuts 0.05",
    "lightcuts 0.1",
];

#[test]
fn bench_methods_runs_only_those_settings() {
    let dir = Dir::new();
    let out = dir.path("report");
    let o = tiny_bench(&out, &["--methods", "power,lightcuts"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let json = report_json(&out);
    // In the defaults' order, whatever the order asked.
    let expected: Vec<&str> = LIGHTCUTS.iter().chain(&POWER).copied().collect();
    assert_eq!(labels(&json[0]), expected);
    assert_eq!(json[0]["lightcuts_002_versus"][0]["method"], "power");
    assert_eq!(json[0]["lightcuts_002_versus"].as_array().unwrap().len(), 1);
    // The reference is rendered all the same.
    assert_eq!(json[0]["pixels"], 60);
    assert!(json[0]["brute_subset_seconds"].as_f64().unwrap() > 0.0);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(!md.contains("| mdlc"), "{md}");
    for row in json[0]["rows"].as_array().unwrap() {
        assert_eq!(row["runs"], 1, "{row}");
        assert_eq!(row["measured"].as_str().unwrap().len(), 10, "{row}");
    }

    // Repeated works like commas.
    let out2 = dir.path("repeated");
    let o = tiny_bench(&out2, &["--methods", "ward91", "--methods", "power"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(labels(&report_json(&out2)[0]).len(), 3 + 7);

    for bad in ["powr", "brute", ""] {
        let o = tiny_bench(&dir.path("bad"), &["--methods", bad]);
        assert_eq!(o.status.code(), Some(2), "{bad}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains("light-bvh") && e.contains("donikian06"),
            "{bad}: {e}"
        );
        assert!(!dir.path("bad").join("report.json").exists(), "{bad}");
    }
}

#[test]
fn bench_update_replaces_only_the_rows_measured() {
    let dir = Dir::new();
    let out = dir.path("report");
    // No report to update: refused before anything renders (so nothing is written).
    let o = tiny_bench(&out, &["--update", "--methods", "power"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("report.json"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("brute force on"), "{}", stderr(&o));
    assert!(!out.join("report.md").exists());

    let o = tiny_bench(&out, &["--methods", "power"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let first = report_json(&out);
    assert_eq!(labels(&first[0]), POWER);

    let o = tiny_bench(&out, &["--update", "--methods", "lightcuts"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let second = report_json(&out);
    assert_eq!(second.as_array().unwrap().len(), 1);
    let expected: Vec<&str> = LIGHTCUTS.iter().chain(&POWER).copied().collect();
    assert_eq!(labels(&second[0]), expected);
    // Power's rows as they were, to the last digit.
    assert_eq!(
        second[0]["rows"].as_array().unwrap()[5..],
        first[0]["rows"].as_array().unwrap()[..]
    );
    // The comparisons now have both.
    assert_eq!(second[0]["lightcuts_002_versus"][0]["method"], "power");
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("| lightcuts 0.02 |") && md.contains("| power 4096 |"),
        "{md}"
    );
    assert!(md.contains("Rows measured 20"), "{md}");

    // A second scene (the box under another folder's name) is added, the first kept.
    let other = dir.path("other-box");
    std::fs::create_dir(&other).unwrap();
    for f in ["scene.toml", "cornell-box.obj", "cornell-box.mtl"] {
        std::fs::copy(cornell_box().with_file_name(f), other.join(f)).unwrap();
    }
    let scene = other.join("scene.toml");
    let o = tiny_bench_of(&scene, &out, &["--methods", "ward91", "--update"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let third = report_json(&out);
    assert_eq!(third[0], second[0]);
    assert_eq!(third[1]["name"], "other-box");
    assert_eq!(
        labels(&third[1]),
        ["ward91 0.3", "ward91 0.1", "ward91 0.03"]
    );

    // Another frame size would mix figures that do not compare: refused before rendering.
    let o = lightcuts(&[
        "bench",
        cornell_box().to_str().unwrap(),
        "--pixels",
        "61",
        "--update",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("60 reference pixels"), "{}", stderr(&o));

    // --rewrite writes the Markdown again from the JSON alone.
    std::fs::remove_file(out.join("report.md")).unwrap();
    let o = lightcuts(&["bench", "--rewrite", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rewritten = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(rewritten.contains("## other-box") && rewritten.contains("| ward91 0.03 |"));
    assert_eq!(report_json(&out), third);
}

#[test]
fn bench_skips_a_per_tile_setting_predicted_over_skip_seconds() {
    let dir = Dir::new();
    let out = dir.path("report");
    let o = tiny_bench(
        &out,
        &[
            "--methods",
            "fernandez02,lightcuts",
            "--skip-seconds",
            "1e-9",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let json = report_json(&out);
    let rows = json[0]["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 5 + 4);
    for row in &rows[5..] {
        assert_eq!(row["skipped"], true, "{row}");
        assert_eq!(row["runs"], 0, "{row}");
        assert!(row["seconds"].as_f64().unwrap() > 0.0, "{row}");
        assert!(row.get("relative_rmse").is_none(), "{row}");
    }
    // The settings of more effort than a skipped one are not predicted again: they carry its
    // prediction.
    assert_eq!(rows[8]["seconds"], rows[5]["seconds"]);
    assert_eq!(rows[2]["skipped"], false);
    assert!(rows[2]["relative_rmse"].as_f64().unwrap() > 0.0);
    // Left out of the comparisons.
    assert_eq!(json[0]["lightcuts_002_versus"].as_array().unwrap().len(), 0);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("| fernandez02 4 | not run (predicted "), "{md}");
    let png = std::fs::read(out.join("cornell-box.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

#[test]
fn bench_does_not_repeat_a_first_run_over_max_seconds() {
    let dir = Dir::new();
    let out = dir.path("report");
    // donikian06 is never scaled from the pixels, so a tiny budget leaves one full-frame run.
    let o = tiny_bench(
        &out,
        &[
            "--methods",
            "donikian06",
            "--runs",
            "3",
            "--max-seconds",
            "1e-9",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let json = report_json(&out);
    for row in json[0]["rows"].as_array().unwrap() {
        assert_eq!(row["runs"], 1, "{row}");
        assert_eq!(row["skipped"], false, "{row}");
        assert!(row["relative_rmse"].as_f64().unwrap() > 0.0, "{row}");
    }
    // And without the budget, three.
    let o = tiny_bench(&out, &["--methods", "donikian06", "--runs", "3"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(report_json(&out)[0]["rows"][0]["runs"], 3);
}
