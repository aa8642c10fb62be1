//! Portals: the openings through which all light from infinitely far away (the sun, the sky,
//! an environment map) reaches the inside of a closed interior. A scene that declares them
//! (`[[portal]]`) asserts that every path from a point the camera sees to a distant light
//! passes through one of them, so that a directional light whose ray misses every portal is
//! blocked without tracing its shadow ray, and the cut drops a cluster of them whose
//! directions miss every portal (`cuts::PortalCones`): the windows of an interior lit by the
//! sky, where nearly every sky ray would otherwise be traced only to hit a wall
//! (docs/benchmarks.md, issue 10: 95% of grand-central's and 99% of the kitchen's sky rays
//! are blocked). Where the assertion holds, a culled light contributes the zero its blocked
//! ray would have given: brute force is the same bit for bit.

use glam::Vec3;
use serde::{Deserialize, Serialize};

/// How far outside its edges a portal still admits a ray, as a fraction of each edge: the
/// opening in the mesh has the portal's corners only to f32 rounding (its vertices are
/// computed apart), and Embree rounds too, so a ray that Embree lets through just inside an
/// edge must never be culled, while one admitted just outside costs only its shadow ray.
pub const PORTAL_SLACK: f64 = 1e-3;

/// One portal: the parallelogram `corner + s u + t v`, s and t in [0, 1] (world units).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Portal {
    /// One corner.
    pub corner: Vec3,
    /// The edge from `corner` along which s runs.
    pub u: Vec3,
    /// The edge from `corner` along which t runs.
    pub v: Vec3,
}

impl Portal {
    /// Whether the edges span an area: not zero and not along one line to f32 rounding
    /// (|u x v| above 1e-6 of |u| |v|). A portal without one would block every distant light.
    pub fn spans_area(&self) -> bool {
        let (u, v) = (self.u.as_dvec3(), self.v.as_dvec3());
        u.cross(v).length() > 1e-6 * u.length() * v.length()
    }

    /// Whether the ray `origin + t dir`, t >= 0, may pass through the portal: `false` only
    /// where it certainly misses it (the parallelogram widened by [`PORTAL_SLACK`] of its edges, and
    /// its plane by as much behind the origin). The crossing by the Moller-Trumbore
    /// solution of `origin + t dir = corner + s u + r v`; a ray parallel to the portal's
    /// plane is admitted (it can only graze it). In f64, so that its own rounding (about
    /// 1e-16 of the coordinates) is nothing against the slack wherever the ray comes from.
    pub fn admits(&self, origin: Vec3, dir: Vec3) -> bool {
        let (u, v, dir) = (self.u.as_dvec3(), self.v.as_dvec3(), dir.as_dvec3());
        let p = dir.cross(v);
        let det = u.dot(p);
        if det == 0.0 {
            return true;
        }
        let inv = 1.0 / det;
        let q = origin.as_dvec3() - self.corner.as_dvec3();
        let s = q.dot(p) * inv;
        if !(-PORTAL_SLACK..=1.0 + PORTAL_SLACK).contains(&s) {
            return false;
        }
        let w = q.cross(u);
        let r = dir.dot(w) * inv;
        if !(-PORTAL_SLACK..=1.0 + PORTAL_SLACK).contains(&r) {
            return false;
        }
        // t in world units along the unit `dir`; a portal crossed behind the origin is
        // missed, up to the slack of its size (a point on the portal's own plane).
        let t = v.dot(w) * inv;
        t >= -PORTAL_SLACK * u.length().max(v.length())
    }
}

/// The most groups the scene's portals are gathered into: each shading point's cut sees a
/// cone per group ([`crate::cuts::PortalCones`]), so that a scene with hundreds of windows
/// costs a point no more than 32 cones, and a ray's test the members of the groups whose cone
/// holds it.
pub const MAX_PORTAL_GROUPS: usize = 32;

/// Portals near one another, tested together: the sphere that holds every one of them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PortalGroup {
    /// Its members: `members[first..end]` of [`Portals`].
    range: [u32; 2],
    /// The sphere's centre (world units).
    pub centre: Vec3,
    /// Its radius (world units): every member's parallelogram widened by [`PORTAL_SLACK`]
    /// of its edges lies inside.
    pub radius: f32,
}

