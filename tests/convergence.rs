//! Every method against brute force on tiny versions of the three generated scenes: the
//! Monte Carlo ones unbiased (their mean within four standard errors of brute force's) and
//! converging (sixteen times the samples, a quarter less error at least), ward91 exact when it
//! tests every light, lightcuts within its threshold in mean relative error.

mod common;

use common::Dir;
use lightcuts::cuts::CutSettings;
use lightcuts::generate::{NAMES, generate};
use lightcuts::image::{PixelSamples, compare};
use lightcuts::render::{Prepared, RenderOptions, Selection, render};
use lightcuts::scene::{Method, Scene, Settings};

/// A tiny version of `name` (a few hundred lights), rendered at 24 x 18.
fn tiny(name: &str) -> Prepared {
    let dir = Dir::new();
    let out = dir.path(name);
    generate(name, &out, 0.004).unwrap();
    let mut scene = Scene::load(&out.join("scene.toml")).unwrap();
    (scene.film.width, scene.film.height) = (24, 18);
    Prepared::new(scene, 1).unwrap()
}

fn pixels(
    p: &Prepared,
    method: Method,
    samples: u32,
    cut: CutSettings,
    fraction: f32,
) -> PixelSamples {
    let mut settings = Settings {
        method,
        ..Settings::default()
    };
    settings.threshold.flag(Some(cut.threshold));
    settings.max_cut.flag(Some(cut.max_cut as i64));
    settings.samples.flag(Some(samples as i64));
    settings.ward_fraction.flag(Some(fraction));
    let options = RenderOptions {
        threads: 2,
        ..RenderOptions::new(settings.resolve().unwrap(), Selection::Full)
    };
    render(p, &options).unwrap().pixels.into_samples()
}

/// Mean over pixels of the luminance difference test - reference, and its standard error
/// (pixels are independent samples of the Monte Carlo error).
fn bias(reference: &PixelSamples, test: &PixelSamples) -> (f64, f64) {
    let lum = |c: [f32; 3]| 0.2126 * c[0] as f64 + 0.7152 * c[1] as f64 + 0.0722 * c[2] as f64;
    let d: Vec<f64> = reference
        .pixels
        .iter()
        .zip(&test.pixels)
        .map(|(r, t)| lum(t.2) - lum(r.2))
        .collect();
    let n = d.len() as f64;
    let mean = d.iter().sum::<f64>() / n;
    let var = d.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

#[test]
fn every_method_converges_to_brute_force_on_the_generated_scenes() {
    let default = CutSettings::default();
    for name in NAMES {
        let p = tiny(name);
        let reference = pixels(&p, Method::Brute, 1, default, 0.1);
        let mean: f64 = reference
            .pixels
            .iter()
            .map(|x| x.2.iter().map(|&c| c as f64).sum::<f64>())
            .sum::<f64>();
        assert!(mean > 0.0, "{name}: a black reference proves nothing");
        for method in [Method::Power, Method::LightBvh, Method::Swz94] {
            let coarse = pixels(&p, method, 64, default, 0.1);
            let fine = pixels(&p, method, 1024, default, 0.1);
            let (e64, e1024) = (
                compare(&reference, &coarse, 0.02).unwrap().relative_rmse,
                compare(&reference, &fine, 0.02).unwrap().relative_rmse,
            );
            assert!(
                e1024 < 0.75 * e64,
                "{name} {method:?}: RMSE {e64} at 64, {e1024} at 1024"
            );
            let (m, se) = bias(&reference, &fine);
            assert!(
                m.abs() <= 4.0 * se,
                "{name} {method:?}: mean difference {m} (standard error {se})"
            );
        }
        // Ward's method testing every light is brute force.
        let ward = compare(
            &reference,
            &pixels(&p, Method::Ward91, 1, default, 0.0),
            0.02,
        )
        .unwrap();
        assert!(
            ward.max_relative_error < 1e-4,
            "{name}: ward91 0: {}",
            ward.max_relative_error
        );
        // Lightcuts bounds each cluster's error by 2% of its pixel; a pixel's error is the sum
        // of its clusters' and is not bounded by 2% (issue 3). What holds: the mean relative
        // error is under the threshold (measured 1.0% kitchen, 0.03% tableau, 1.8% grand
        // hall; RMSE 1.4%, 0.13%, 2.3%).
        let lc = compare(
            &reference,
            &pixels(&p, Method::Lightcuts, 1, default, 0.1),
            0.02,
        )
        .unwrap();
        assert!(
            lc.mean_relative_error < 0.02,
            "{name}: lightcuts mean relative error {} (RMSE {})",
            lc.mean_relative_error,
            lc.relative_rmse
        );
    }
}
