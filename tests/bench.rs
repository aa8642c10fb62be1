//! `lightcuts bench`: the report's files, and its bad input.

mod common;

use common::{Dir, cornell_box, lightcuts, stderr};

#[test]
fn bench_writes_the_table_the_json_and_a_plot() {
    let dir = Dir::new();
    let out = dir.path("report");
    let o = lightcuts(&[
        "bench",
        cornell_box().to_str().unwrap(),
        "--pixels",
        "60",
        "--runs",
        "1",
        "--width",
        "24",
        "--height",
        "18",
        "--out",
        out.to_str().unwrap(),
    ]);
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