/// A scene's portals, in at most [`MAX_PORTAL_GROUPS`] groups of nearby ones: one portal per
/// group where there are that few (in file order), else groups made by splitting the portals
/// at the median of their centres along the longest axis, five times over. Written and read
/// (scene state, prepared files) as the plain list, the groups made again.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(from = "Vec<Portal>", into = "Vec<Portal>")]
pub struct Portals {
    /// In the order the scene declares them.
    list: Vec<Portal>,
    /// Indices into `list`, each group's members together.
    members: Vec<u32>,
    /// The groups.
    groups: Vec<PortalGroup>,
}

impl Portals {
    /// Groups `list` (see [`Portals`]).
    pub fn new(list: Vec<Portal>) -> Portals {
        let mut members: Vec<u32> = (0..list.len() as u32).collect();
        let mut ranges = Vec::new();
        if list.len() <= MAX_PORTAL_GROUPS {
            ranges.extend((0..list.len() as u32).map(|i| [i, i + 1]));
        } else {
            split(&list, &mut members, 0, MAX_PORTAL_GROUPS, &mut ranges);
        }
        let groups = ranges
            .into_iter()
            .map(|range| {
                let of = &members[range[0] as usize..range[1] as usize];
                let (centre, radius) = match of {
                    &[i] => {
                        let p = &list[i as usize];
                        (p.centre(), p.radius())
                    }
                    _ => {
                        // The centre of the members' spheres' box; the radius in f64, rounded
                        // up by a millionth for its conversion.
                        let sphere = |i: &u32| {
                            let p = &list[*i as usize];
                            (p.centre(), p.radius())
                        };
                        let (lo, hi) = of
                            .iter()
                            .map(sphere)
                            .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), (c, r)| {
                                (lo.min(c - r), hi.max(c + r))
                            });
                        let centre = 0.5 * (lo + hi);
                        let radius = of
                            .iter()
                            .map(sphere)
                            .map(|(c, r)| (c.as_dvec3() - centre.as_dvec3()).length() + r as f64)
                            .fold(0.0, f64::max);
                        (centre, (radius * (1.0 + 1e-6)) as f32)
                    }
                };
                PortalGroup {
                    range,
                    centre,
                    radius,
                }
            })
            .collect();
        Portals {
            list,
            members,
            groups,
        }
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// The portals, in the order the scene declares them.
    pub fn list(&self) -> &[Portal] {
        &self.list
    }

    /// The groups.
    pub fn groups(&self) -> &[PortalGroup] {
        &self.groups
    }

    /// The members of `group` (one of [`Portals::groups`]).
    pub fn members<'s>(&'s self, group: &PortalGroup) -> impl Iterator<Item = &'s Portal> {
        self.members[group.range[0] as usize..group.range[1] as usize]
            .iter()
            .map(|&i| &self.list[i as usize])
    }

    /// Whether the ray from `origin` along unit `dir` passes through a member of `group`:
    /// the group's sphere tested first where it has more than one (the line's distance from
    /// its centre, in f64: every ray a member admits crosses the line within the sphere).
    pub fn group_admits(&self, group: &PortalGroup, origin: Vec3, dir: Vec3) -> bool {
        if group.range[1] - group.range[0] > 1 {
            let q = group.centre.as_dvec3() - origin.as_dvec3();
            let d = dir.as_dvec3();
            let r = group.radius as f64 * (1.0 + 1e-6);
            if q.cross(d).length_squared() > r * r * d.length_squared() {
                return false;
            }
        }
        self.members(group).any(|p| p.admits(origin, dir))
    }
}

impl From<Vec<Portal>> for Portals {
    fn from(list: Vec<Portal>) -> Portals {
        Portals::new(list)
    }
}

impl From<Portals> for Vec<Portal> {
    fn from(portals: Portals) -> Vec<Portal> {
        portals.list
    }
}

/// Splits `members` (indices into `list`) into `groups` groups of nearby portals, appending
/// their ranges (offset by `first`) to `ranges`: at the median of the centres along the
/// longest axis of their box, ties by index, each half taking half the groups.
fn split(
    list: &[Portal],
    members: &mut [u32],
    first: u32,
    groups: usize,
    ranges: &mut Vec<[u32; 2]>,
) {
    let n = members.len();
    if groups <= 1 || n <= 1 {
        ranges.push([first, first + n as u32]);
        return;
    }
    let centre = |i: u32| list[i as usize].centre();
    let (lo, hi) = members
        .iter()
        .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), &i| {
            (lo.min(centre(i)), hi.max(centre(i)))
        });
    let extent = hi - lo;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    members.sort_by(|&a, &b| centre(a)[axis].total_cmp(&centre(b)[axis]).then(a.cmp(&b)));
    let half = n / 2;
    let (left, right) = members.split_at_mut(half);
    split(list, left, first, groups / 2, ranges);
    split(
        list,
        right,
        first + half as u32,
        groups - groups / 2,
        ranges,
    );
}

