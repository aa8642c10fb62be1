//! The baselines against the exact `brute` integrator, on the Cornell box (4608 area-light
//! samples) and on a room with 3000 omni and oriented lights among pillars: the Monte Carlo
//! methods (power, light-bvh, swz94) are unbiased and converge at the Monte Carlo rate, ward91
//! with fraction 0 is brute force, light-bvh's descent probabilities sum to 1 and reach every
//! light that can contribute, every method gives the same bits with one and two threads, and
//! bad settings are usage errors.

mod common;

use common::{Dir, cornell, cornell_box, lightcuts, room, stderr};
use glam::Vec2;
use lightcuts::image::{PixelSamples, compare};
use lightcuts::lighttree::BvhLightSampler;
use lightcuts::render::{Prepared, RenderOptions, RenderOutput, Selection, ShadingPoint, render};
use lightcuts::scene::{Method, Settings};

/// Renders every pixel of `prepared` by `method` with `settings`' values on two threads.
fn run(prepared: &Prepared, method: Method, settings: Settings, seed: u64) -> RenderOutput {
    let settings = Settings { method, ..settings };
    let options = RenderOptions {
        seed,
        threads: 2,
        ..RenderOptions::new(settings.resolve().expect("valid settings"), Selection::Full)
    };
    render(prepared, &options).expect("render")
}

/// The default settings but `n` samples.
fn samples(n: u32) -> Settings {
    let mut s = Settings::default();
    s.samples.flag(Some(n as i64));
    s
}

fn lum(c: [f32; 3]) -> f64 {
    lightcuts::color::luminance(glam::Vec3::from(c)) as f64
}

/// The mean over pixels of the luminance difference of `test` from `reference`, in standard
/// errors of that mean (estimated from the spread of the differences: the pixels' estimates
/// are independent, each keyed by its own pixel).
fn bias_in_standard_errors(reference: &PixelSamples, test: &PixelSamples) -> f64 {
    let d: Vec<f64> = reference
        .pixels
        .iter()
        .zip(&test.pixels)
        .map(|(r, t)| {
            assert_eq!((r.0, r.1), (t.0, t.1));
            lum(t.2) - lum(r.2)
        })
        .collect();
    let n = d.len() as f64;
    let mean = d.iter().sum::<f64>() / n;
    let var = d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    let se = (var / n).sqrt();
    if se == 0.0 { 0.0 } else { mean / se }
}

/// Renders `method` at `n` and `4n` samples and checks it against `reference`: the mean over
/// pixels within 4 standard errors of the reference's at both counts, the relative RMSE at
/// `n` below `bound`, and quadrupling the samples shrinking it by a factor in `speedup`.
fn converges(
    name: &str,
    prepared: &Prepared,
    reference: &PixelSamples,
    method: Method,
    n: u32,
    bound: f64,
    speedup: std::ops::RangeInclusive<f64>,
) -> (f64, f64) {
    let mut rmse = [0.0; 2];
    for (i, count) in [n, 4 * n].into_iter().enumerate() {
        let test = run(prepared, method, samples(count), 1)
            .pixels
            .into_samples();
        let z = bias_in_standard_errors(reference, &test);
        rmse[i] = compare(reference, &test, 0.02).unwrap().relative_rmse;
        eprintln!(
            "{name} {}: {count} samples, relative RMSE {:.5}, mean off by {z:+.2} standard errors",
            method.name(),
            rmse[i]
        );
        assert!(
            z.abs() < 4.0,
            "{name} {}: mean {z:.2} standard errors from brute",
            method.name()
        );
    }
    let ratio = rmse[0] / rmse[1];
    assert!(
        rmse[0] < bound,
        "{name} {}: relative RMSE {} at {n} samples over {bound}",
        method.name(),
        rmse[0]
    );
    assert!(
        speedup.contains(&ratio),
        "{name} {}: 4x the samples divided the RMSE by {ratio:.2}, not within {speedup:?}",
        method.name()
    );
    (rmse[0], rmse[1])
}

