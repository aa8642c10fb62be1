//! Portals: the generated interiors declare their exterior openings, and culling the distant
//! lights whose rays miss every opening changes no pixel of brute force (the culled rays were
//! all blocked), while lightcuts and multidimensional lightcuts make the same cuts less their
//! blocked clusters, with fewer shadow rays (lightcuts) and pairs (mdlc), also with more
//! portals than the cut has cones (tested in groups). Bad `[[portal]]` sections are refused
//! naming their line.

mod common;

use std::path::Path;

use common::{Dir, FLOOR_OBJ, render_fails};
use lightcuts::render::{Pixels, Prepared, RenderOptions, RenderOutput, Selection, render};
use lightcuts::scene::{MAX_PORTAL_GROUPS, Method, MethodSettings, Portal, Portals, Scene};

/// Which portals a scene is rendered with.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Windows {
    /// Those its file declares.
    Declared,
    /// Each of those as four quarters: grand-central's 24 become 96, more than the cut has
    /// cones for, so that they are tested in groups.
    Quartered,
    /// None.
    Open,
}

/// The scene at `path` at 64 x 48 and `spp` eye rays per pixel, with `windows`, prepared.
fn prepared(path: &Path, windows: Windows, spp: u32) -> Prepared {
    let mut scene = Scene::load(path).unwrap();
    assert!(
        !scene.portals.is_empty(),
        "{} declares its windows",
        path.display()
    );
    (scene.film.width, scene.film.height) = (64, 48);
    scene.film.spp = spp;
    scene.portals = match windows {
        Windows::Declared => scene.portals,
        Windows::Quartered => {
            let quarters = scene.portals.list().iter().flat_map(|p| {
                let (u, v) = (0.5 * p.u, 0.5 * p.v);
                [0.0, 1.0].into_iter().flat_map(move |s| {
                    [0.0, 1.0].map(|t| Portal {
                        corner: p.corner + s * u + t * v,
                        u,
                        v,
                    })
                })
            });
            Portals::new(quarters.collect())
        }
        Windows::Open => Portals::default(),
    };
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
        // Lightcuts one eye ray per pixel; mdlc a pixel's 4 gather points as one cut.
        for (method, spp, windows) in [
            (Method::Lightcuts, 1, Windows::Declared),
            (Method::Mdlc, 4, Windows::Declared),
            (Method::Lightcuts, 1, Windows::Quartered),
        ] {
            let (with, without) = (
                prepared(&path, windows, spp),
                prepared(&path, Windows::Open, spp),
            );
            if windows == Windows::Quartered && name == "grand-central" {
                assert!(with.scene.portals.list().len() > MAX_PORTAL_GROUPS);
            }

            // Brute force: every culled ray was blocked, so every pixel has the same bits.
            let (a, a_out) = run(&with, Method::Brute);
            let (b, b_out) = run(&without, Method::Brute);
            assert!(a.iter().flatten().any(|&x| x > 0.0), "{name} is lit");
            assert!(a == b, "{name}: brute force changed by the portals");
            assert!(a_out.counters.shadow_rays < b_out.counters.shadow_rays);

            // The blocked sky's clusters (pairs) leave the cut at once (bound 0) instead of
            // being refined to no effect, so a cut that did not stop at max_cut is the same
            // cut, its sum in another order (within n eps for n <= max_cut = 1,000 terms:
            // 1e-4). The running total that decides each stop is summed in another order
            // too, so at a near tie (a bound within rounding of the threshold times the
            // total) a cut may make one refinement more or fewer, which moves the pixel by
            // less than that bound, the threshold (2%) times the total: allowed for at most
            // 1% of the pixels. One that stopped at max_cut has room for the clusters that
            // matter, and is no further from brute force on the whole.
            let (c, c_out) = run(&with, method);
            let (d, d_out) = run(&without, method);
            let squared = |img: &[[f32; 3]]| -> f64 {
                img.iter()
                    .zip(&b)
                    .zip(&d_out.at_max_cut)
                    .filter(|(_, stopped)| **stopped)
                    .map(|((x, y), _)| {
                        (0..3)
                            .map(|k| ((x[k] - y[k]) as f64 / (y[k] as f64).max(1e-3)).powi(2))
                            .sum::<f64>()
                    })
                    .sum()
            };
            let mut near_ties = 0;
            for ((x, y), stopped) in c.iter().zip(&d).zip(&d_out.at_max_cut) {
                if *stopped {
                    continue;
                }
                let within =
                    |tolerance: f32| (0..3).all(|k| (x[k] - y[k]).abs() <= tolerance * y[k]);
                if !within(1e-4) {
                    assert!(
                        within(0.02),
                        "{name}, {method:?}, {windows:?}: {x:?} for {y:?}"
                    );
                    near_ties += 1;
                }
            }
            assert!(
                near_ties * 100 <= c.len(),
                "{name}, {method:?}, {windows:?}: {near_ties} of {} pixels with another cut",
                c.len()
            );
            assert!(
                squared(&c) <= squared(&d),
                "{name}, {method:?}, {windows:?}: further from brute force"
            );
            let sizes = |o: &RenderOutput| o.cut_sizes.iter().map(|&s| s as f64).sum::<f64>();
            assert!(
                sizes(&c_out) < sizes(&d_out),
                "{name}, {method:?}, {windows:?}: no smaller cuts"
            );
            // Lightcuts traces fewer rays; mdlc's pixels that stopped at max_cut (its cut
            // holds every pair of the pixel) may go on to trace more, so only its pairs are
            // asked to shrink.
            if method == Method::Lightcuts {
                let (rays, before) = (c_out.counters.shadow_rays, d_out.counters.shadow_rays);
                assert!(
                    rays < before,
                    "{name}: {rays} shadow rays with portals, {before} without"
                );
            }
        }
    }
}

