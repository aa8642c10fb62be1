//! Participating media: single scattering from an omni light in a fog box against numerical
//! quadrature of its integral along every eye ray, a medium of zeros changes nothing, and
//! bad `[medium]` keys are named.

mod common;

use common::{Dir, FLOOR_OBJ, floor_scene, full_frame_pixels, render_fails, run};
use glam::{Vec2, Vec3};
use lightcuts::cuts::CutSettings;
use lightcuts::image::Image;
use lightcuts::render::{Pixels, Prepared, Selection};
use lightcuts::scene::{Method, Scene};

const SIGMA_A: [f32; 3] = [0.05, 0.1, 0.2];
const SIGMA_S: [f32; 3] = [0.2, 0.3, 0.4];
const LIGHT: [f32; 3] = [2.0, 1.0, -3.0];
const INTENSITY: [f32; 3] = [10.0, 20.0, 30.0];
/// The fog box; the camera at the origin is inside it, the light too.
const BOX: ([f32; 3], [f32; 3]) = ([-5.0, -5.0, -10.0], [5.0, 5.0, 5.0]);

/// A camera inside the fog, looking down -z, one omni light off the view axis, no surface.
fn fog_scene(placement: &str, gather_points: u32) -> String {
    let t = |v: [f32; 3]| format!("[{}, {}, {}]", v[0], v[1], v[2]);
    format!(
        "[film]\nwidth = 16\nheight = 12\n\n\
         [camera]\nposition = [0.0, 0.0, 0.0]\nlook_at = [0.0, 0.0, -1.0]\nfov_y_deg = 70.0\n\n\
         [[light]]\ntype = \"point\"\nposition = {}\nintensity = {}\n\n\
         [medium]\nsigma_a = {}\nsigma_s = {}\nbounds = [{}, {}]\ngather_points = {gather_points}\nplacement = \"{placement}\"\n",
        t(LIGHT),
        t(INTENSITY),
        t(SIGMA_A),
        t(SIGMA_S),
        t(BOX.0),
        t(BOX.1)
    )
}

/// The single-scattering integral along the eye ray `o + t d` through the box (the light
/// and the eye inside it, no surface): the integral over t of sigma_s / (4 pi) I / r^2
/// exp(-sigma_t (t + r)), r the distance from the point to the light, by composite Simpson
/// on 20,000 intervals, each half of the segment on either side of the point nearest the
/// light integrated separately (the integrand peaks there).
fn quadrature(o: Vec3, d: Vec3) -> Vec3 {
    let (sa, ss, light, intensity) = (
        Vec3::from(SIGMA_A),
        Vec3::from(SIGMA_S),
        Vec3::from(LIGHT),
        Vec3::from(INTENSITY),
    );
    let st = sa + ss;
    let (lo, hi) = (Vec3::from(BOX.0), Vec3::from(BOX.1));
    let exit = ((lo - o) / d).max((hi - o) / d).min_element() as f64;
    let f = |t: f64| -> [f64; 3] {
        let x = o + d * t as f32;
        let r2 = (light - x).length_squared() as f64;
        let r = r2.sqrt();
        std::array::from_fn(|c| {
            ss[c] as f64 / (4.0 * std::f64::consts::PI) * intensity[c] as f64 / r2
                * (-(st[c] as f64) * (t + r)).exp()
        })
    };
    let simpson = |a: f64, b: f64, n: usize| -> [f64; 3] {
        let h = (b - a) / n as f64;
        let mut sum = [0.0f64; 3];
        for i in 0..=n {
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            let v = f(a + h * i as f64);
            for c in 0..3 {
                sum[c] += w * v[c];
            }
        }
        sum.map(|s| s * h / 3.0)
    };
    let nearest = ((light - o).dot(d) as f64).clamp(0.0, exit);
    let (a, b) = (
        simpson(0.0, nearest, 10_000),
        simpson(nearest, exit, 10_000),
    );
    Vec3::new(
        (a[0] + b[0]) as f32,
        (a[1] + b[1]) as f32,
        (a[2] + b[2]) as f32,
    )
}

