//! The camera: a pinhole, or a thin lens for depth of field.

use glam::{Vec2, Vec3};

use crate::embree::Ray;
use crate::limits::MAX_COORDINATE;
use crate::sampling::square_to_disk;

/// A pinhole camera, or a thin lens when its aperture is open. Film coordinates are pixels
/// with (0, 0) the top-left corner of the image; the image is not mirrored (looking toward -z
/// with +y up, world +x is on the right).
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
    lens: Lens,
    /// The unit right and up vectors. Kept, not recovered from `right` and `up`: at a field
    /// of view of 1e-30 degrees their squared lengths underflow to 0, and normalising them
    /// gave NaN eye rays (found by the prepared-file fuzz target).
    axes: (Vec3, Vec3),
    /// `axes` scaled to the aperture radius: the lens disk's axes.
    aperture: (Vec3, Vec3),
}

/// A thin lens (Pharr, Jakob and Humphreys, PBRT 3rd ed., section 6.2.3): every ray through
/// a film position passes through the same point of the plane of focus, wherever it leaves
/// the lens, so that a point at depth d off that plane is spread over a disk of radius
/// `aperture_radius * |d - focus_distance| / focus_distance` (world units, measured in the
/// plane at depth d).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Lens {
    /// Radius of the aperture, world units; 0 is a pinhole.
    pub aperture_radius: f32,
    /// Distance of the plane of focus along the view direction, world units (> 0).
    pub focus_distance: f32,
}

impl Lens {
    /// A pinhole: every ray leaves from the camera position.
    pub const PINHOLE: Lens = Lens {
        aperture_radius: 0.0,
        focus_distance: 1.0,
    };

    /// Whether rays leave from more than one point.
    pub fn is_open(&self) -> bool {
        self.aperture_radius > 0.0
    }
}

