//! Geometric primitives shared by the light trees and the bounds (boxes and cones), and an
//! exponential for the Ward lobe.

mod aabb;
mod cone;

pub use aabb::Aabb;
pub use cone::{Cone, angle_between};

/// e^x in single precision: `x.exp()`, bit for bit, without the C library's slow path for a
/// result that underflows to 0 (it reports the underflow through `errno`). Below x = -104 the
/// result is 0: e^-104 is less than half the smallest subnormal float. The Ward lobe's
/// exp(-tan^2 theta_h / a^2) is there for most directions of a narrow lobe (a = 0.08: every
/// theta_h over 39 degrees); on grand-central the slow path was 0.9% of a lightcuts render
/// (perf: `xflowf`).
pub fn exp_or_zero(x: f32) -> f32 {
    if x < -104.0 { 0.0 } else { x.exp() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_or_zero_has_the_bits_of_exp() {
        // Every float from -120 to -90 (where the result reaches 0), then a spread of others.
        let (mut x, end) = (-120.0f32, -90.0f32);
        while x < end {
            assert_eq!(exp_or_zero(x).to_bits(), x.exp().to_bits(), "x = {x}");
            x = f32::from_bits(x.to_bits() - 1);
        }
        for x in [
            f32::NEG_INFINITY,
            -1e30,
            -104.0,
            -103.97,
            -1.0,
            0.0,
            -0.0,
            1.0,
            88.0,
            f32::NAN,
        ] {
            assert_eq!(exp_or_zero(x).to_bits(), x.exp().to_bits(), "x = {x}");
        }
        assert_eq!(exp_or_zero(-104.5), 0.0);
    }
}
