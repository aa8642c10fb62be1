//! Maps from the unit square to sampling domains.

use std::f32::consts::PI;

use glam::{Vec2, Vec3};

/// Barycentric weights (b1, b2) of the second and third vertex for a point of the unit square,
/// uniform over the triangle by area. The square-root parametrisation keeps strata of the
/// square as compact regions of the triangle (Shirley and Chiu 1997).
pub fn square_to_triangle(u: Vec2) -> (f32, f32) {
    let s = u.x.sqrt();
    (s * (1.0 - u.y), s * u.y)
}

/// A point of the unit disk, uniform by area (polar map; strata stay compact enough for the
/// few uses here).
pub fn square_to_disk(u: Vec2) -> Vec2 {
    let r = u.x.sqrt();
    let phi = 2.0 * PI * u.y;
    Vec2::new(r * phi.cos(), r * phi.sin())
}

/// A unit vector of the +z hemisphere with density cos(theta) / pi (Malley's method: the disk
/// projected up).
pub fn square_to_cosine_hemisphere(u: Vec2) -> Vec3 {
    let d = square_to_disk(u);
    Vec3::new(d.x, d.y, (1.0 - d.length_squared()).max(0.0).sqrt())
}

/// A unit vector uniform over the sphere.
pub fn square_to_sphere(u: Vec2) -> Vec3 {
    let z = 1.0 - 2.0 * u.x;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * PI * u.y;
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// `local` (z along `n`) in the frame of unit `n`.
pub fn to_frame(n: Vec3, local: Vec3) -> Vec3 {
    let (t, b) = n.any_orthonormal_pair();
    t * local.x + b * local.y + n * local.z
}

/// The base-2 radical inverse of `i` (van der Corput), in [0, 1).
pub fn radical_inverse_base2(i: u32) -> f32 {
    (i.reverse_bits() >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
}

/// The radical inverse of `i` in a prime `base` (Halton 1960), in [0, 1): the digits of `i`
/// mirrored about the radix point.
pub fn radical_inverse(base: u32, mut i: u32) -> f32 {
    let inv = 1.0 / base as f64;
    let (mut value, mut scale) = (0.0f64, inv);
    while i > 0 {
        value += (i % base) as f64 * scale;
        i /= base;
        scale *= inv;
    }
    // f64 then rounded down below 1: an f32 of 0.99999997 must not round up to 1.
    (value as f32).min(1.0 - f32::EPSILON / 2.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radical_inverse_mirrors_the_digits() {
        assert_eq!(radical_inverse(2, 6), radical_inverse_base2(6));
        // 7 = 21 in base 3: 0.12 in base 3 = 1/3 + 2/9.
        assert!((radical_inverse(3, 7) - (1.0 / 3.0 + 2.0 / 9.0)).abs() < 1e-7);
        // The first 25 points in base 5 are the 25 strata of width 1/25, one each.
        let mut seen = [false; 25];
        for i in 0..25 {
            seen[(radical_inverse(5, i) * 25.0) as usize] = true;
        }
        assert!(seen.iter().all(|&s| s));
        assert!(radical_inverse(3, u32::MAX) < 1.0);
    }

    #[test]
    fn triangle_warp_stays_inside_and_is_uniform() {
        // The mean of uniform barycentrics is (1/3, 1/3).
        let n = 256;
        let (mut s1, mut s2) = (0.0f64, 0.0f64);
        for i in 0..n {
            for j in 0..n {
                let (b1, b2) = square_to_triangle(Vec2::new(
                    (i as f32 + 0.5) / n as f32,
                    (j as f32 + 0.5) / n as f32,
                ));
                assert!(b1 >= 0.0 && b2 >= 0.0 && b1 + b2 <= 1.0 + 1e-6);
                s1 += b1 as f64;
                s2 += b2 as f64;
            }
        }
        let m = (n * n) as f64;
        assert!((s1 / m - 1.0 / 3.0).abs() < 1e-4 && (s2 / m - 1.0 / 3.0).abs() < 1e-4);
    }

    #[test]
    fn radical_inverse_values() {
        assert_eq!(radical_inverse_base2(0), 0.0);
        assert_eq!(radical_inverse_base2(1), 0.5);
        assert_eq!(radical_inverse_base2(2), 0.25);
        assert_eq!(radical_inverse_base2(3), 0.75);
    }

    #[test]
    fn direction_warps_have_their_densities() {
        // Means over a fine grid: cosine hemisphere E[z] = 2/3, sphere E[z] = 0 and E[z^2] =
        // 1/3, every vector unit.
        let n = 400;
        let (mut cz, mut sz, mut sz2) = (0.0f64, 0.0f64, 0.0f64);
        for i in 0..n {
            for j in 0..n {
                let u = Vec2::new((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
                let (c, s) = (square_to_cosine_hemisphere(u), square_to_sphere(u));
                assert!((c.length() - 1.0).abs() < 1e-5 && c.z >= 0.0);
                assert!((s.length() - 1.0).abs() < 1e-5);
                cz += c.z as f64;
                sz += s.z as f64;
                sz2 += (s.z * s.z) as f64;
            }
        }
        let m = (n * n) as f64;
        assert!((cz / m - 2.0 / 3.0).abs() < 1e-4, "{}", cz / m);
        assert!((sz / m).abs() < 1e-4);
        assert!((sz2 / m - 1.0 / 3.0).abs() < 1e-4);
        let f = to_frame(Vec3::new(0.0, 0.6, 0.8), Vec3::Z);
        assert!((f - Vec3::new(0.0, 0.6, 0.8)).length() < 1e-6);
    }
}
