//! The scene's portals as one shading point sees them, for the cut's bounds: each portal
//! inside a cone of directions from the point, so that a cluster of directional lights none
//! of whose directions toward the point meets a cone is bounded by 0 and leaves the cut
//! without a ray (its lights' rays would all miss every portal, and each is taken as
//! blocked: `ShadingPoint::directional`).

use glam::{Vec3, Vec3A};

use crate::embree::offset_scale;
use crate::math::Aabb;
use crate::scene::{MAX_PORTAL_GROUPS, Portals};

/// One group of portals' cone from the point: unit axis, cosine and sine of the half-angle.
#[derive(Clone, Copy, Debug)]
struct PortalCone {
    axis: Vec3A,
    cos: f32,
    sin: f32,
}

/// The cones of a scene's portals from one point.
#[derive(Clone, Copy, Debug)]
pub struct PortalCones {
    cones: [PortalCone; MAX_PORTAL_GROUPS],
    len: usize,
}

impl PortalCones {
    /// The cones of `portals` from the shading point `p`, one per group: each around the
    /// group's sphere (which holds its portals widened by their slack) widened by the lift of
    /// a shadow ray's origin off the surface (a ray from the lifted origin through the portal
    /// is a ray from `p` through the sphere); `None` without portals, or where `p` is inside
    /// a sphere (there every direction may get out).
    pub fn new(portals: &Portals, p: Vec3) -> Option<PortalCones> {
        PortalCones::around(portals, Aabb::point(p))
    }

    /// The cones of `portals` from every point of `bbox` (a gather cluster's box): those of
    /// its centre with each sphere widened by the box's half-diagonal, and the lift that of
    /// the box's largest coordinates. A ray from a point q of the box through a portal's
    /// sphere, moved to start at the centre c, passes within |c - q| of the same point of
    /// the sphere: its direction is one from c through the sphere widened by |c - q|. For a
    /// point, [`PortalCones::new`] (the same bits).
    pub fn around(portals: &Portals, bbox: Aabb) -> Option<PortalCones> {
        if portals.is_empty() {
            return None;
        }
        let p = bbox.centre();
        let spread = 0.5 * bbox.diagonal_squared().sqrt();
        let none = PortalCone {
            axis: Vec3A::Z,
            cos: -1.0,
            sin: 0.0,
        };
        let mut cones = [none; MAX_PORTAL_GROUPS];
        let lift = offset_scale(bbox.min.abs().max(bbox.max.abs()));
        for (cone, group) in cones.iter_mut().zip(portals.groups()) {
            // 1e-5 of the radius for rounding.
            let radius = (group.radius + lift + spread) * (1.0 + 1e-5);
            let centre = group.centre;
            let to = centre - p;
            let distance = to.length();
            if distance <= radius {
                return None;
            }
            let sin = radius / distance;
            *cone = PortalCone {
                axis: Vec3A::from(to / distance),
                cos: (1.0 - sin * sin).sqrt(),
                sin,
            };
        }
        Some(PortalCones {
            cones,
            len: portals.groups().len(),
        })
    }

    /// Whether the ray from `origin` (a shadow ray's, lifted off the point these cones are
    /// from) along unit `dir` passes through one of `portals` (the ones these cones were made
    /// of): [`Portals::group_admits`] for the groups whose cone holds `dir`, the others
    /// missed for a dot product each.
    pub fn admit(&self, portals: &Portals, origin: Vec3, dir: Vec3) -> bool {
        let d = Vec3A::from(dir);
        self.cones[..self.len]
            .iter()
            .zip(portals.groups())
            .any(|(k, g)| d.dot(k.axis) >= k.cos - 1e-5 && portals.group_admits(g, origin, dir))
    }

    /// Whether a unit direction in the box of centre `centre` and half-extent `half`
    /// (toward a cluster's directional lights) may pass through a portal: within the half-
    /// angle of some cone plus the box's own angular radius about its centre's direction,
    /// asin(|half| / |centre|). Every direction may where the box holds the origin.
    pub fn may_pass(&self, centre: Vec3A, half: Vec3A) -> bool {
        let (c, h) = (centre.length(), half.length());
        if c <= h {
            return true;
        }
        let axis = centre / c;
        let sin = h / c;
        let cos = (1.0 - sin * sin).sqrt();
        // cos(a + b) = cos a cos b - sin a sin b, less 1e-5 for the rounding of the unit
        // vectors and of the cones (both half-angles below pi / 2: the sum below pi).
        self.cones[..self.len]
            .iter()
            .any(|k| axis.dot(k.axis) >= cos * k.cos - sin * k.sin - 1e-5)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Portal, may_reach_infinity, ray_through_portal};
    use proptest::prelude::*;

