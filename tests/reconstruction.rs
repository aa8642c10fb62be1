//! Reconstruction cuts (Walter et al. 2005, section 5) against Lightcuts and brute force.

mod common;

use common::{cornell, full_frame_pixels, room, run};
use lightcuts::cuts::CutSettings;
use lightcuts::image::compare;
use lightcuts::render::{
    Counters, Integrator, Lightcuts, PixelKey, Prepared, Reconstruction, Selection, ShadingPoint,
    eye_rays,
};
use lightcuts::scene::{Method, MethodSettings};

const DEFAULT: CutSettings = CutSettings {
    threshold: 0.02,
    max_cut: 1000,
};

fn with_spp(mut prepared: Prepared, spp: u32) -> Prepared {
    prepared.scene.film.spp = spp;
    prepared
}

/// Every eye ray's shading point in the frame, shaded by both integrators: where the
/// reconstruction did not interpolate, it must be the Lightcut to the bit.
#[test]
fn reconstruction_is_the_lightcut_where_it_does_not_interpolate() {
    let prepared = with_spp(cornell(48, 36), 4);
    let lightcuts = || {
        Lightcuts::new(
            &prepared.lights,
            prepared.trees(),
            &prepared.rays,
            DEFAULT,
            Default::default(),
        )
    };
    let reconstruction = Reconstruction::new(
        lightcuts(),
        &prepared.scene,
        &prepared.rays,
        prepared.scene.camera(),
        4,
    );
    let plain = lightcuts();
    let film = prepared.scene.film;
    let camera = prepared.scene.camera();
    let (mut same, mut interpolated, mut differ) = (0, 0, 0);
    for y in 0..film.height {
        for x in 0..film.width {
            let pixel = PixelKey {
                x,
                y,
                pixel: (y * film.width + x) as u64,
            };
            for eye in eye_rays(&camera, film.width, film.spp, 1, (x, y), false) {
                let Some(hit) = prepared.rays.intersect(&eye.ray) else {
                    continue;
                };
                let sp = ShadingPoint::new(&prepared.scene, &eye.ray, &hit);
                let key = pixel.sample(eye.sample);
                let mut counters = Counters::default();
                let r = reconstruction.radiance(&sp, key, &mut counters);
                let l = plain.radiance(&sp, key, &mut Counters::default());
                if counters.interpolated == 0 {
                    assert_eq!(r.to_array(), l.to_array(), "pixel ({x}, {y})");
                    same += 1;
                } else {
                    interpolated += 1;
                    differ += (r != l) as u32;
                }
            }
        }
    }
    // Both kinds occur: the box's edges refuse, its walls interpolate and change the cut.
    assert!(
        same > 100 && interpolated > 1000 && differ > 100,
        "{same} {interpolated} {differ}"
    );
}

/// On the Cornell box and the room at 4 eye rays per pixel, at most half of Lightcuts' shadow
/// rays per eye ray for at most 1.5 times its error against brute force (relative RMSE over
/// every pixel, the same eye rays). The target is a third, at the scenes' 640 x 480
/// (`cargo bench --bench reconstruction`: a ninth on the Cornell box there); at the 96 x 72
/// of a test a block of pixels spans more of the scene, more of them straddle an edge, and
/// the Cornell box needs 0.47 of Lightcuts' rays (the room 0.32).
#[test]
fn reconstruction_needs_half_the_shadow_rays_for_at_most_half_more_error() {
    for (name, prepared) in [
        ("Cornell box", with_spp(cornell(96, 72), 4)),
        ("room", with_spp(room(96, 72, 4000), 4)),
    ] {
        let brute = run(&prepared, Method::Brute, Selection::Full, DEFAULT);
        let lightcuts = run(&prepared, Method::Lightcuts, Selection::Full, DEFAULT);
        let reconstruction = run(&prepared, Method::Reconstruction, Selection::Full, DEFAULT);
        let reference = brute.pixels.into_samples();
        let error = |pixels: lightcuts::render::Pixels| {
            compare(&reference, &pixels.into_samples(), 0.02)
                .unwrap()
                .relative_rmse
        };
        let rays = |c: &Counters| c.shadow_rays as f64 / c.eye_rays as f64;
        let (lc_rays, rc_rays) = (rays(&lightcuts.counters), rays(&reconstruction.counters));
        let (lc_error, rc_error) = (error(lightcuts.pixels), error(reconstruction.pixels));
        eprintln!(
            "{name}: lightcuts {lc_rays:.1} rays, {lc_error:.4}; reconstruction {rc_rays:.1} rays, {rc_error:.4}"
        );
        assert!(
            rc_rays <= lc_rays / 2.0,
            "{name}: {rc_rays} against {lc_rays}"
        );
        assert!(
            rc_error <= 1.5 * lc_error,
            "{name}: {rc_error} against {lc_error}"
        );
        assert!(reconstruction.counters.image_samples > 0);
    }
}

/// Image samples are made by whichever thread needs one first: the frame must not depend
/// on which.
#[test]
fn reconstruction_gives_the_same_bits_with_one_and_two_threads() {
    let prepared = with_spp(cornell(40, 30), 2);
    assert_eq!(
        full_frame_pixels(&prepared, Method::Reconstruction, 1),
        full_frame_pixels(&prepared, Method::Reconstruction, 2)
    );
}

/// Its effort is the cut's threshold, as for Lightcuts: at 0.005 it must be closer to brute
/// force than at 0.05.
#[test]
fn reconstruction_error_falls_with_the_threshold() {
    let prepared = with_spp(cornell(48, 36), 2);
    let brute = run(&prepared, Method::Brute, Selection::Full, DEFAULT).pixels;
    let reference = brute.into_samples();
    let error = |threshold| {
        let settings = MethodSettings::Reconstruction {
            cut: CutSettings {
                threshold,
                max_cut: 100_000,
            },
            spacing: 4,
        };
        let options = lightcuts::render::RenderOptions {
            threads: 2,
            ..lightcuts::render::RenderOptions::new(settings, Selection::Full)
        };
        let out = lightcuts::render::render(&prepared, &options).unwrap();
        compare(&reference, &out.pixels.into_samples(), 0.02)
            .unwrap()
            .relative_rmse
    };
    let (coarse, fine) = (error(0.05), error(0.005));
    eprintln!("relative RMSE at 0.05: {coarse:.4}; at 0.005: {fine:.4}");
    assert!(fine < coarse, "{fine} against {coarse}");
}
