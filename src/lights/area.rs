//! Area lights as oriented point lights (notes section 1): N samples over all emissive
//! triangles together, each triangle receiving a share in proportion to its emitted power,
//! stratified within the triangle, each sample carrying Le * A / n of its triangle.

use glam::{Vec2, Vec3};

use super::point::OrientedLight;
use crate::color::luminance;
use crate::sampling::{Rng, Stream, radical_inverse_base2, square_to_triangle};
use crate::scene::{Geometry, Material};

/// Converts the emissive triangles of `geometry` into `samples` oriented lights (0: none).
///
/// The power CDF over the triangles is cut into `samples` jittered strata; a triangle gets as
/// many samples as strata fall in it, placed on a jittered Hammersley pattern over the
/// triangle. The total intensity is exactly sum(Le * A): a triangle too dim to receive a
/// sample hands its Le * A to the next sample placed (or the last, at the end).
pub fn area_lights(
    geometry: &Geometry,
    materials: &[Material],
    samples: u32,
    seed: u64,
) -> Vec<OrientedLight> {
    let emitters: Vec<(usize, Vec3, f32)> = (0..geometry.triangles.len())
        .filter_map(|t| {
            let le = materials[geometry.triangle_materials[t] as usize].emission;
            let area = geometry.area(t);
            (luminance(le) > 0.0 && area > 0.0).then_some((t, le, area))
        })
        .collect();
    if samples == 0 || emitters.is_empty() {
        return Vec::new();
    }
    // Power CDF in f64: millions of triangles must not lose the small ones to rounding.
    let mut cdf = Vec::with_capacity(emitters.len());
    let mut total = 0.0f64;
    for &(_, le, area) in &emitters {
        total += luminance(le) as f64 * area as f64;
        cdf.push(total);
    }
    let n = samples as usize;
    let mut counts = vec![0u32; emitters.len()];
    let mut emitter = 0;
    for k in 0..n {
        let u = (k as f64 + Rng::new(seed, Stream::AreaLights, &[0, k as u64]).next_f32() as f64)
            / n as f64
            * total;
        while emitter + 1 < emitters.len() && cdf[emitter] <= u {
            emitter += 1;
        }
        counts[emitter] += 1;
    }

    let mut lights = Vec::with_capacity(n);
    let mut pending = Vec3::ZERO;
    for (&(tri, le, area), &count) in emitters.iter().zip(&counts) {
        let energy = le * area;
        if count == 0 {
            pending += energy;
            continue;
        }
        let normal = geometry.scaled_normal(tri).normalize();
        let intensity = energy / count as f32;
        let mut rng = Rng::new(seed, Stream::AreaLights, &[1, tri as u64]);
        let shift = rng.next_f32();
        for i in 0..count {
            let x = (i as f32 + rng.next_f32()) / count as f32;
            let y = (radical_inverse_base2(i) + shift).fract();
            let (b1, b2) = square_to_triangle(Vec2::new(x.min(1.0 - f32::EPSILON), y));
            lights.push(OrientedLight {
                position: geometry.point(tri, b1, b2),
                normal,
                intensity,
            });
        }
        if pending != Vec3::ZERO {
            let first = lights.len() - count as usize;
            lights[first].intensity += pending;
            pending = Vec3::ZERO;
        }
    }
    if let Some(last) = lights.last_mut() {
        last.intensity += pending;
    }
    lights
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two_emitters(dim: f32) -> (Geometry, Vec<Material>) {
        let mut m = Material::diffuse("light", Vec3::ZERO);
        m.emission = Vec3::new(10.0, 5.0, 1.0);
        let mut d = Material::diffuse("dim", Vec3::ZERO);
        d.emission = Vec3::splat(dim);
        let g = Geometry {
            positions: vec![
                Vec3::ZERO,
                Vec3::X,
                Vec3::Z,
                Vec3::new(5.0, 0.0, 0.0),
                Vec3::new(5.1, 0.0, 0.0),
                Vec3::new(5.0, 0.0, 0.1),
            ],
            uvs: vec![Vec2::ZERO; 6],
            triangles: vec![[0, 2, 1], [3, 5, 4]],
            triangle_materials: vec![0, 1],
        };
        (g, vec![m, d])
    }

    fn total(lights: &[OrientedLight]) -> [f64; 3] {
        let mut s = [0.0f64; 3];
        for l in lights {
            for (sum, c) in s.iter_mut().zip(l.intensity.to_array()) {
                *sum += c as f64;
            }
        }
        s
    }

    #[test]
    fn energy_is_exact_even_for_unsampled_triangles() {
        for dim in [1.0, 1e-6] {
            let (g, m) = two_emitters(dim);
            let want = [0, 1, 2]
                .map(|c| (m[0].emission[c] * g.area(0) + m[1].emission[c] * g.area(1)) as f64);
            for n in [1, 3, 100, 4608] {
                let lights = area_lights(&g, &m, n, 9);
                assert_eq!(lights.len(), n as usize);
                let got = total(&lights);
                for c in 0..3 {
                    assert!(
                        (got[c] - want[c]).abs() <= 1e-5 * want[c],
                        "n {n} channel {c}: {} vs {}",
                        got[c],
                        want[c]
                    );
                }
            }
        }
    }

    #[test]
    fn samples_lie_on_their_triangle_and_face_its_front() {
        let (g, m) = two_emitters(1.0);
        for l in area_lights(&g, &m, 500, 2) {
            assert!(l.position.y.abs() < 1e-6);
            assert!((l.normal - Vec3::Y).length() < 1e-6, "{}", l.normal);
        }
    }

    #[test]
    fn shares_follow_power() {
        let (g, m) = two_emitters(1.0);
        let lights = area_lights(&g, &m, 10_000, 4);
        let big = lights.iter().filter(|l| l.position.x < 2.0).count() as f64;
        let p0 = luminance(m[0].emission) as f64 * g.area(0) as f64;
        let p1 = luminance(m[1].emission) as f64 * g.area(1) as f64;
        let expected = 10_000.0 * p0 / (p0 + p1);
        assert!((big - expected).abs() <= 1.0, "{big} vs {expected}");
    }
}