/// The farthest plane of focus, world units. Only the eye rays' directions depend on it
/// (toward the position plus at most about 10^6 times it, at a field of view just under 180
/// degrees, far inside f32), and the default (the distance to `look_at`, up to 3.5e15 within
/// the coordinate limit) must pass.
pub const MAX_FOCUS_DISTANCE: f32 = 1e20;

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
            lens: Lens::PINHOLE,
            axes: (right, true_up),
            aperture: (Vec3::ZERO, Vec3::ZERO),
        })
    }

    /// The same camera with a thin lens; `None` unless the aperture radius is in [0,
    /// [`MAX_COORDINATE`]] and the focus distance in (0, [`MAX_FOCUS_DISTANCE`]]. An eye ray
    /// leaves from up to the aperture radius off the camera's position, and Embree aborts on
    /// a ray whose origin is beyond 1.8e18 (a prepared file whose aperture was damaged to
    /// 6e23 did: found by the prepared-file fuzz target).
    pub fn with_lens(self, lens: Lens) -> Option<Camera> {
        let valid = (0.0..=MAX_COORDINATE).contains(&lens.aperture_radius)
            && lens.focus_distance > 0.0
            && lens.focus_distance <= MAX_FOCUS_DISTANCE;
        let r = lens.aperture_radius;
        let aperture = (self.axes.0 * r, self.axes.1 * r);
        valid.then_some(Camera {
            lens,
            aperture,
            ..self
        })
    }

    /// The lens.
    pub fn lens(&self) -> Lens {
        self.lens
    }

    /// The eye ray through film position `film` (pixels, continuous) from the centre of the
    /// lens.
    pub fn ray(&self, film: Vec2) -> Ray {
        self.lens_ray(film, Vec2::splat(0.5))
    }

    /// The eye ray through film position `film` leaving the lens at `lens` (a point of the
    /// unit square, mapped uniformly onto the aperture disk; (0.5, 0.5) is the centre), at
    /// shutter time 0 (the sensor sets the time).
    pub fn lens_ray(&self, film: Vec2, lens: Vec2) -> Ray {
        let sx = 2.0 * film.x / self.width - 1.0;
        let sy = 1.0 - 2.0 * film.y / self.height;
        let through = self.forward + self.right * sx + self.up * sy;
        if !self.lens.is_open() {
            return Ray {
                origin: self.position,
                dir: through.normalize(),
                time: 0.0,
            };
        }
        // `through` has unit length along the view direction: the ray from the centre meets
        // the plane of focus at `focus_distance` times it.
        let focus = self.position + through * self.lens.focus_distance;
        let disk = square_to_disk(lens);
        let offset = self.aperture.0 * disk.x + self.aperture.1 * disk.y;
        let origin = self.position + offset;
        // With a plane of focus far closer than the position is to the world's origin
        // (1.1e-14 at 800 units: a damaged prepared file, found by its fuzz target) the
        // focus point rounds onto the origin and the difference is 0. Taken relative to
        // the camera it is not; and should that vanish too, the pinhole's direction.
        let dir = (focus - origin)
            .try_normalize()
            .or_else(|| (through * self.lens.focus_distance - offset).try_normalize())
            .unwrap_or_else(|| through.normalize());
        Ray {
            origin,
            dir,
            time: 0.0,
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

    /// Where `ray` meets the plane z = `z`.
    fn at_depth(ray: &Ray, z: f32) -> Vec3 {
        ray.origin + ray.dir * ((z - ray.origin.z) / ray.dir.z)
    }

    #[test]
    fn thin_lens_focuses_its_plane_and_blurs_others_by_the_circle_of_confusion() {
        let (radius, focus) = (0.25, 10.0);
        let c = Camera::new(Vec3::ZERO, -Vec3::Z, Vec3::Y, 40.0, 64, 48)
            .unwrap()
            .with_lens(Lens {
                aperture_radius: radius,
                focus_distance: focus,
            })
            .unwrap();
        let pinhole = Camera::new(Vec3::ZERO, -Vec3::Z, Vec3::Y, 40.0, 64, 48).unwrap();
        let film = Vec2::new(13.3, 40.7);
        let sharp = at_depth(&pinhole.ray(film), -focus);
        // At the plane of focus every lens position meets the pinhole's point; at depth d
        // they spread to radius * |d - focus| / focus around the pinhole's point there.
        for d in [4.0f32, 25.0] {
            let centre = at_depth(&pinhole.ray(film), -d);
            let coc = radius * (d - focus).abs() / focus;
            let mut farthest = 0.0f32;
            for i in 0..64 {
                for j in 0..64 {
                    let u = Vec2::new((i as f32 + 0.5) / 64.0, (j as f32 + 0.5) / 64.0);
                    let ray = c.lens_ray(film, u);
                    assert!((ray.origin.length()) <= radius * (1.0 + 1e-5));
                    assert!((at_depth(&ray, -focus) - sharp).length() < 1e-4);
                    farthest = farthest.max((at_depth(&ray, -d) - centre).length());
                }
            }
            // The outermost samples sit half a stratum inside the rim: within 1%.
            assert!(
                (farthest - coc).abs() < 0.01 * coc,
                "depth {d}: spread {farthest}, circle of confusion {coc}"
            );
        }
        // A closed aperture is the pinhole.
        let closed = c.clone().with_lens(Lens::PINHOLE).unwrap();
        assert_eq!(
            closed.lens_ray(film, Vec2::new(0.1, 0.9)).dir,
            pinhole.ray(film).dir
        );
        assert!(
            c.clone()
                .with_lens(Lens {
                    aperture_radius: -1.0,
                    focus_distance: 1.0
                })
                .is_none()
        );
        assert!(
            c.clone()
                .with_lens(Lens {
                    aperture_radius: 1.0,
                    focus_distance: 0.0
                })
                .is_none()
        );
        // An aperture or a focus beyond the coordinate limit: eye rays Embree would abort on.
        for (aperture_radius, focus_distance) in [(6e23, 1.0), (1.0, 1e21), (1e15, 1e20)] {
            let lens = Lens {
                aperture_radius,
                focus_distance,
            };
            assert_eq!(c.clone().with_lens(lens).is_some(), aperture_radius == 1e15);
        }
    }

    #[test]
    fn a_lens_on_the_narrowest_view_gives_finite_rays() {
        // The field of view the prepared-file fuzz target made of a damaged 39.3 degrees.
        let lens = Lens {
            aperture_radius: 1.8e-40,
            focus_distance: 800.0,
        };
        let c = Camera::new(Vec3::ZERO, -Vec3::Z, Vec3::Y, 4.8e-31, 3, 2)
            .and_then(|c| c.with_lens(lens))
            .unwrap();
        let ray = c.lens_ray(Vec2::new(2.5, 0.5), Vec2::new(0.9, 0.1));
        assert!(ray.origin.is_finite() && ray.dir.is_finite(), "{ray:?}");
        assert!((ray.dir - -Vec3::Z).length() < 1e-6);
        // A plane of focus 1.1e-14 in front of a camera 800 units from the world's origin
        // (the fuzz target's second such finding): the focus point rounds onto the origin.
        let near = Lens {
            aperture_radius: 3.12e-43,
            focus_distance: 1.11e-14,
        };
        let pinhole = Camera::new(
            Vec3::new(278.0, 273.0, -800.0),
            Vec3::new(278.0, 273.0, 0.0),
            Vec3::Y,
            39.3,
            3,
            2,
        )
        .unwrap();
        let c = pinhole.clone().with_lens(near).unwrap();
        for film in [
            Vec2::new(0.5, 0.5),
            Vec2::new(1.5, 1.0),
            Vec2::new(2.9, 1.9),
        ] {
            let ray = c.lens_ray(film, Vec2::new(0.9, 0.1));
            // Through a focus point at the lens: the pinhole's direction.
            assert!((ray.dir - pinhole.ray(film).dir).length() < 1e-6, "{ray:?}");
        }
    }

    #[test]
    fn degenerate_views_are_rejected() {
        assert!(Camera::new(Vec3::ZERO, Vec3::ZERO, Vec3::Y, 40.0, 10, 10).is_none());
        assert!(Camera::new(Vec3::ZERO, Vec3::Y, Vec3::Y, 40.0, 10, 10).is_none());
        assert!(Camera::new(Vec3::ZERO, Vec3::Z, Vec3::Y, 180.0, 10, 10).is_none());
    }
}