/// Relative RMSE of `image` against `reference`: per pixel the luminance of the absolute
/// difference over the reference's, floored at 1% of the mean (as `lightcuts compare`).
fn relative_rmse(reference: &[[f32; 3]], image: &[[f32; 3]]) -> f64 {
    let lum = |c: [f32; 3]| 0.2126 * c[0] as f64 + 0.7152 * c[1] as f64 + 0.0722 * c[2] as f64;
    let floor = 0.01 * reference.iter().map(|&c| lum(c)).sum::<f64>() / reference.len() as f64;
    let sum: f64 = reference
        .iter()
        .zip(image)
        .map(|(&r, &x)| {
            let e = lum([0, 1, 2].map(|k| (x[k] - r[k]).abs())) / lum(r).max(floor);
            e * e
        })
        .sum();
    (sum / reference.len() as f64).sqrt()
}

/// A reconstruction cut takes a cluster's visibility from its neighbouring samples' cuts
/// where at least two of them know it and agree. Sky clusters that pass through no portal
/// at a sample (left out of its cut for a zero bound, or their representative's ray never
/// traced) are known blocked there: taken as unknown, those samples abstained, and two that
/// saw the sky through a window outvoted the shadow at the point between them (the full
/// kitchen went from 2.4% to 6.6% relative RMSE against brute force, the worst pixel off by
/// 193%). With the portals, reconstruction must be as close to brute force as without them:
/// its cuts differ only by the blocked clusters they leave out, and at near ties (see above),
/// so within 2% of the error without (the samples' abstentions made it 18% worse here).
#[test]
fn reconstruction_cuts_take_the_sky_outside_the_portals_as_blocked() {
    for name in ["kitchen", "grand-central"] {
        let dir = Dir::new();
        lightcuts::generate::generate(name, &dir.path(name), 0.01).unwrap();
        let path = dir.path(name).join("scene.toml");
        let (with, without) = (
            prepared(&path, Windows::Declared, 1),
            prepared(&path, Windows::Open, 1),
        );
        let (reference, _) = run(&with, Method::Brute);
        let (c, _) = run(&with, Method::Reconstruction);
        let (d, _) = run(&without, Method::Reconstruction);
        let (e_with, e_without) = (relative_rmse(&reference, &c), relative_rmse(&reference, &d));
        eprintln!("{name}: reconstruction {e_with:.5} with portals, {e_without:.5} without");
        assert!(
            e_with <= 1.02 * e_without,
            "{name}: reconstruction {e_with:.5} from brute force with portals, {e_without:.5} without"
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
