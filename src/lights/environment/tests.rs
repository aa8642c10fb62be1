//! The environment maps' tests: the conventions, median cut, importance sampling, loading.

use std::f64::consts::PI;
use std::path::Path;

use super::*;
use crate::error::{Error, Result};
use crate::image::{Image, write_exr};
use crate::sampling::{Rng, Stream};
use crate::scene::LatLong;
use glam::{Mat3, Vec3};

fn sums(lights: &[DirectionalLight]) -> [f64; 3] {
    let mut sum = [0.0f64; 3];
    for l in lights {
        for (s, c) in sum.iter_mut().zip(l.intensity.to_array()) {
            *s += c as f64;
        }
    }
    sum
}

fn assert_energy(lights: &[DirectionalLight], expected: [f64; 3], what: &str) {
    let got = sums(lights);
    for c in 0..3 {
        assert!(
            (got[c] - expected[c]).abs() <= 1e-5 * expected[c],
            "{what}: channel {c}: lights sum to {} but the map integrates to {}",
            got[c],
            expected[c]
        );
    }
    for l in lights {
        assert!((l.direction.length() - 1.0).abs() < 1e-5, "{what}: {l:?}");
        assert!(l.intensity.min_element() >= 0.0, "{what}: {l:?}");
    }
}

const PARTITIONS: [Partition; 2] = [Partition::MedianCut, Partition::Importance { seed: 7 }];

/// Texels over six orders of magnitude per channel, a tenth of them black.
fn random_map(width: usize, height: usize) -> LatLong {
    let mut rng = Rng::new(5, Stream::Camera, &[0xe4]);
    let texels = (0..width * height)
        .map(|_| {
            if rng.next_f32() < 0.1 {
                Vec3::ZERO
            } else {
                Vec3::from_array([0; 3].map(|_| 10f32.powf(6.0 * rng.next_f32() - 3.0)))
            }
        })
        .collect();
    LatLong::new(width, height, texels)
}

#[test]
fn constant_map_integrates_to_four_pi_and_lights_carry_it_all() {
    let map = LatLong::new(128, 64, vec![Vec3::new(1.0, 2.0, 3.0); 128 * 64]);
    let exact = [1.0, 2.0, 3.0].map(|c| 4.0 * PI * c);
    for (got, want) in map.integral().iter().zip(exact) {
        assert!(((got - want) / want).abs() < 1e-9, "{got} vs {want}");
    }
    for scale in [1.0f32, 2.5] {
        let env = Environment::new(map.clone(), scale, 0.0);
        let want = exact.map(|c| c * scale as f64);
        for (got, want) in env.integral().iter().zip(want) {
            assert!(((got - want) / want).abs() < 1e-9, "{got} vs {want}");
        }
        for count in [1, 7, 3000] {
            for partition in PARTITIONS {
                let lights = env.lights(count, partition);
                assert_energy(&lights, want, &format!("{partition:?} {count} x{scale}"));
                assert!(lights.len() <= count);
                if partition == Partition::MedianCut {
                    assert_eq!(lights.len(), count);
                }
            }
        }
    }
}

#[test]
fn random_map_lights_sum_to_the_integral() {
    let map = random_map(128, 64);
    let nonzero = map.texels.iter().filter(|l| **l != Vec3::ZERO).count();
    assert!(nonzero > 3000 && nonzero < 100_000);
    let env = Environment::new(map, 1.0, 0.0);
    for count in [1, 100, 3000, 100_000] {
        for partition in PARTITIONS {
            let lights = env.lights(count, partition);
            assert_energy(&lights, env.integral(), &format!("{partition:?} {count}"));
            match partition {
                // Each split adds a light until every non-zero pixel is its own region.
                Partition::MedianCut => assert_eq!(lights.len(), count.min(nonzero)),
                Partition::Importance { .. } => assert!(lights.len() <= count.min(nonzero)),
            }
        }
    }
}

#[test]
fn median_cut_gives_a_bright_patch_lights_in_proportion_to_its_energy() {
    // 1 everywhere, 1000 on an 8 x 8 patch at the equator: the patch has 0.2% of the
    // pixels but about 75% of the energy.
    let (w, h) = (256, 128);
    let (columns, rows) = (100..108, 60..68);
    let mut texels = vec![Vec3::ONE; w * h];
    for j in rows.clone() {
        for i in columns.clone() {
            texels[j * w + i] = Vec3::splat(1000.0);
        }
    }
    let map = LatLong::new(w, h, texels);
    let patch: f64 = rows
        .clone()
        .map(|j| 1000.0 * 8.0 * map.solid_angle(j))
        .sum();
    let share = patch / map.integral()[1];
    assert!((0.74..0.77).contains(&share), "{share}");
    let count = 100;
    let lights = Environment::new(map, 1.0, 0.0).lights(count, Partition::MedianCut);
    // Lights toward the patch or its one-pixel border (a region straddling the patch's
    // edge has its mean just outside).
    let on_patch: Vec<&DirectionalLight> = lights
        .iter()
        .filter(|l| {
            let (u, v) = LatLong::uv(-l.direction);
            let (i, j) = ((u * w as f32) as usize, (v * h as f32) as usize);
            (99..109).contains(&i) && (59..69).contains(&j)
        })
        .collect();
    // Median cut gives lights of roughly equal energy, so the patch's share of the lights
    // is near its share of the energy (within 20%; a dim region cut off a bright one
    // keeps less than half, so the dim lights are somewhat weaker and fewer), and those
    // lights carry the patch's energy.
    let fraction = on_patch.len() as f64 / count as f64;
    assert!(
        (fraction / share - 1.0).abs() < 0.2,
        "{} of {count} lights on the patch, which has {share:.3} of the energy",
        on_patch.len()
    );
    let carried: f64 = on_patch.iter().map(|l| l.intensity.y as f64).sum();
    assert!((carried / patch - 1.0).abs() < 0.05, "{carried} vs {patch}");
}

