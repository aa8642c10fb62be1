//! Area lights as oriented point lights (notes section 1): N samples over all emissive
//! triangles together, in proportion to emitted power (an emission texture included), each
//! sample carrying the radiance at its point and its share of its piece's exact energy.

use glam::{Vec2, Vec3};

use crate::color::luminance;
use crate::sampling::{Rng, Stream, radical_inverse_base2, square_to_triangle};
use crate::scene::OrientedLight;
use crate::scene::{Geometry, Material, Texture};

/// A textured triangle is cut into n^2 pieces, n = this many per texel of its longest edge
/// (rounded up), so that the power distribution follows the texture.
const PIECES_PER_TEXEL: f32 = 2.0;

/// At most this many pieces along an edge (n^2 per triangle): a huge texture on one triangle
/// costs 4,096 pieces, not millions.
const MAX_PIECES_PER_EDGE: u32 = 64;

/// Each piece's energy is integrated on a finer grid of sub-triangles, this many per texel
/// along the longest edge, by the edge-midpoint rule. The rule is exact for quadratics, as
/// the bilinear interpolant is within one texel cell; the error comes from the sub-triangles
/// that straddle cell boundaries and falls as the square of their size: at 8 per texel, under
/// 1e-4 of the total for textures spanning four orders of magnitude (tested).
const QUADRATURE_PER_TEXEL: f32 = 8.0;

/// At most this many quadrature sub-triangles along a triangle's edge.
const MAX_QUADRATURE_PER_EDGE: u32 = 1024;

/// A piece of an emissive triangle: all of it, or one sub-triangle of a textured one.
struct Piece {
    tri: usize,
    /// Which sub-triangle (0 for an untextured triangle, which is one piece).
    sub: u32,
    /// Corners as barycentric weights (b1, b2) of the triangle's second and third vertex.
    corners: [Vec2; 3],
    /// The emitted energy: the integral of Le over the piece, W/sr per channel.
    energy: Vec3,
}

/// Converts the emissive triangles of `geometry` into `samples` oriented lights (0: none).
///
/// The power CDF over the pieces is cut into `samples` jittered strata; a piece gets as many
/// samples as strata fall in it, placed on a jittered Hammersley pattern over it. Each sample's
/// intensity is the radiance at its point, scaled per channel so that the piece's samples sum
/// exactly to its energy. A piece too dim to receive a sample hands its energy to the next
/// sample placed (or the last, at the end), so the total is exactly the sum of the pieces.
/// Sampled at shutter open; [`area_lights_moving`] also gives where each sample goes.
pub fn area_lights(
    geometry: &Geometry,
    materials: &[Material],
    textures: &[Texture],
    samples: u32,
    seed: u64,
) -> Vec<OrientedLight> {
    area_lights_moving(geometry, materials, textures, samples, seed).0
}

/// [`area_lights`] and each light's displacement over the shutter, the motion of its point
/// of its triangle (empty in a static scene: see [`LightSet::motion`](crate::lights::LightSet::motion)).
/// A moving emitter carries its samples with it, so that at every time they sample the
/// emitter where it is; only translation moves meshes, so their normals stay.
pub fn area_lights_moving(
    geometry: &Geometry,
    materials: &[Material],
    textures: &[Texture],
    samples: u32,
    seed: u64,
) -> (Vec<OrientedLight>, Vec<Vec3>) {
    let pieces = pieces(geometry, materials, textures);
    if samples == 0 || pieces.is_empty() {
        return (Vec::new(), Vec::new());
    }
    // Power CDF in f64: millions of triangles must not lose the small ones to rounding.
    let mut cdf = Vec::with_capacity(pieces.len());
    let mut total = 0.0f64;
    for p in &pieces {
        total += luminance(p.energy) as f64;
        cdf.push(total);
    }
    let n = samples as usize;
    let mut counts = vec![0u32; pieces.len()];
    let mut piece = 0;
    for k in 0..n {
        let u = (k as f64 + Rng::new(seed, Stream::AreaLights, &[0, k as u64]).next_f32() as f64)
            / n as f64
            * total;
        while piece + 1 < pieces.len() && cdf[piece] <= u {
            piece += 1;
        }
        counts[piece] += 1;
    }

    let mut lights = Vec::with_capacity(n);
    let mut motion = Vec::new();
    let moves = geometry.moves();
    let mut pending = Vec3::ZERO;
    let mut radiances = Vec::new();
    for (p, &count) in pieces.iter().zip(&counts) {
        if count == 0 {
            pending += p.energy;
            continue;
        }
        let material = &materials[geometry.triangle_materials[p.tri] as usize];
        let normal = geometry.scaled_normal(p.tri).normalize();
        // Untextured triangles keep the key they had before textures were supported, so that
        // their samples (and every figure measured with them) stay the same.
        let mut rng = match material.emission_texture {
            None => Rng::new(seed, Stream::AreaLights, &[1, p.tri as u64]),
            Some(_) => Rng::new(seed, Stream::AreaLights, &[1, p.tri as u64, p.sub as u64]),
        };
        let shift = rng.next_f32();
        let first = lights.len();
        radiances.clear();
        for i in 0..count {
            let x = (i as f32 + rng.next_f32()) / count as f32;
            let y = (radical_inverse_base2(i) + shift).fract();
            let (s1, s2) = square_to_triangle(Vec2::new(x.min(1.0 - f32::EPSILON), y));
            let [a, b, c] = p.corners;
            let bary = a * (1.0 - s1 - s2) + b * s1 + c * s2;
            radiances.push(emitted(geometry, material, textures, p.tri, bary));
            if moves {
                motion.push(geometry.motion_at(p.tri, bary.x, bary.y));
            }
            lights.push(OrientedLight {
                position: geometry.point(p.tri, bary.x, bary.y),
                normal,
                intensity: Vec3::ZERO,
                clamp_distance_squared: 0.0,
            });
        }
        let sum: Vec3 = radiances.iter().sum();
        for (light, &le) in lights[first..].iter_mut().zip(&radiances) {
            light.intensity = Vec3::from_array(std::array::from_fn(|c| {
                if sum[c] > 0.0 {
                    le[c] * (p.energy[c] / sum[c])
                } else {
                    p.energy[c] / count as f32
                }
            }));
        }
        lights[first].intensity += pending;
        pending = Vec3::ZERO;
    }
    if let Some(last) = lights.last_mut() {
        last.intensity += pending;
    }
    (lights, motion)
}

