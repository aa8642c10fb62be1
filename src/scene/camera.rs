//! The pinhole camera.

use glam::{Vec2, Vec3};

use crate::embree::Ray;

/// A pinhole camera. Film coordinates are pixels with (0, 0) the top-left corner of the image;
/// the image is not mirrored (looking toward -z with +y up, world +x is on the right).
#[derive(Clone, Debug)]
pub struct Camera {
    position: Vec3,
    forward: Vec3,
    /// Right vector scaled to half the image width at unit distance.
    right: Vec3,
    /// Up vector scaled to half the image height at unit distance.
    up: Vec3,
    width: f32,
    height: f32,
}

impl Camera {
    /// A camera at `position` looking at `look_at`, vertical field of view `fov_y_deg` degrees,
    /// for an image of `width` x `height` pixels. `None` if the view is degenerate (look_at at
    /// the position, up parallel to the view direction, or a field of view outside (0, 180)).
    pub fn new(
        position: Vec3,
        look_at: Vec3,
        up: Vec3,
        fov_y_deg: f32,
        width: u32,
        height: u32,
    ) -> Option<Camera> {
        let forward = (look_at - position).try_normalize()?;
        let right = forward.cross(up).try_normalize()?;
        let true_up = right.cross(forward);
        if !(fov_y_deg > 0.0 && fov_y_deg < 180.0) || width == 0 || height == 0 {
            return None;
        }
        let half_h = (fov_y_deg.to_radians() * 0.5).tan();
        let half_w = half_h * width as f32 / height as f32;
        Some(Camera {
            position,
            forward,
            right: right * half_w,
            up: true_up * half_h,
            width: width as f32,
            height: height as f32,
        })
    }

    /// The eye ray through film position `film` (pixels, continuous).
    pub fn ray(&self, film: Vec2) -> Ray {
        let sx = 2.0 * film.x / self.width - 1.0;
        let sy = 1.0 - 2.0 * film.y / self.height;
        let dir = (self.forward + self.right * sx + self.up * sy).normalize();
        Ray {
            origin: self.position,
            dir,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn image_is_not_mirrored_and_top_row_is_up() {
        let c = Camera::new(Vec3::ZERO, -Vec3::Z, Vec3::Y, 90.0, 200, 100).unwrap();
        let centre = c.ray(Vec2::new(100.0, 50.0)).dir;
        assert!((centre - -Vec3::Z).length() < 1e-6);
        // The right edge looks toward +x, the top edge toward +y.
        assert!(c.ray(Vec2::new(200.0, 50.0)).dir.x > 0.5);
        assert!(c.ray(Vec2::new(100.0, 0.0)).dir.y > 0.0);
        // 90 degrees vertical: the top edge is at 45 degrees.
        let top = c.ray(Vec2::new(100.0, 0.0)).dir;
        assert!((top.y - top.z.abs()).abs() < 1e-6);
    }

    #[test]
    fn degenerate_views_are_rejected() {
        assert!(Camera::new(Vec3::ZERO, Vec3::ZERO, Vec3::Y, 40.0, 10, 10).is_none());
        assert!(Camera::new(Vec3::ZERO, Vec3::Y, Vec3::Y, 40.0, 10, 10).is_none());
        assert!(Camera::new(Vec3::ZERO, Vec3::Z, Vec3::Y, 180.0, 10, 10).is_none());
    }
}