#[test]
fn monte_carlo_methods_converge_to_brute_force() {
    let scenes = [
        ("Cornell box 24x18", cornell(24, 18)),
        ("room, 3000 lights, 32x24", room(32, 24, 3000)),
    ];
    for (name, prepared) in &scenes {
        let reference = run(prepared, Method::Brute, samples(1), 1)
            .pixels
            .into_samples();
        // Quadrupling the samples halves the RMSE at the Monte Carlo rate; the draws'
        // stratification can do better, up to a factor 4 where the integrand is a sum of
        // steps (visibility) and 8 where it is smooth. Measured: 2.5 to 3.1.
        for method in [Method::Power, Method::LightBvh] {
            converges(name, prepared, &reference, method, 1024, 0.1, 1.6..=5.0);
        }
        // swz94's samples also set its importance threshold (a share of 1 / N): at 4N more
        // lights are summed exactly, so the RMSE falls faster (measured 1.8 and 5.3).
        converges(
            name,
            prepared,
            &reference,
            Method::Swz94,
            1024,
            0.1,
            1.6..=f64::INFINITY,
        );
    }
}

#[test]
fn ward91_with_fraction_zero_is_brute_force_and_with_a_tenth_close_to_it() {
    for prepared in [cornell(24, 18), room(32, 24, 3000)] {
        let brute = run(&prepared, Method::Brute, samples(1), 1);
        let fraction = |f: f32| {
            let mut s = Settings::default();
            s.ward_fraction.flag(Some(f));
            s
        };
        let exact = run(&prepared, Method::Ward91, fraction(0.0), 1);
        let tenth = run(&prepared, Method::Ward91, fraction(0.1), 1);
        let (b_rays, e_rays, t_rays) = (
            brute.counters.shadow_rays,
            exact.counters.shadow_rays,
            tenth.counters.shadow_rays,
        );
        let b = brute.pixels.into_samples();
        let e = compare(&b, &exact.pixels.into_samples(), 0.02).unwrap();
        let t = compare(&b, &tenth.pixels.into_samples(), 0.02).unwrap();
        eprintln!(
            "ward91: fraction 0 max relative error {:.2e} ({e_rays} shadow rays, brute {b_rays}); \
             fraction 0.1 relative RMSE {:.4}, mean {:.4} ({t_rays} shadow rays)",
            e.max_relative_error, t.relative_rmse, t.mean_relative_error
        );
        // The same terms summed in another order: float rounding only.
        assert!(e.max_relative_error < 1e-4, "{}", e.max_relative_error);
        assert_eq!(e_rays, b_rays, "fraction 0 tests every light");
        assert!(t_rays < e_rays);
        // The untested tenth is estimated, not dropped: the error is a fraction of it.
        assert!(t.mean_relative_error < 0.02, "{}", t.mean_relative_error);
        assert!(t.relative_rmse < 0.1, "{}", t.relative_rmse);
    }
}

#[test]
fn light_bvh_reaches_every_contributing_light_with_probabilities_summing_to_one() {
    for prepared in [cornell(24, 18), room(32, 24, 3000)] {
        let bvh = BvhLightSampler::new(prepared.trees());
        let camera = prepared.scene.camera();
        let mut points = 0;
        for (x, y) in [
            (3.5, 4.5),
            (12.0, 9.0),
            (20.5, 15.5),
            (6.0, 16.0),
            (22.0, 2.0),
        ] {
            let ray = camera.ray(Vec2::new(x, y));
            let Some(hit) = prepared.rays.intersect(&ray) else {
                continue;
            };
            points += 1;
            let sp = ShadingPoint::new(&prepared.scene, &ray, &hit);
            let (reached, dead) = bvh.at(sp.p, sp.n).light_probabilities();
            let total: f64 = reached.iter().map(|l| l.p).sum::<f64>() + dead;
            assert!((total - 1.0).abs() < 1e-9, "probabilities sum to {total}");
            let mut p = vec![0.0f64; prepared.lights.len()];
            let offset = |kind| match kind {
                lightcuts::lighttree::LightKind::Omni => 0,
                lightcuts::lighttree::LightKind::Oriented => prepared.lights.omni.len(),
                lightcuts::lighttree::LightKind::Directional => {
                    prepared.lights.omni.len() + prepared.lights.oriented.len()
                }
            };
            for l in &reached {
                p[offset(l.kind) + l.index as usize] += l.p;
            }
            let mut contributing = 0;
            for (flat, &q) in p.iter().enumerate() {
                let (kind, index) = prepared.lights.locate(flat as u32);
                if sp.term(&prepared.lights, kind, index).is_some() {
                    contributing += 1;
                    assert!(q > 0.0, "light {flat} can contribute but is never drawn");
                }
            }
            eprintln!(
                "light-bvh at ({x}, {y}): {contributing} contributing lights, {} reachable, dead ends {dead:.2e}",
                reached.len()
            );
            assert!(contributing > 0, "the point is lit");
        }
        assert!(points >= 3);
    }
}