#[test]
fn direction_and_uv_are_inverse_and_follow_the_conventions() {
    let close = |a: Vec3, b: Vec3| (a - b).length() < 1e-5;
    assert!(close(LatLong::direction(0.5, 0.5), Vec3::NEG_Z));
    assert!(close(LatLong::direction(0.25, 0.5), Vec3::X));
    assert!(close(LatLong::direction(0.0, 0.5), Vec3::Z));
    assert!(close(LatLong::direction(0.75, 0.5), Vec3::NEG_X));
    assert!(close(LatLong::direction(0.3, 0.0), Vec3::Y));
    assert!(close(LatLong::direction(0.3, 1.0), Vec3::NEG_Y));
    let mut rng = Rng::new(1, Stream::Camera, &[0xd1]);
    for _ in 0..10_000 {
        let d = Vec3::from_array([0; 3].map(|_| 2.0 * rng.next_f32() - 1.0));
        if d.length() < 0.1 {
            continue;
        }
        let d = d.normalize();
        let (u, v) = LatLong::uv(d);
        assert!((0.0..1.0).contains(&u) && (0.0..=1.0).contains(&v));
        assert!(close(LatLong::direction(u, v), d), "{d} -> ({u}, {v})");
        // Away from the poles (where u is undefined) and the seam (where it wraps):
        let (u, v) = (rng.next_f32() * 0.98 + 0.01, rng.next_f32() * 0.98 + 0.01);
        let (u2, v2) = LatLong::uv(LatLong::direction(u, v));
        assert!((u - u2).abs() < 1e-5 && (v - v2).abs() < 1e-5, "({u}, {v})");
    }
    // Just below the seam, u wraps into [0, 1).
    let (u, _) = LatLong::uv(Vec3::new(-1e-9, 0.0, 1.0));
    assert!(u == 0.0 || u > 0.999, "{u}");
}

#[test]
fn one_bright_pixel_is_one_light_pointing_away_from_it() {
    let (w, h, column, row) = (32, 16, 21, 5);
    let mut texels = vec![Vec3::ZERO; w * h];
    let l = Vec3::new(10.0, 20.0, 5.0);
    texels[row * w + column] = l;
    let map = LatLong::new(w, h, texels);
    let d_omega = map.solid_angle(row) as f32;
    let toward = LatLong::direction(
        (column as f32 + 0.5) / w as f32,
        (row as f32 + 0.5) / h as f32,
    );
    let env = Environment::new(map, 1.0, 0.0);
    for partition in PARTITIONS {
        for count in [1, 5] {
            let lights = env.lights(count, partition);
            assert_eq!(lights.len(), 1, "{partition:?} {count}");
            assert!((lights[0].direction + toward).length() < 1e-4, "{lights:?}");
            assert!((lights[0].intensity - l * d_omega).length() < 1e-5 * (l * d_omega).length());
        }
    }
}

#[test]
fn rotation_turns_lookups_and_lights_alike() {
    let map = LatLong::from_fn(64, 32, 2, |d| {
        Vec3::new(1.0 + d.x, 2.0 + d.z, 1.5 + d.y * d.x)
    });
    let plain = Environment::new(map.clone(), 1.0, 0.0);
    let turned = Environment::new(map, 1.0, 90.0);
    let r = Mat3::from_rotation_y(90f32.to_radians());
    let mut rng = Rng::new(2, Stream::Camera, &[0xd2]);
    for _ in 0..1000 {
        let d = Vec3::from_array([0; 3].map(|_| 2.0 * rng.next_f32() - 1.0));
        if d.length() < 0.1 {
            continue;
        }
        let d = d.normalize();
        let (a, b) = (turned.radiance(r * d), plain.radiance(d));
        assert!((a - b).length() < 1e-4 * b.length(), "{d}: {a} vs {b}");
    }
    // The map's centre (-Z) is seen toward world -X.
    let centre = plain.map().radiance(Vec3::NEG_Z);
    assert!((turned.radiance(Vec3::NEG_X) - centre).length() < 1e-4);
    for partition in PARTITIONS {
        let (a, b) = (turned.lights(20, partition), plain.lights(20, partition));
        assert_eq!(a.len(), b.len());
        for (a, b) in a.iter().zip(&b) {
            assert!((a.direction - r * b.direction).length() < 1e-5);
            assert_eq!(a.intensity, b.intensity);
        }
    }
}