/// The emitted radiance of triangle `tri` at barycentrics `bary`.
fn emitted(
    geometry: &Geometry,
    material: &Material,
    textures: &[Texture],
    tri: usize,
    bary: Vec2,
) -> Vec3 {
    match material.emission_texture {
        Some(t) => material.emission * textures[t].sample(geometry.uv(tri, bary.x, bary.y)),
        None => material.emission,
    }
}

/// Calls `f` with the corners of each of the n^2 congruent sub-triangles of the triangle with
/// corners `corners` (in any 2D coordinates), n - 1 rows of them upside down.
fn sub_triangles(corners: [Vec2; 3], n: u32, mut f: impl FnMut([Vec2; 3])) {
    let [a, b, c] = corners;
    let step = 1.0 / n as f32;
    let at = |i: u32, j: u32| {
        let (s, t) = (i as f32 * step, j as f32 * step);
        a * (1.0 - s - t) + b * s + c * t
    };
    for i in 0..n {
        for j in 0..n - i {
            f([at(i, j), at(i + 1, j), at(i, j + 1)]);
            if i + j + 1 < n {
                f([at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
    }
}

/// The emitting pieces of every triangle, with their energies.
fn pieces(geometry: &Geometry, materials: &[Material], textures: &[Texture]) -> Vec<Piece> {
    let mut pieces = Vec::new();
    for tri in 0..geometry.triangles.len() {
        let material = &materials[geometry.triangle_materials[tri] as usize];
        let area = geometry.area(tri);
        if luminance(material.emission) <= 0.0 || area.is_nan() || area <= 0.0 {
            continue;
        }
        let whole = [Vec2::ZERO, Vec2::X, Vec2::Y];
        let Some(t) = material.emission_texture else {
            pieces.push(Piece {
                tri,
                sub: 0,
                corners: whole,
                energy: material.emission * area,
            });
            continue;
        };
        let (w, h) = textures[t].size();
        let texels = Vec2::new(w as f32, h as f32);
        let [ua, ub, uc] = [Vec2::ZERO, Vec2::X, Vec2::Y].map(|b| geometry.uv(tri, b.x, b.y));
        let longest = [ub - ua, uc - ub, ua - uc]
            .iter()
            .map(|e| (*e * texels).length())
            .fold(0.0f32, f32::max);
        let n = ((longest * PIECES_PER_TEXEL).ceil() as u32).clamp(1, MAX_PIECES_PER_EDGE);
        let m = ((longest * QUADRATURE_PER_TEXEL / n as f32).ceil() as u32)
            .clamp(1, (MAX_QUADRATURE_PER_EDGE / n).max(1));
        let quadrature_area = area / (n * n * m * m) as f32;
        let mut sub = 0;
        sub_triangles([Vec2::ZERO, Vec2::X, Vec2::Y], n, |corners| {
            let mut energy = Vec3::ZERO;
            sub_triangles(corners, m, |[a, b, c]| {
                energy += [(a + b) * 0.5, (b + c) * 0.5, (c + a) * 0.5]
                    .iter()
                    .map(|&mid| emitted(geometry, material, textures, tri, mid))
                    .sum::<Vec3>();
            });
            energy *= quadrature_area / 3.0;
            if luminance(energy) > 0.0 {
                pieces.push(Piece {
                    tri,
                    sub,
                    corners,
                    energy,
                });
            }
            sub += 1;
        });
    }
    pieces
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
            motion: Vec::new(),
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
                let lights = area_lights(&g, &m, &[], n, 9);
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
        for l in area_lights(&g, &m, &[], 500, 2) {
            assert!(l.position.y.abs() < 1e-6);
            assert!((l.normal - Vec3::Y).length() < 1e-6, "{}", l.normal);
        }
    }

    #[test]
    fn shares_follow_power() {
        let (g, m) = two_emitters(1.0);
        let lights = area_lights(&g, &m, &[], 10_000, 4);
        let big = lights.iter().filter(|l| l.position.x < 2.0).count() as f64;
        let p0 = luminance(m[0].emission) as f64 * g.area(0) as f64;
        let p1 = luminance(m[1].emission) as f64 * g.area(1) as f64;
        let expected = 10_000.0 * p0 / (p0 + p1);
        assert!((big - expected).abs() <= 1.0, "{big} vs {expected}");
    }

    /// A 2 x 3 quad in the y = 0 plane facing +y, its UVs covering the texture once, with
    /// emission Ke times `texture`.
    fn textured_quad(texture: Texture, ke: Vec3) -> (Geometry, Vec<Material>, Vec<Texture>) {
        let mut m = Material::diffuse("screen", Vec3::ZERO);
        m.emission = ke;
        m.emission_texture = Some(0);
        let g = Geometry {
            positions: vec![
                Vec3::ZERO,
                Vec3::new(2.0, 0.0, 0.0),
                Vec3::new(2.0, 0.0, -3.0),
                Vec3::new(0.0, 0.0, -3.0),
            ],
            uvs: vec![Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            triangle_materials: vec![0, 0],
            motion: Vec::new(),
        };
        (g, vec![m], vec![texture])
    }

    /// A seeded texture with texels over four orders of magnitude and some black ones.
    fn noisy_texture(w: usize, h: usize) -> Texture {
        let mut rng = Rng::new(5, Stream::Camera, &[]);
        let texels = (0..w * h)
            .map(|_| {
                let mut c = || {
                    if rng.next_f32() < 0.1 {
                        0.0
                    } else {
                        10f32.powf(rng.next_f32() * 4.0 - 2.0)
                    }
                };
                Vec3::new(c(), c(), c())
            })
            .collect();
        Texture::new(w, h, texels)
    }

    #[test]
    fn textured_energy_is_the_integral_of_the_texture() {
        // The bilinear, repeating interpolant integrates over one period to the mean texel:
        // the quad's energy is Ke * mean * area, whatever the texture.
        for (w, h) in [(1, 1), (4, 3), (16, 16), (7, 40)] {
            let texture = noisy_texture(w, h);
            let mean: Vec3 = (0..h)
                .flat_map(|y| (0..w).map(move |x| (x, y)))
                .map(|(x, y)| {
                    texture.sample(Vec2::new(
                        (x as f32 + 0.5) / w as f32,
                        1.0 - (y as f32 + 0.5) / h as f32,
                    ))
                })
                .sum::<Vec3>()
                / (w * h) as f32;
            let ke = Vec3::new(2.0, 1.0, 0.5);
            let (g, m, t) = textured_quad(texture, ke);
            let want = ke * mean * 6.0;
            for n in [1, 10, 4608] {
                let got = total(&area_lights(&g, &m, &t, n, 3));
                for c in 0..3 {
                    let rel = (got[c] - want[c] as f64).abs() / want[c] as f64;
                    assert!(
                        rel <= 1e-4,
                        "{w}x{h}, {n} samples, channel {c}: {} vs {} ({rel:e})",
                        got[c],
                        want[c]
                    );
                }
            }
        }
    }

    #[test]
    fn textured_samples_follow_the_emitted_power() {
        // Left half of the texture 100 times brighter than the right: the samples' share on
        // the left must match the left half's share of the energy (integrated finely here).
        let mut texels = vec![Vec3::ONE; 8 * 2];
        for row in texels.chunks_mut(8) {
            row[..4].fill(Vec3::splat(100.0));
        }
        let texture = Texture::new(8, 2, texels);
        let fine = 2000;
        let (mut left, mut all) = (0.0f64, 0.0f64);
        for i in 0..fine {
            for j in 0..fine {
                let uv = Vec2::new(
                    (i as f32 + 0.5) / fine as f32,
                    (j as f32 + 0.5) / fine as f32,
                );
                let e = luminance(texture.sample(uv)) as f64;
                all += e;
                if uv.x < 0.5 {
                    left += e;
                }
            }
        }
        let (g, m, t) = textured_quad(texture, Vec3::ONE);
        let n = 10_000;
        let lights = area_lights(&g, &m, &t, n, 8);
        // u = x / 2 on this quad.
        let on_left = lights.iter().filter(|l| l.position.x < 1.0).count() as f64;
        let expected = n as f64 * left / all;
        // Samples are uniform within a piece, and the pieces (1/17 of the quad across here)
        // do not line up with the texture's edges: the pieces across the bright-to-dim edge
        // misplace a fraction of a column's samples, under 1% of them.
        assert!(
            (on_left - expected).abs() <= 0.01 * n as f64,
            "{on_left} vs {expected}"
        );
        // Without the texture the left half would get 50%.
        assert!(on_left > 0.9 * n as f64);
    }
}