fn full(prepared: &Prepared, method: Method, cut: CutSettings) -> Image {
    match run(prepared, method, Selection::Full, cut).pixels {
        Pixels::Image(image) => image,
        Pixels::Samples(_) => panic!("a full frame gives an image"),
    }
}

#[test]
fn single_scattering_matches_quadrature_along_every_eye_ray() {
    let cut = CutSettings {
        threshold: 0.02,
        max_cut: 1000,
    };
    for placement in ["transmittance", "distance"] {
        // Relative RMS error over pixels and channels, and the worst pixel's, by method.
        let errors = |gather_points: u32| {
            let dir = Dir::new();
            let path = dir.write("scene.toml", fog_scene(placement, gather_points));
            let prepared = Prepared::new(Scene::load(&path).unwrap(), 2).unwrap();
            let camera = prepared.scene.camera();
            let exact: Vec<Vec3> = (0..12)
                .flat_map(|y| (0..16).map(move |x| (x, y)))
                .map(|(x, y)| {
                    let ray = camera.ray(Vec2::new(x as f32 + 0.5, y as f32 + 0.5));
                    quadrature(ray.origin, ray.dir)
                })
                .collect();
            [
                Method::Brute,
                Method::Lightcuts,
                Method::Mdlc,
                Method::LightBvh,
            ]
            .map(|method| {
                let image = full(&prepared, method, cut);
                let (mut worst, mut squares) = (0.0f64, 0.0f64);
                for (px, e) in image.pixels.iter().zip(&exact) {
                    for c in 0..3 {
                        let r = ((px[c] - e[c]) / e[c]) as f64;
                        worst = worst.max(r.abs());
                        squares += r * r;
                    }
                }
                (method, (squares / (3 * exact.len()) as f64).sqrt(), worst)
            })
        };
        // Jittered strata of a smooth integrand: the estimate converges to the quadrature
        // (measured: 64 points 0.6% RMS (transmittance) and 1.1% (distance), 512 points
        // 0.05% and 0.03%; the worst pixels are those passing nearest the light, where
        // 1 / r^2 peaks). Unbiased: eight times the points take the error down at least
        // fourfold, and at 512 it is small. light-bvh draws the one light at every
        // scattering point only if its importance there, which has no surface cosine, is
        // positive.
        let (coarse, fine) = (errors(64), errors(512));
        for ((method, rms64, _), (_, rms512, worst512)) in coarse.into_iter().zip(fine) {
            assert!(
                rms512 < rms64 / 4.0 && rms512 < 1e-3 && worst512 < 1e-2,
                "{placement}, {method:?}: relative RMS {rms64} at 64 points, {rms512} at 512 (worst pixel {worst512})"
            );
        }
    }
}

#[test]
fn a_medium_of_zeros_is_no_medium_bit_for_bit() {
    let dir = Dir::new();
    dir.write("floor.obj", FLOOR_OBJ);
    let light = "[[light]]\ntype = \"point\"\nposition = [100.0, 300.0, 0.0]\nintensity = [1e5, 1e5, 1e5]\n";
    let render_with = |extra: &str| {
        let path = dir.write("scene.toml", floor_scene(12, 8, &format!("{light}{extra}")));
        let prepared = Prepared::new(Scene::load(&path).unwrap(), 2).unwrap();
        [Method::Brute, Method::Lightcuts, Method::Mdlc]
            .map(|m| full(&prepared, m, CutSettings::default()).pixels)
    };
    let plain = render_with("");
    let zeros = render_with(
        "\n[medium]\nsigma_a = [0.0, 0.0, 0.0]\nsigma_s = [0.0, 0.0, 0.0]\nbounds = [[-1e3, -1.0, -1e3], [1e3, 900.0, 1e3]]\n",
    );
    assert_eq!(plain, zeros);
    // And a thin absorbing fog darkens every floor pixel by exactly its transmittance from
    // the light to the floor and on to the eye (one light: every method is exact here).
    let sigma = 1e-4f32;
    let thin = render_with(&format!(
        "\n[medium]\nsigma_a = [{sigma}, {sigma}, {sigma}]\nsigma_s = [0.0, 0.0, 0.0]\nbounds = [[-1e3, -1.0, -1e3], [1e3, 900.0, 1e3]]\n"
    ));
    let path = dir.write("scene.toml", floor_scene(12, 8, light));
    let camera = Scene::load(&path).unwrap().camera();
    for (a, b) in thin.iter().zip(&plain) {
        for (i, (pa, pb)) in a.iter().zip(b).enumerate() {
            let ray = camera.ray(Vec2::new((i % 12) as f32 + 0.5, (i / 12) as f32 + 0.5));
            let floor = ray.origin + ray.dir * (-ray.origin.y / ray.dir.y);
            let path =
                (floor - ray.origin).length() + (Vec3::new(100.0, 300.0, 0.0) - floor).length();
            let expected = (-sigma * path).exp();
            let ratio = pa[0] / pb[0];
            assert!(
                (ratio - expected).abs() < 1e-4,
                "pixel {i}: {ratio} against {expected}"
            );
        }
    }
}