#[test]
fn every_baseline_gives_the_same_bits_with_one_and_two_threads() {
    let dir = Dir::new();
    let scene = cornell_box();
    for method in ["power", "light-bvh", "ward91", "swz94"] {
        let mut images = Vec::new();
        for threads in ["1", "2"] {
            let out = dir.path(&format!("{method}{threads}.exr"));
            let stats = dir.path(&format!("{method}{threads}.json"));
            let o = lightcuts(&[
                "render",
                scene.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
                "--method",
                method,
                "--width",
                "40",
                "--height",
                "30",
                "--spp",
                "2",
                "--samples",
                "8",
                "--threads",
                threads,
                "--stats",
                stats.to_str().unwrap(),
                "--quiet",
            ]);
            assert!(o.status.success(), "{method}: {}", stderr(&o));
            let json: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();
            assert_eq!(json["method"], method);
            assert_eq!(json["samples"], 8);
            images.push(lightcuts::image::read_exr(&out).unwrap().pixels);
        }
        let bits = |p: &[[f32; 3]]| p.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&images[0]), bits(&images[1]), "{method}");
        assert!(
            images[0].iter().flatten().any(|&x| x > 0.0),
            "{method} renders light"
        );
    }
}

#[test]
fn bad_samples_fractions_and_methods_are_usage_errors() {
    let dir = Dir::new();
    dir.write("floor.obj", common::FLOOR_OBJ);
    let out = dir.path("out.exr");
    let fails = |args: &[&str]| {
        let o = lightcuts(args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        err
    };
    for (value, key) in [
        ("samples = 0", "samples"),
        ("samples = -4", "samples"),
        ("ward_fraction = 1.5", "ward_fraction"),
        ("ward_fraction = -0.1", "ward_fraction"),
        ("method = \"nosuch\"", "nosuch"),
    ] {
        let path = dir.write(
            "scene.toml",
            common::floor_scene(8, 6, &format!("[render]\n{value}\n")),
        );
        let s = path.to_str().unwrap();
        let err = fails(&["render", s, "-o", out.to_str().unwrap(), "--quiet"]);
        // Line 21 of the generated file holds the value.
        assert!(
            err.contains(&format!("{s}:21:")) && err.contains(key),
            "{value}: {err}"
        );
    }
    let path = dir.write("scene.toml", common::floor_scene(8, 6, ""));
    let s = path.to_str().unwrap();
    let o = out.to_str().unwrap();
    let err = fails(&["render", s, "-o", o, "--samples", "0"]);
    assert!(err.contains("--samples must be at least 1"), "{err}");
    let err = fails(&["render", s, "-o", o, "--ward-fraction", "2"]);
    assert!(err.contains("--ward-fraction"), "{err}");
    let err = fails(&["render", s, "-o", o, "--method", "nosuch"]);
    assert!(
        err.contains("nosuch") && err.contains("light-bvh") && err.contains("swz94"),
        "{err}"
    );
}