impl Portal {
    /// The parallelogram's centre (world units).
    pub fn centre(&self) -> Vec3 {
        self.corner + 0.5 * (self.u + self.v)
    }

    /// The radius about [`Portal::centre`] that holds the parallelogram widened by
    /// [`PORTAL_SLACK`] of each edge: half the longer diagonal plus the slack of both edges.
    pub fn radius(&self) -> f32 {
        let (u, v) = (self.u, self.v);
        0.5 * (u + v).length().max((u - v).length())
            + PORTAL_SLACK as f32 * (u.length() + v.length())
    }
}

/// Whether the ray from `origin` along unit `dir`, toward a light infinitely far away, may
/// get out: every ray does where the scene has no portals, otherwise those that pass through
/// one of them.
pub fn may_reach_infinity(portals: &Portals, origin: Vec3, dir: Vec3) -> bool {
    portals.is_empty()
        || portals
            .groups()
            .iter()
            .any(|g| portals.group_admits(g, origin, dir))
}

/// For property tests: a portal (corner within 100 units of the origin, edges up to 10, not
/// along one line), a point of it, a unit direction and a distance from 1e-3 to 1,000: the
/// ray from `point - distance * dir` along `dir` aims through the portal. The distance is
/// drawn log-uniformly from whole thousandths of its decades: proptest's own sampler for an
/// f32 range that starts away from 0 can fail its internal assertion (`self.low - result <
/// initial.step`) on rare seeds, which it did once in CI (2026-12-24).
#[cfg(test)]
pub(crate) fn ray_through_portal()
-> impl proptest::strategy::Strategy<Value = (Portal, Vec3, Vec3, f32)> {
    use proptest::prelude::*;
    let corner = prop::array::uniform3(-100.0f32..100.0);
    let edge = || prop::array::uniform3(-10.0f32..10.0);
    let unit = prop::array::uniform3(-1.0f32..1.0)
        .prop_map(|d| Vec3::from(d).normalize_or_zero())
        .prop_filter("a direction", |d| *d != Vec3::ZERO);
    (
        corner,
        edge(),
        edge(),
        0.0f32..=1.0,
        0.0f32..=1.0,
        unit,
        (0u32..=6000).prop_map(|k| 10f32.powf(k as f32 / 1000.0 - 3.0)),
    )
        .prop_map(|(corner, u, v, s, t, dir, distance)| {
            let portal = Portal {
                corner: Vec3::from(corner),
                u: Vec3::from(u),
                v: Vec3::from(v),
            };
            let point = portal.corner + s * portal.u + t * portal.v;
            (portal, point, dir, distance)
        })
        .prop_filter("an area", |(p, ..)| p.u.cross(p.v).length() > 1e-3)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn window() -> Portal {
        Portal {
            corner: Vec3::new(1.0, 1.0, 5.0),
            u: Vec3::new(2.0, 0.0, 0.0),
            v: Vec3::new(0.0, 1.5, 0.0),
        }
    }

    #[test]
    fn a_window_admits_the_rays_through_it_and_no_other() {
        let w = window();
        let o = Vec3::new(2.0, 1.5, 0.0);
        // Through its middle, either way round its edges' order.
        assert!(w.admits(o, (Vec3::new(2.0, 1.75, 5.0) - o).normalize()));
        let flipped = Portal {
            corner: w.corner + w.u,
            u: -w.u,
            v: w.v,
        };
        assert!(flipped.admits(o, (Vec3::new(2.0, 1.75, 5.0) - o).normalize()));
        // Beside it by 1% of an edge, above it, and away from it.
        assert!(!w.admits(o, (Vec3::new(3.02, 1.75, 5.0) - o).normalize()));
        assert!(!w.admits(o, (Vec3::new(2.0, 2.52, 5.0) - o).normalize()));
        assert!(!w.admits(o, (o - Vec3::new(2.0, 1.75, 5.0)).normalize()));
        // Along its plane.
        assert!(w.admits(Vec3::new(0.0, 1.5, 5.0), Vec3::X));
        // No portals: everything gets out.
        assert!(may_reach_infinity(&Portals::default(), o, -Vec3::Z));
        assert!(!may_reach_infinity(&Portals::new(vec![w]), o, -Vec3::Z));
        assert!(may_reach_infinity(&Portals::new(vec![w]), o, Vec3::Z));
    }

    /// The sizes of a portal's corner and edges, for the rounding of points on it.
    fn corner_size(p: &Portal) -> f32 {
        p.corner.length() + p.u.length() + p.v.length()
    }

    proptest! {
        // About a fifth of the cases are left out (thin portals, grazing rays).
        #![proptest_config(ProptestConfig {
            cases: 100_000,
            max_global_rejects: 100_000,
            ..ProptestConfig::default()
        })]

        /// A portal is conservative: every ray through a point of it, from anywhere within
        /// 1,000 units at any angle, is admitted. The ray is made in f32 and so passes only
        /// within its rounding of the point (some 1e-7 of the coordinates), which the
        /// crossing with the portal's plane magnifies by 1 / sin of the angle between them:
        /// the cases where that could exceed the slack (grazing rays from afar past a small
        /// or thin portal) are left out, as they are where the renderer makes rays too.
        #[test]
        fn every_ray_through_a_portal_is_admitted(
            (portal, point, dir, distance) in ray_through_portal(),
        ) {
            let (u, v) = (portal.u, portal.v);
            let origin = point - distance * dir;
            let n = u.cross(v);
            let (sin_uv, sin_plane) = (n.length() / (u.length() * v.length()), dir.dot(n.normalize()).abs());
            let rounding = 4e-7 * (corner_size(&portal) + point.length() + origin.length() + distance);
            prop_assume!(
                rounding <= 0.5 * PORTAL_SLACK as f32 * u.length().min(v.length()) * sin_uv * sin_plane
            );
            prop_assert!(portal.admits(origin, dir), "{portal:?} from {origin} along {dir}");
        }
    }

    #[test]
    fn many_portals_make_groups_of_neighbours_whose_spheres_hold_them() {
        // A 20 x 10 grid of unit windows in a wall, 3 units apart.
        let list: Vec<Portal> = (0..200)
            .map(|i| Portal {
                corner: Vec3::new(3.0 * (i % 20) as f32, 3.0 * (i / 20) as f32, 0.0),
                u: Vec3::X,
                v: Vec3::Y,
            })
            .collect();
        let portals = Portals::new(list.clone());
        assert_eq!(portals.groups().len(), MAX_PORTAL_GROUPS);
        let mut seen = vec![0; list.len()];
        for g in portals.groups() {
            let members: Vec<&Portal> = portals.members(g).collect();
            assert!(
                (6..=7).contains(&members.len()),
                "{} members",
                members.len()
            );
            for p in members {
                seen[list.iter().position(|q| q == p).unwrap()] += 1;
                assert!((p.centre() - g.centre).length() + p.radius() <= g.radius);
            }
            // Neighbours: a group spans a few windows, not the wall (60 x 30 units).
            assert!(g.radius < 12.0, "radius {}", g.radius);
        }
        assert!(seen.iter().all(|&n| n == 1), "every portal in one group");
        // The list is kept in file order, and written as it was read.
        assert_eq!(portals.list(), &list[..]);
        assert_eq!(Vec::<Portal>::from(portals.clone()), list);
        // A ray through a window gets out; one between windows does not.
        let through = Vec3::new(3.0 * 7.0 + 0.5, 3.0 * 4.0 + 0.5, -5.0);
        assert!(may_reach_infinity(&portals, through, Vec3::Z));
        let between = through + Vec3::new(1.5, 0.0, 0.0);
        assert!(!may_reach_infinity(&portals, between, Vec3::Z));
        // Few portals: one group each, in file order, the portal's own sphere.
        let few = Portals::new(list[..5].to_vec());
        assert_eq!(few.groups().len(), 5);
        for (g, p) in few.groups().iter().zip(&list[..5]) {
            assert_eq!(few.members(g).collect::<Vec<_>>(), vec![p]);
            assert_eq!((g.centre, g.radius), (p.centre(), p.radius()));
        }
    }
}
