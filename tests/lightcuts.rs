//! Lightcuts against the exact `brute` integrator: at threshold 0.02 at least 99% of pixels
//! must be within 2% relative error, on the Cornell box (4608 area-light samples) and on a
//! room with 20,000 omni and oriented lights of random colour and intensity among pillars.

mod common;

use common::{Dir, cornell, cornell_box, room, run};
use lightcuts::cuts::CutSettings;
use lightcuts::image::{PixelSamples, compare};
use lightcuts::render::{Pixels, Prepared, Selection};
use lightcuts::scene::{Method, Scene};

fn render_both(prepared: &Prepared, selection: Selection) -> (PixelSamples, PixelSamples, f64) {
    let brute = run(prepared, Method::Brute, selection, CutSettings::default());
    let lc = run(
        prepared,
        Method::Lightcuts,
        selection,
        CutSettings::default(),
    );
    let cut = lc.counters.cut_nodes as f64 / lc.counters.shading_points as f64;
    (brute.pixels.into_samples(), lc.pixels.into_samples(), cut)
}

#[test]
fn with_threshold_zero_the_cut_is_every_light_and_matches_brute() {
    let exact = CutSettings {
        threshold: 0.0,
        max_cut: u32::MAX,
    };
    for prepared in [cornell(40, 30), room(32, 24, 2000)] {
        let brute = run(&prepared, Method::Brute, Selection::Full, exact);
        let lc = run(&prepared, Method::Lightcuts, Selection::Full, exact);
        let (brute_rays, lc_rays) = (brute.counters.shadow_rays, lc.counters.shadow_rays);
        let (b, l) = (brute.pixels.into_samples(), lc.pixels.into_samples());
        let c = compare(&b, &l, 1e-4).unwrap();
        // The same terms summed in another order: float rounding only.
        assert!(
            c.max_relative_error < 1e-4,
            "max relative error {}",
            c.max_relative_error
        );
        assert!(lc_rays <= brute_rays);
    }
}

#[test]
fn cornell_box_cuts_need_a_fraction_of_the_shadow_rays() {
    let prepared = cornell(80, 60);
    let counters =
        |method| run(&prepared, method, Selection::Full, CutSettings::default()).counters;
    let (brute, lc) = (counters(Method::Brute), counters(Method::Lightcuts));
    assert!(
        lc.shadow_rays * 10 < brute.shadow_rays,
        "lightcuts {} vs brute {} shadow rays",
        lc.shadow_rays,
        brute.shadow_rays
    );
    assert!(lc.max_cut <= 1000);
}

/// Asserts that at most 1% of pixels of `prepared` are over 2% relative error.
fn within_two_percent(name: &str, prepared: &Prepared) {
    let (reference, test, cut) = render_both(prepared, Selection::Full);
    let c = compare(&reference, &test, 0.02).unwrap();
    eprintln!(
        "{name}: {:.3}% of pixels over 2%, relative RMSE {:.4}, average cut {cut:.1}",
        100.0 * c.fraction_over_threshold,
        c.relative_rmse
    );
    assert!(
        c.fraction_over_threshold <= 0.01,
        "{name}: {:.3}% of pixels over 2%",
        100.0 * c.fraction_over_threshold
    );
}

// The accuracy tests anti-alias: each eye ray of a pixel has its own representative set, so
// that the errors of the representative choice average within a pixel. At one eye ray per
// pixel the room has about 30% of its pixels over 2% and the Cornell box 2%: the per-cluster
// bounds do not bound the sum of the cut's errors (docs/benchmarks.md).

#[test]
fn cornell_box_within_two_percent() {
    let mut prepared = cornell(64, 48);
    prepared.scene.film.spp = 16;
    within_two_percent("Cornell box 64x48, 16 eye rays per pixel", &prepared);
}

#[test]
fn twenty_thousand_lights_within_two_percent() {
    let mut prepared = room(48, 36, 20_000);
    prepared.scene.film.spp = 32;
    within_two_percent("room, 20k lights, 48x36, 32 eye rays per pixel", &prepared);
}

#[test]
fn lightcuts_gives_the_same_bits_with_one_and_two_threads() {
    let dir = Dir::new();
    let scene = cornell_box();
    let mut images = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.path(&format!("lc{threads}.exr"));
        let o = common::lightcuts(&[
            "render",
            scene.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--method",
            "lightcuts",
            "--width",
            "64",
            "--height",
            "48",
            "--spp",
            "2",
            "--threads",
            threads,
            "--quiet",
        ]);
        assert!(o.status.success(), "{}", common::stderr(&o));
        images.push(lightcuts::image::read_exr(&out).unwrap().pixels);
    }
    let bits = |p: &[[f32; 3]]| p.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&images[0]), bits(&images[1]));
}