    proptest! {
        // About a fifth of the cases are left out (thin portals, grazing rays).
        #![proptest_config(ProptestConfig {
            cases: 100_000,
            max_global_rejects: 100_000,
            ..ProptestConfig::default()
        })]

        /// The bound is conservative: a box of directions toward directional lights that
        /// holds one that the portal admits (from a point within 1,000 units of it) may pass.
        #[test]
        fn a_box_holding_a_direction_through_a_portal_may_pass(
            (portal, point, w, distance) in ray_through_portal(),
            others in prop::collection::vec(prop::array::uniform3(-1.0f32..1.0), 0..4),
        ) {
            let p = point - distance * w;
            // Made in f32, the ray may just miss a thin portal it grazes (see the portal's
            // own test): the cones must hold what `admits` lets through.
            prop_assume!(portal.admits(p, w));
            let Some(cones) = PortalCones::new(&Portals::new(vec![portal]), p) else {
                return Ok(());
            };
            // The box of w and some other unit directions.
            let mut lo = Vec3A::from(w);
            let mut hi = lo;
            for o in others {
                let o = Vec3A::from(o).normalize_or_zero();
                if o != Vec3A::ZERO {
                    (lo, hi) = (lo.min(o), hi.max(o));
                }
            }
            prop_assert!(cones.may_pass(0.5 * (lo + hi), 0.5 * (hi - lo)));
        }

        /// The same from any point of a box (a gather cluster's): the cones around the box
        /// hold every direction a portal admits from a point in it.
        #[test]
        fn a_box_of_points_sees_every_direction_through_a_portal_from_any_of_them(
            (portal, point, w, distance) in ray_through_portal(),
            below in prop::array::uniform3(0.0f32..50.0),
            above in prop::array::uniform3(0.0f32..50.0),
        ) {
            let q = point - distance * w;
            prop_assume!(portal.admits(q, w));
            let bbox = Aabb {
                min: q - Vec3::from(below),
                max: q + Vec3::from(above),
            };
            prop_assume!(bbox.contains(q));
            let Some(cones) = PortalCones::around(&Portals::new(vec![portal]), bbox) else {
                return Ok(());
            };
            let w = Vec3A::from(w);
            prop_assert!(cones.may_pass(w, Vec3A::ZERO));
            prop_assert!(cones.admit(&Portals::new(vec![portal]), q, w.into()));
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 20_000,
            max_global_rejects: 100_000,
            ..ProptestConfig::default()
        })]

        /// Among many portals (more than a cone each), grouped: the group's cone still holds
        /// every direction one of them admits, and the ray's test still finds it.
        #[test]
        fn a_direction_through_one_of_many_portals_passes_its_groups_cone(
            (portal, point, w, distance) in ray_through_portal(),
            others in prop::collection::vec(
                (prop::array::uniform3(-100.0f32..100.0), prop::array::uniform3(-10.0f32..10.0)),
                MAX_PORTAL_GROUPS..3 * MAX_PORTAL_GROUPS,
            ),
            at in 0usize..1000,
        ) {
            let p = point - distance * w;
            prop_assume!(portal.admits(p, w));
            let mut list: Vec<Portal> = others
                .into_iter()
                .map(|(corner, u)| Portal {
                    corner: corner.into(),
                    u: u.into(),
                    v: Vec3::from(u).cross(Vec3::Z) + Vec3::Z,
                })
                .collect();
            list.insert(at % list.len(), portal);
            let portals = Portals::new(list);
            prop_assert_eq!(portals.groups().len(), MAX_PORTAL_GROUPS);
            prop_assert!(may_reach_infinity(&portals, p, w));
            let Some(cones) = PortalCones::new(&portals, p) else {
                return Ok(());
            };
            prop_assert!(cones.may_pass(Vec3A::from(w), Vec3A::ZERO));
            prop_assert!(cones.admit(&portals, p, w));
        }
    }

    #[test]
    fn the_cones_of_a_point_are_those_of_its_box() {
        let window = Portal {
            corner: Vec3::new(-1.0, 2.0, 10.0),
            u: Vec3::new(2.0, 0.0, 0.0),
            v: Vec3::new(0.0, 2.0, 0.0),
        };
        let p = Vec3::new(0.3, -0.7, 1.1);
        let (a, b) = (
            PortalCones::new(&Portals::new(vec![window]), p).unwrap(),
            PortalCones::around(&Portals::new(vec![window]), Aabb::point(p)).unwrap(),
        );
        let k = |c: &PortalCones| (c.cones[0].axis, c.cones[0].cos, c.cones[0].sin);
        assert_eq!(k(&a), k(&b));
        // A box around the point widens the cone; one that reaches into the portal's
        // sphere has none.
        let wide = PortalCones::around(
            &Portals::new(vec![window]),
            Aabb {
                min: p - Vec3::splat(0.5),
                max: p + Vec3::splat(0.5),
            },
        )
        .unwrap();
        assert!(wide.cones[0].cos < a.cones[0].cos);
        let reaching = Aabb {
            min: Vec3::new(-0.5, -0.7, 1.1),
            max: Vec3::new(0.5, 3.0, 10.0),
        };
        assert!(PortalCones::around(&Portals::new(vec![window]), reaching).is_none());
    }

    #[test]
    fn a_box_of_directions_away_from_every_portal_is_culled() {
        let window = Portal {
            corner: Vec3::new(-1.0, 2.0, 10.0),
            u: Vec3::new(2.0, 0.0, 0.0),
            v: Vec3::new(0.0, 2.0, 0.0),
        };
        let cones = PortalCones::new(&Portals::new(vec![window]), Vec3::ZERO).unwrap();
        // Toward +z through the window, and toward -z away from it.
        assert!(cones.may_pass(Vec3A::new(0.0, 0.3, 1.0), Vec3A::splat(0.01)));
        assert!(!cones.may_pass(Vec3A::new(0.0, 0.3, -1.0), Vec3A::splat(0.1)));
        // A box round the origin holds every direction.
        assert!(cones.may_pass(Vec3A::ZERO, Vec3A::splat(0.1)));
        // No portals, or a point in one: no cones, no cull.
        assert!(PortalCones::new(&Portals::default(), Vec3::ZERO).is_none());
        assert!(PortalCones::new(&Portals::new(vec![window]), Vec3::new(0.0, 3.0, 10.0)).is_none());
    }
}