#[test]
fn fog_gives_the_same_bits_on_one_and_two_threads() {
    let dir = Dir::new();
    let path = dir.write("scene.toml", fog_scene("transmittance", 16));
    let prepared = Prepared::new(Scene::load(&path).unwrap(), 2).unwrap();
    for method in [Method::Brute, Method::Lightcuts, Method::Mdlc] {
        let with = |threads| full_frame_pixels(&prepared, method, threads);
        assert_eq!(with(1), with(2), "{method:?}");
    }
}

#[test]
fn bad_medium_keys_are_named() {
    let dir = Dir::new();
    let base = fog_scene("transmittance", 16);
    let out = dir.path("out.exr");
    for (from, to, key) in [
        (
            "sigma_a = [0.05, 0.1, 0.2]",
            "sigma_a = [-0.05, 0.1, 0.2]",
            "sigma_a",
        ),
        (
            "sigma_s = [0.2, 0.3, 0.4]",
            "sigma_s = [nan, 0.3, 0.4]",
            "sigma_s",
        ),
        (
            "sigma_s = [0.2, 0.3, 0.4]",
            "sigma_s = [inf, 0.3, 0.4]",
            "sigma_s",
        ),
        (
            "sigma_s = [0.2, 0.3, 0.4]",
            "sigma_s = [0.2, 0.3]",
            "3 numbers",
        ),
        (
            "bounds = [[-5, -5, -10], [5, 5, 5]]",
            "bounds = [[5, 5, 5], [-5, -5, -10]]",
            "bounds",
        ),
        (
            "bounds = [[-5, -5, -10], [5, 5, 5]]",
            "bounds = [[-5, 0, -10], [5, 0, 5]]",
            "bounds",
        ),
        (
            "bounds = [[-5, -5, -10], [5, 5, 5]]",
            "bounds = [[-5, -5, -10]]",
            "bounds",
        ),
        (
            "bounds = [[-5, -5, -10], [5, 5, 5]]",
            "bounds = [[-5, -5, -10], [5, nan, 5]]",
            "bounds",
        ),
        ("gather_points = 16", "gather_points = 0", "gather_points"),
        (
            "gather_points = 16",
            "gather_points = 100000",
            "gather_points",
        ),
        (
            "placement = \"transmittance\"",
            "placement = \"density\"",
            "density",
        ),
    ] {
        assert!(base.contains(from), "{from}");
        let path = dir.write("scene.toml", base.replace(from, to));
        let err = render_fails(&path, &out, &[]);
        assert!(
            err.contains("scene.toml:") && err.contains(key),
            "{to}: {err}"
        );
    }
    // The region baselines trace eye rays of their own, without the medium.
    let path = dir.write("scene.toml", &base);
    for method in ["swz94", "fernandez02", "donikian06"] {
        let err = render_fails(&path, &out, &["--method", method]);
        assert!(err.contains(method) && err.contains("medium"), "{err}");
    }
}