#[test]
fn bilinear_lookup_wraps_in_u_and_clamps_in_v() {
    // 4 x 2: column i of the top row has radiance i, the bottom row 10 + i.
    let texels = (0..8).map(|p| Vec3::splat((p % 4 + 10 * (p / 4)) as f32));
    let map = LatLong::new(4, 2, texels.collect());
    let at = |u: f32, v: f32| map.radiance(LatLong::direction(u, v)).x;
    // Pixel centres.
    assert!((at(0.125, 0.25) - 0.0).abs() < 1e-4);
    assert!((at(0.625, 0.75) - 12.0).abs() < 1e-4);
    // Across the seam between column 3 and column 0: halfway.
    assert!((at(0.999_999, 0.25) - 1.5).abs() < 1e-3);
    // Halfway between rows; clamped above the top row's centres.
    assert!((at(0.375, 0.5) - 6.0).abs() < 1e-4);
    assert!((at(0.375, 0.1) - 1.0).abs() < 1e-4);
}

#[test]
fn from_fn_averages_over_solid_angle() {
    let c = Vec3::new(0.25, 1.0, 7.0);
    let map = LatLong::from_fn(16, 8, 3, |_| c);
    assert!(map.texels.iter().all(|&t| t == c));
    // The cosine-weighted upper hemisphere integrates to pi.
    let sky = |d: Vec3| Vec3::splat(d.y.max(0.0));
    let map = LatLong::from_fn(64, 32, 4, sky);
    let integral = map.integral();
    assert!((integral[0] - PI).abs() < 1e-3, "{integral:?}");
    let one_thread = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| LatLong::from_fn(64, 32, 4, sky));
    assert_eq!(one_thread, map);
}

#[test]
fn importance_sampling_is_seeded() {
    let env = Environment::new(random_map(32, 16), 1.0, 0.0);
    let a = env.lights(50, Partition::Importance { seed: 1 });
    assert_eq!(a, env.lights(50, Partition::Importance { seed: 1 }));
    assert_ne!(a, env.lights(50, Partition::Importance { seed: 2 }));
}

#[test]
fn importance_keeps_a_channel_no_pick_has() {
    // Red everywhere but one dim blue pixel, which one light will not pick.
    let mut texels = vec![Vec3::X; 32 * 16];
    texels[40] = Vec3::new(0.0, 0.0, 1e-3);
    let env = Environment::new(LatLong::new(32, 16, texels), 1.0, 0.0);
    let lights = env.lights(1, Partition::Importance { seed: 3 });
    assert_eq!(lights.len(), 1);
    assert!(lights[0].intensity.x > 0.0);
    assert_energy(&lights, env.integral(), "one pick");
}

/// The input error's message, checking it names `path`.
fn input_error(result: Result<LatLong>, path: &Path) -> String {
    match result {
        Err(Error::Input {
            path: p, message, ..
        }) => {
            assert_eq!(p, path);
            message
        }
        other => panic!("expected an input error, got {other:?}"),
    }
}

fn write(path: &Path, width: usize, height: usize, pixels: Vec<[f32; 3]>) {
    write_exr(path, &Image::full(width, height, pixels)).unwrap();
}

#[test]
fn load_reads_maps_and_names_the_file_in_errors() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("good.exr");
    let pixels: Vec<[f32; 3]> = (0..64 * 32)
        .map(|p| [p as f32, 0.5, (p % 7) as f32])
        .collect();
    write(&good, 64, 32, pixels.clone());
    let map = LatLong::load(&good).unwrap();
    assert_eq!((map.width(), map.height()), (64, 32));
    assert_eq!(map.texel(3, 2), Vec3::from_array(pixels[2 * 64 + 3]));

    let missing = dir.path().join("missing.exr");
    input_error(LatLong::load(&missing), &missing);

    let truncated = dir.path().join("truncated.exr");
    let bytes = std::fs::read(&good).unwrap();
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    input_error(LatLong::load(&truncated), &truncated);

    let wide = dir.path().join("wide.exr");
    write(&wide, 6, 4, vec![[1.0; 3]; 24]);
    let message = input_error(LatLong::load(&wide), &wide);
    assert!(message.contains("not a lat-long map: 6 x 4"), "{message}");

    let nan = dir.path().join("nan.exr");
    let mut pixels = vec![[1.0; 3]; 8 * 4];
    pixels[8 + 3] = [1.0, f32::NAN, 1.0];
    write(&nan, 8, 4, pixels);
    let message = input_error(LatLong::load(&nan), &nan);
    assert!(message.contains("texel (3, 1)"), "{message}");
}