#[test]
fn directional_lights_and_no_lights_at_all() {
    let dir = Dir::new();
    dir.write("floor.obj", common::FLOOR_OBJ);
    dir.write("occluder.obj", common::OCCLUDER_OBJ);
    // 64 directional lights over the upper hemisphere, and a scene with no lights.
    let mut lights = String::new();
    for i in 0..64 {
        let (a, b) = ((i % 8) as f32 * 0.7, (i / 8) as f32 * 0.19 + 0.2);
        lights += &format!(
            "[[light]]\ntype = \"directional\"\ndirection = [{}, -1.0, {}]\nintensity = [{}, 0.5, 0.25]\n",
            a.cos() * b * 3.0,
            a.sin() * b * 3.0,
            0.1 + i as f32 * 0.01
        );
    }
    let extra = "\n[[mesh]]\nobj = \"occluder.obj\"\nmaterial = \"floor\"\n";
    for (text, expect_light) in [(lights.clone() + extra, true), (extra.to_string(), false)] {
        let path = dir.write("scene.toml", common::floor_scene(32, 24, &text));
        let prepared = Prepared::new(Scene::load(&path).unwrap(), 2).unwrap();
        assert_eq!(
            prepared.lights.directional.len(),
            if expect_light { 64 } else { 0 }
        );
        let brute = run(
            &prepared,
            Method::Brute,
            Selection::Full,
            CutSettings::default(),
        );
        let exact = run(
            &prepared,
            Method::Lightcuts,
            Selection::Full,
            CutSettings {
                threshold: 0.0,
                max_cut: u32::MAX,
            },
        );
        let (Pixels::Image(b), Pixels::Image(l)) = (brute.pixels, exact.pixels) else {
            panic!("full frames")
        };
        if expect_light {
            let c = compare(&b.to_samples(), &l.to_samples(), 1e-4).unwrap();
            assert!(
                c.max_relative_error < 1e-4,
                "max relative error {}",
                c.max_relative_error
            );
            assert!(
                b.pixels.iter().flatten().any(|&x| x > 0.0),
                "the floor is lit"
            );
            assert_eq!(prepared.tree_sizes().directional, 127);
        } else {
            assert!(
                b.pixels
                    .iter()
                    .chain(&l.pixels)
                    .flatten()
                    .all(|&x| x == 0.0),
                "no light, no radiance"
            );
            assert_eq!(exact.counters.shadow_rays, 0);
        }
    }
}

#[test]
fn the_fast_tree_builder_cuts_as_small_as_exact_greedy_clustering() {
    use lightcuts::lighttree::{Builder, LightTrees};
    // Average cut at threshold 0.02 with trees from each builder: the locally-ordered builder's
    // may be at most 10% larger than exact greedy clustering's (issue 10).
    type Make = fn() -> Prepared;
    let scenes: [(&str, Make); 2] = [
        ("Cornell box", || cornell(48, 36)),
        ("room, 4,000 lights", || room(48, 36, 4000)),
    ];
    for (name, make) in scenes {
        let cut = |builder| {
            let prepared = make();
            let trees = LightTrees::build_with(&prepared.lights, 1, 1, builder);
            assert!(prepared.set_trees(trees));
            let c = run(
                &prepared,
                Method::Lightcuts,
                Selection::Full,
                CutSettings::default(),
            )
            .counters;
            c.cut_nodes as f64 / c.shading_points as f64
        };
        let (fast, greedy) = (cut(Builder::default()), cut(Builder::Greedy));
        eprintln!("{name}: average cut {fast:.1} (locally ordered) against {greedy:.1} (greedy)");
        assert!(
            fast <= 1.1 * greedy,
            "{name}: average cut {fast:.1} against exact greedy's {greedy:.1}"
        );
    }
}

#[test]
fn clusters_that_cannot_contribute_take_no_place_in_the_cut() {
    use glam::Vec3;
    use lightcuts::lights::{LightSet, OmniLight};
    // 500 lights under a floor that faces up: every cluster's bound is 0 at every shading
    // point, so no cut holds any cluster and no shadow ray is traced.
    let dir = Dir::new();
    dir.write("floor.obj", common::FLOOR_OBJ);
    let path = dir.write("scene.toml", common::floor_scene(16, 12, ""));
    let mut scene = Scene::load(&path).unwrap();
    scene.lights = LightSet {
        omni: (0..500)
            .map(|i| OmniLight {
                position: Vec3::new(i as f32 - 250.0, -10.0 - i as f32, 3.0 * i as f32 - 700.0),
                intensity: Vec3::splat(1e4),
            })
            .collect(),
        ..LightSet::default()
    };
    let prepared = Prepared::new(scene, 2).unwrap();
    let tight = CutSettings {
        threshold: 0.02,
        max_cut: 1,
    };
    let c = run(&prepared, Method::Lightcuts, Selection::Full, tight).counters;
    assert!(c.shading_points > 0);
    assert_eq!((c.cut_nodes, c.shadow_rays, c.at_max_cut), (0, 0, 0));
}

#[test]
fn cuts_stopped_by_max_cut_are_counted_and_marked() {
    // One eye ray per pixel, so that a pixel's cut size is its one cut's. Refinement takes the
    // same steps whatever the limit, and a step changes the cut's size by -1, 0 or +1: a cut
    // that ends larger than m without a limit passes through m, so with limit m it stops there
    // and is marked; and a marked cut holds exactly m clusters.
    let prepared = cornell(32, 24);
    let render = |max_cut| {
        let cut = CutSettings {
            threshold: 0.02,
            max_cut,
        };
        run(&prepared, Method::Lightcuts, Selection::Full, cut)
    };
    let m = 16;
    let (limited, free) = (render(m), render(u32::MAX));
    assert_eq!(free.counters.at_max_cut, 0);
    assert!(free.at_max_cut.iter().all(|&a| !a));
    let marked = limited.at_max_cut.iter().filter(|&&a| a).count();
    assert_eq!(marked as u64, limited.counters.at_max_cut);
    assert!(
        marked > 0,
        "some of the Cornell box needs more than {m} clusters"
    );
    for (i, (&at_max, &size)) in limited
        .at_max_cut
        .iter()
        .zip(&limited.cut_sizes)
        .enumerate()
    {
        if free.cut_sizes[i] > m as f32 {
            assert!(at_max, "pixel {i}: cut of {} unmarked", free.cut_sizes[i]);
        }
        if at_max {
            assert_eq!(size, m as f32, "pixel {i}");
        }
    }
}
