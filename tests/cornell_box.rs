//! The Cornell box: area-light energy, convergence in the number of area-light samples,
//! determinism across thread counts, and the statistics file.

mod common;

use common::{Dir, cornell_box, lightcuts, run, stderr};
use lightcuts::cuts::CutSettings;
use lightcuts::image::{compare, read_exr, read_samples};
use lightcuts::render::{Prepared, Selection};
use lightcuts::scene::{Method, Scene};

#[test]
fn area_light_samples_carry_exactly_the_emitted_intensity() {
    // The light is the 130 x 105 mm quad of radiance (17, 12, 4): sum(Le * A) in closed form.
    let want = [17.0 * 13650.0, 12.0 * 13650.0, 4.0 * 13650.0];
    for samples in [1, 7, 4608, 65536] {
        let mut scene = Scene::load(&cornell_box()).unwrap();
        scene.area_light_samples = samples;
        let prepared = Prepared::new(scene, 1).unwrap();
        assert_eq!(prepared.lights.oriented.len(), samples as usize);
        for (c, want) in want.iter().enumerate() {
            let got: f64 = prepared
                .lights
                .oriented
                .iter()
                .map(|l| l.intensity[c] as f64)
                .sum();
            assert!(
                (got - want).abs() <= 1e-5 * want,
                "{samples} samples, channel {c}: {got} vs {want}"
            );
        }
    }
}

fn render_subset(samples: u32, pixels: usize) -> lightcuts::image::PixelSamples {
    let mut scene = Scene::load(&cornell_box()).unwrap();
    scene.area_light_samples = samples;
    let prepared = Prepared::new(scene, 2).unwrap();
    run(
        &prepared,
        Method::Brute,
        Selection::Subset(pixels),
        CutSettings::default(),
    )
    .pixels
    .into_samples()
}

#[test]
fn four_thousand_samples_are_within_one_percent_of_sixty_five_thousand() {
    let reference = render_subset(65536, 1500);
    let test = render_subset(4608, 1500);
    let c = compare(&reference, &test, 0.02).unwrap();
    assert_eq!(c.pixels, 1500);
    assert!(c.relative_rmse < 0.01, "relative RMSE {}", c.relative_rmse);
    // And the comparison can tell: 16 samples are visibly off.
    let coarse = compare(&reference, &render_subset(16, 1500), 0.02).unwrap();
    assert!(
        coarse.relative_rmse > 0.01,
        "16 samples: relative RMSE {}",
        coarse.relative_rmse
    );
}

