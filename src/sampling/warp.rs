//! Maps from the unit square to sampling domains.

use glam::Vec2;

/// Barycentric weights (b1, b2) of the second and third vertex for a point of the unit square,
/// uniform over the triangle by area. The square-root parametrisation keeps strata of the
/// square as compact regions of the triangle (Shirley and Chiu 1997).
pub fn square_to_triangle(u: Vec2) -> (f32, f32) {
    let s = u.x.sqrt();
    (s * (1.0 - u.y), s * u.y)
}

/// The base-2 radical inverse of `i` (van der Corput), in [0, 1).
pub fn radical_inverse_base2(i: u32) -> f32 {
    (i.reverse_bits() >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
