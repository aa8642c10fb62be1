//! Colour helpers.

use glam::Vec3;

/// Rec. 709 luminance of linear RGB: the scalar that distributes light samples and measures
/// error.
pub fn luminance(c: Vec3) -> f32 {
    c.dot(Vec3::new(0.2126, 0.7152, 0.0722))
}