#[test]
fn one_thread_and_two_threads_give_the_same_bits() {
    let dir = Dir::new();
    let scene = cornell_box();
    let mut outputs = Vec::new();
    for threads in ["1", "2"] {
        let exr = dir.path(&format!("t{threads}.exr"));
        let sparse = dir.path(&format!("t{threads}.sparse"));
        let common = [
            "--width",
            "80",
            "--height",
            "60",
            "--spp",
            "3",
            "--threads",
            threads,
            "--quiet",
            "--seed",
            "5",
        ];
        let o = lightcuts(
            &[
                &[
                    "render",
                    scene.to_str().unwrap(),
                    "-o",
                    exr.to_str().unwrap(),
                ][..],
                &common[..],
            ]
            .concat(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let o = lightcuts(
            &[
                &[
                    "render",
                    scene.to_str().unwrap(),
                    "-o",
                    sparse.to_str().unwrap(),
                    "--pixels",
                    "300",
                ][..],
                &common[..],
            ]
            .concat(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        outputs.push((read_exr(&exr).unwrap(), read_samples(&sparse).unwrap()));
    }
    let bits = |p: &[[f32; 3]]| p.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&outputs[0].0.pixels), bits(&outputs[1].0.pixels));
    assert_eq!(outputs[0].1, outputs[1].1);
    assert!(
        outputs[0].0.pixels.iter().flatten().any(|&x| x > 0.0),
        "the image is not black"
    );
    // The subset pixels are the same pixels of the full image: the seed keys each pixel.
    for &(x, y, c) in &outputs[0].1.pixels {
        assert_eq!(outputs[0].0.pixels[(y * 80 + x) as usize], c);
    }
}

#[test]
fn crop_matches_the_full_frame_and_stats_are_complete() {
    let dir = Dir::new();
    let scene = cornell_box();
    let full = dir.path("full.exr");
    let crop = dir.path("crop.exr");
    let stats = dir.path("stats.json");
    let o = lightcuts(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        full.to_str().unwrap(),
        "--width",
        "64",
        "--height",
        "48",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = lightcuts(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        crop.to_str().unwrap(),
        "--width",
        "64",
        "--height",
        "48",
        "--quiet",
        "--crop",
        "10,5,30,25",
        "--stats",
        stats.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (full, crop) = (read_exr(&full).unwrap(), read_exr(&crop).unwrap());
    assert_eq!(
        (crop.x0, crop.y0, crop.width, crop.height, crop.frame_width),
        (10, 5, 20, 20, 64)
    );
    for y in 0..20 {
        for x in 0..20 {
            assert_eq!(crop.pixels[y * 20 + x], full.pixels[(y + 5) * 64 + x + 10]);
        }
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();
    assert_eq!(json["method"], "brute");
    assert_eq!(
        (json["width"].as_u64(), json["height"].as_u64()),
        (Some(64), Some(48))
    );
    assert_eq!(json["lights"]["oriented"], 4608);
    assert_eq!(
        (
            json["lights"]["omni"].as_u64(),
            json["lights"]["directional"].as_u64()
        ),
        (Some(0), Some(0))
    );
    assert_eq!(json["eye_rays"], 400);
    let (eye, shadow) = (
        json["eye_rays"].as_f64().unwrap(),
        json["shadow_rays"].as_f64().unwrap(),
    );
    assert!(shadow > 0.0 && shadow <= eye * 4608.0);
    assert_eq!(
        json["shadow_rays_per_eye_ray"].as_f64().unwrap(),
        shadow / eye
    );
    for key in ["load", "lights", "render", "total"] {
        assert!(
            json["seconds"][key].as_f64().unwrap() >= 0.0,
            "seconds.{key}"
        );
    }
}

#[test]
fn lightcuts_statistics_and_pictures() {
    let dir = Dir::new();
    let scene = cornell_box();
    let (exr, stats, cuts, brute, heat) = (
        dir.path("lc.exr"),
        dir.path("lc.json"),
        dir.path("cut.png"),
        dir.path("b.exr"),
        dir.path("heat.png"),
    );
    let size = ["--width", "48", "--height", "36", "--quiet"];
    let o = lightcuts(
        &[
            &[
                "render",
                scene.to_str().unwrap(),
                "-o",
                exr.to_str().unwrap(),
                "--method",
                "lightcuts",
                "--stats",
                stats.to_str().unwrap(),
                "--aov",
                &format!("cut-size={}", cuts.display()),
                "--max-cut",
                "500",
            ][..],
            &size[..],
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();
    assert_eq!(json["method"], "lightcuts");
    assert_eq!(json["trees"]["oriented"], 2 * 4608 - 1);
    assert_eq!(
        (
            json["trees"]["omni"].as_u64(),
            json["trees"]["directional"].as_u64()
        ),
        (Some(0), Some(0))
    );
    let avg = json["avg_cut_size"].as_f64().unwrap();
    let max = json["max_cut_size"].as_u64().unwrap();
    assert!(
        avg >= 1.0 && avg <= max as f64 && max <= 500,
        "avg {avg} max {max}"
    );
    assert!(
        json["nodes_visited_per_eye_ray"].as_f64().unwrap()
            >= json["shadow_rays_per_eye_ray"].as_f64().unwrap()
    );
    assert!(json["seconds"]["tree"].as_f64().unwrap() > 0.0);
    let at_max = json["fraction_at_max_cut"].as_f64().unwrap();
    assert!(
        (0.0..=1.0).contains(&at_max),
        "fraction at max_cut {at_max}"
    );
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&cuts).unwrap()));
    let info = decoder.read_info().unwrap().info().clone();
    assert!(
        info.width > 48 && info.height >= 36,
        "the picture holds the image and its scale"
    );

    // Brute force builds no tree, and the heatmap of lightcuts against it is written.
    let o = lightcuts(
        &[
            &[
                "render",
                scene.to_str().unwrap(),
                "-o",
                brute.to_str().unwrap(),
                "--stats",
                stats.to_str().unwrap(),
            ][..],
            &size[..],
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();
    assert_eq!(json["trees"]["oriented"], 0);
    assert_eq!(json["seconds"]["tree"], 0.0);
    let o = lightcuts(&[
        "compare",
        brute.to_str().unwrap(),
        exr.to_str().unwrap(),
        "--heatmap",
        heat.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(heat.is_file());
}
