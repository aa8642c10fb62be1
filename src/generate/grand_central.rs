//! `grand-central`: after the paper's Grand Central scene, a hall like the Main Concourse
//! of New York's Grand Central Terminal. Metres, +y up; the hall runs along x from -40 to 40,
//! 36 m wide (z from -18 to 18), walls 20 m high under a barrel vault of radius 18 (apex
//! 38 m). Nine bays a side, each with a tall window (a real opening with iron mullions)
//! under an arch on fluted engaged columns; three tall windows in each end wall under solid
//! lunettes; vault ribs; balconies with balustrades along both sides and across the west
//! end, reached by a staircase; a cornice; benches; the information booth with its clock.
//!
//! Lights: about 820 small emissive bulbs (eight chandeliers and fixtures along the
//! cornices), 10 area-light samples each; the sun and sky through the windows; VPLs.
//! The walls are two shells, the interior and a black exterior, as in the kitchen.
//!
//! Why one file of about 650 lines: it is one scene, its parts (hall, bays, ends, lights)
//! placed against each other in one set of dimensions, and read together.

use std::f32::consts::{FRAC_PI_2, PI};

use glam::{Affine3A, Quat, Vec2, Vec3};

use super::mesh::{Mat, Mesh, Mtl};
use super::objects;
use super::scene_file::{SceneSpec, portal_of};
use super::{Built, Detail, Lights, scaled};

/// Lights at scale 1: the paper's Grand Central.
const TOTAL_LIGHTS: u32 = 143_464;
/// Emissive bulbs at scale 1, and the area-light samples per bulb.
const BULBS: u32 = 820;
const SAMPLES_PER_BULB: u32 = 10;
/// Of the bulbs, those on the chandeliers (the rest line the cornices).
const CHANDELIER_BULBS: u32 = 480;
const SKY_LIGHTS: u32 = 1000;
/// The rest are VPLs: 143,464 - 8,200 - 1 - 1,000.
const VPLS: u32 = TOTAL_LIGHTS - BULBS * SAMPLES_PER_BULB - 1 - SKY_LIGHTS;

/// Tessellation per axis at scale 1, relative to the shapes' base step counts, of the
/// architecture: sets the triangle count (about 1.46 million).
const DENSITY: f32 = 0.67;
/// Tessellation of the small repeated objects (bulbs, balusters, benches), whose number
/// rather than detail follows the scale.
const INSTANCE_DENSITY: f32 = 0.5;

/// Half the hall's length (x) and width (z), the height of the walls (the vault's
/// springing), metres.
const HALF_LENGTH: f32 = 40.0;
const HALF_WIDTH: f32 = 18.0;
const SPRING: f32 = 20.0;
/// Thickness of the walls: the gap between the interior and the exterior shell.
const WALL: f32 = 1.0;
/// Bays along each side.
const BAYS: usize = 9;
/// The side windows: width and the heights of sill and head.
const SIDE_WINDOW: (f32, f32, f32) = (4.0, 8.0, 17.4);
/// The end windows: width, sill, head, and the z of their centres.
const END_WINDOW: (f32, f32, f32) = (5.0, 5.0, 18.5);
const END_WINDOW_Z: [f32; 3] = [-10.0, 0.0, 10.0];
/// Height of the balcony floors and the depth they stand out from the walls.
const BALCONY: (f32, f32) = (7.0, 3.0);
/// Columns: radius, the height of the capital's top (the side arches spring there).
const COLUMN: (f32, f32) = (0.8, 14.0);
/// Side arches: inner and outer radius, springing from the top of the capitals.
const SIDE_ARCH: (f32, f32) = (4.0, 4.8);
/// Toward the sun: 37 degrees up over the +z side, so that it shines through the side
/// windows onto the floor in the middle of the hall.
const SUN: Vec3 = Vec3::new(0.35, 0.6, 0.72);
/// The sun and sky scaled so that a sunlit patch of floor is the brightest surface: the sun
/// (85 klx at 37 degrees and turbidity 2.5) gives it an irradiance of about 4 and a radiance
/// of about 0.65.
const SUN_SCALE: f32 = 0.08;
/// Radiance of each of the 820 bulbs (spheres of radius 0.12 m) at scale 1, chosen by
/// rendering (the lit stone comes out mid grey at exposure 0). At other scales the bulbs'
/// total flux is held at its scale-1 value, so that small versions look alike.
const BULB_RADIANCE: [f32; 3] = [14.0, 12.0, 9.0];
const BULB_RADIUS: f32 = 0.12;

/// Emissive bulbs at `scale`.
fn bulbs(scale: f64) -> u32 {
    scaled(BULBS, scale)
}

/// Grand Central's light counts at `scale`.
pub(super) fn lights(scale: f64) -> Lights {
    Lights {
        area: SAMPLES_PER_BULB * bulbs(scale),
        sun: 1,
        sky: scaled(SKY_LIGHTS, scale),
        environment: 0,
        vpls: scaled(VPLS, scale),
    }
}

/// The materials of the hall.
struct Materials {
    floor: Mat,
    stone: Mat,
    vault: Mat,
    gilt: Mat,
    exterior: Mat,
    iron: Mat,
    brass: Mat,
    bench: Mat,
    booth: Mat,
    bulb: Mat,
}

impl Materials {
    fn new(mesh: &mut Mesh, bulb_radiance: [f32; 3]) -> Materials {
        let mut m = |mtl| mesh.material(mtl);
        Materials {
            floor: m(Mtl::ward("marble_floor", [0.55, 0.5, 0.42], [0.1; 3], 0.08)),
            stone: m(Mtl::diffuse("stone", [0.62, 0.55, 0.45])),
            vault: m(Mtl::diffuse("vault", [0.25, 0.42, 0.45])),
            gilt: m(Mtl::phong(
                "gilt",
                [0.45, 0.36, 0.18],
                [0.3, 0.25, 0.1],
                60.0,
            )),
            exterior: m(Mtl::diffuse("exterior", [0.0; 3])),
            iron: m(Mtl::phong("iron", [0.05; 3], [0.2; 3], 40.0)),
            brass: m(Mtl::phong(
                "brass",
                [0.3, 0.22, 0.08],
                [0.5, 0.4, 0.2],
                200.0,
            )),
            bench: m(Mtl::ward("bench_oak", [0.35, 0.2, 0.1], [0.1; 3], 0.2)),
            booth: m(Mtl::phong(
                "booth_marble",
                [0.6, 0.55, 0.48],
                [0.1; 3],
                300.0,
            )),
            bulb: m(Mtl::emitter("bulb", [0.8; 3], bulb_radiance)),
        }
    }
}

/// A turn about +y by `angle` radians, then a move to `at`.
fn place(angle: f32, at: Vec3) -> Affine3A {
    Affine3A::from_rotation_translation(Quat::from_rotation_y(angle), at)
}

/// The x of bay boundary `k` (0 to BAYS): the columns stand there.
fn bay_edge(k: usize) -> f32 {
    -HALF_LENGTH + 2.0 * HALF_LENGTH * k as f32 / BAYS as f32
}

/// `count` spread evenly over `slots` (shares differ by at most one): how many bulbs each
/// chandelier or cornice gets.
fn share(count: usize, slots: usize, i: usize) -> usize {
    count * (i + 1) / slots - count * i / slots
}

/// Grand Central at `scale`.
pub(super) fn build(scale: f64) -> Built {
    let d = Detail::new(scale, DENSITY);
    let small = Detail::new(1.0, INSTANCE_DENSITY);
    let n_bulbs = bulbs(scale) as usize;
    let per_bulb = BULBS as f32 / n_bulbs as f32;
    let mut mesh = Mesh::default();
    let k = Materials::new(&mut mesh, BULB_RADIANCE.map(|c| c * per_bulb));
    shell(&mut mesh, &k, d);
    vault(&mut mesh, &k, d);
    for k_edge in 0..=BAYS {
        for side in [-1.0, 1.0] {
            let z = side * (HALF_WIDTH - 0.4);
            mesh.at(
                Affine3A::from_translation(Vec3::new(bay_edge(k_edge), 0.0, z)),
                |m| column(m, &k, d),
            );
        }
    }
    balconies(&mut mesh, &k, d, small, scale);
    staircase(&mut mesh, &k, d);
    let n_benches = (60.0 * scale).round().max(1.0) as usize;
    for i in 0..n_benches {
        // Two rows a side, facing the middle of the hall.
        let (row, j) = (i % 4, i / 4);
        let per_row = n_benches.div_ceil(4);
        let x = -30.0 + 60.0 * (j as f32 + 0.5) / per_row as f32;
        let z = [-12.0, -9.0, 9.0, 12.0][row];
        let angle = if z < 0.0 { 0.0 } else { PI };
        mesh.at(place(angle, Vec3::new(x, 0.0, z)), |m| bench(m, &k, small));
    }
    booth(&mut mesh, &k, d);
    let chandelier_bulbs =
        ((n_bulbs as f64 * CHANDELIER_BULBS as f64 / BULBS as f64).round() as usize).min(n_bulbs);
    // Eight chandeliers 12 m up, in two rows along the hall, each hung from the vault.
    let chandeliers = [-30.0, -10.0, 10.0, 30.0]
        .into_iter()
        .flat_map(|x| [Vec3::new(x, 12.0, -10.0), Vec3::new(x, 12.0, 10.0)]);
    for (i, at) in chandeliers.enumerate() {
        let count = share(chandelier_bulbs, 8, i);
        let vault_above = SPRING + (HALF_WIDTH * HALF_WIDTH - at.z * at.z).sqrt();
        mesh.at(Affine3A::from_translation(at), |m| {
            chandelier(m, &k, (d, small), count, vault_above - at.y)
        });
    }
    let cornice_bulbs = n_bulbs - chandelier_bulbs;
    for (i, side) in [-1.0f32, 1.0].into_iter().enumerate() {
        let count = share(cornice_bulbs, 2, i);
        for j in 0..count {
            let x = -HALF_LENGTH + 2.0 * HALF_LENGTH * (j as f32 + 0.5) / count as f32;
            let c = Vec3::new(x, SPRING - 1.0, side * (HALF_WIDTH - 0.9));
            mesh.sphere(k.bulb, c, BULB_RADIUS, small.steps(24.0, 6));
        }
    }
    Built {
        mesh,
        spec: SceneSpec {
            about: "Grand Central (after Walter et al. 2005): units metres, +y up; a vaulted hall\n\
                    80 m long lit by 820 bulbs (at scale 1), sun and sky through tall windows, and\n\
                    indirect light."
                .into(),
            eye: Vec3::new(37.0, 8.0, -7.0),
            look_at: Vec3::new(-10.0, 9.0, 2.0),
            fov_y_deg: 62.0,
            lights: lights(scale),
            environment: None,
            sun: Some((SUN, 2.5, SUN_SCALE)),
            portals: exterior_walls()
                .iter()
                .flat_map(|(origin, u, _, holes)| {
                    holes.iter().map(|&h| portal_of(*origin, (*u, Vec3::Y), h))
                })
                .collect(),
            max_bounces: 3,
            clamp: 0.01,
        },
        environment: None,
        fixtures: n_bulbs,
    }
}

/// The openings of the side wall whose s coordinate runs along +x from x = `x_at_s0` (sign
/// `dir`): one window per bay.
fn side_windows(x_at_s0: f32, dir: f32, lift: f32) -> Vec<[f32; 4]> {
    let (w, sill, head) = SIDE_WINDOW;
    (0..BAYS)
        .map(|b| {
            let x = 0.5 * (bay_edge(b) + bay_edge(b + 1));
            let s = (x - x_at_s0) * dir;
            [s - 0.5 * w, sill + lift, s + 0.5 * w, head + lift]
        })
        .collect()
}

/// The openings of an end wall whose s coordinate runs along z from z = `z_at_s0` (sign
/// `dir`).
fn end_windows(z_at_s0: f32, dir: f32, lift: f32) -> Vec<[f32; 4]> {
    let (w, sill, head) = END_WINDOW;
    END_WINDOW_Z
        .iter()
        .map(|&z| {
            let s = (z - z_at_s0) * dir;
            [s - 0.5 * w, sill + lift, s + 0.5 * w, head + lift]
        })
        .collect()
}

/// Iron mullions across the opening `hole` of the wall (origin, u, v), in the middle of
/// its depth (`depth` pointing out): three uprights and four transoms.
fn mullions(
    mesh: &mut Mesh,
    m: Mat,
    origin: Vec3,
    (u, v): (Vec3, Vec3),
    hole: [f32; 4],
    depth: Vec3,
    cell: f32,
) {
    let [s0, t0, s1, t1] = hole;
    let p = |s: f32, t: f32| origin + s * u + t * v + 0.5 * depth;
    // Bars 12 cm square; the walls are axis-aligned, so each bar is a box.
    let half = Vec3::splat(0.06);
    for i in 1..4 {
        let s = s0 + (s1 - s0) * i as f32 / 4.0;
        let (a, b) = (p(s, t0), p(s, t1));
        mesh.cuboid(m, a.min(b) - half, a.max(b) + half, cell);
    }
    for j in 1..5 {
        let t = t0 + (t1 - t0) * j as f32 / 5.0;
        let (a, b) = (p(s0, t), p(s1, t));
        mesh.cuboid(m, a.min(b) - half, a.max(b) + half, cell);
    }
}

/// Floor, the four walls with their windows, reveals and mullions, the lunettes over the
/// end walls, and the black exterior box round it all.
fn shell(mesh: &mut Mesh, k: &Materials, d: Detail) {
    let (l, w, h, t) = (HALF_LENGTH, HALF_WIDTH, SPRING, WALL);
    let cell = d.cell(0.25);
    let corner = Vec3::new(-l, 0.0, -w);
    mesh.tiles(k.floor, corner, Vec3::Z * 2.0 * w, Vec3::X * 2.0 * l, cell);
    // Interior walls facing in, each with its openings, reveals (to the exterior, WALL
    // behind) and mullions. (origin, u, v, size, holes)
    let walls = [
        (
            Vec3::new(-l, 0.0, -w),
            Vec3::X,
            Vec2::new(2.0 * l, h),
            side_windows(-l, 1.0, 0.0),
        ),
        (
            Vec3::new(l, 0.0, w),
            -Vec3::X,
            Vec2::new(2.0 * l, h),
            side_windows(l, -1.0, 0.0),
        ),
        (
            Vec3::new(-l, 0.0, w),
            -Vec3::Z,
            Vec2::new(2.0 * w, h),
            end_windows(w, -1.0, 0.0),
        ),
        (
            Vec3::new(l, 0.0, -w),
            Vec3::Z,
            Vec2::new(2.0 * w, h),
            end_windows(-w, 1.0, 0.0),
        ),
    ];
    for (origin, u, size, holes) in &walls {
        let uv = (*u, Vec3::Y);
        mesh.wall(k.stone, *origin, uv, *size, holes, cell);
        let out = -u.cross(Vec3::Y) * t;
        for &hole in holes {
            mesh.reveal(k.stone, *origin, uv, hole, out);
            mullions(mesh, k.iron, *origin, uv, hole, out, d.cell(0.5));
        }
    }
    // The lunettes: half discs closing the vault's ends, facing in.
    let (nu, nv) = (d.steps(120.0, 4), d.steps(40.0, 1));
    for (x, angle) in [(-l, FRAC_PI_2), (l, -FRAC_PI_2)] {
        mesh.at(place(angle, Vec3::new(x, h, 0.0)), |m| {
            m.sector(k.stone, w, (0.0, PI), nu, nv)
        });
    }
    // The exterior, facing out, with the same openings.
    let coarse = 4.0 * cell;
    let ex = k.exterior;
    for (origin, u, size, holes) in &exterior_walls() {
        mesh.wall(ex, *origin, (*u, Vec3::Y), *size, holes, coarse);
    }
    let (lo, hi) = exterior_box();
    mesh.box_ends(ex, lo, hi);
}

/// The black box round the hall, WALL outside its walls and over its vault.
fn exterior_box() -> (Vec3, Vec3) {
    let (l, w, h, t) = (HALF_LENGTH, HALF_WIDTH, SPRING, WALL);
    (
        Vec3::new(-l - t, -t, -w - t),
        Vec3::new(l + t, h + w + t, w + t),
    )
}

/// The exterior box's four walls, facing out, each (origin, u, size, openings) with v = +y
/// and its coordinates starting WALL below and beyond the interior's: the same openings as
/// the interior walls', where the reveals end.
fn exterior_walls() -> [(Vec3, Vec3, Vec2, Vec<[f32; 4]>); 4] {
    let t = WALL;
    let (lo, hi) = exterior_box();
    let size = hi - lo;
    let (long, short) = (Vec2::new(size.x, size.y), Vec2::new(size.z, size.y));
    [
        (
            Vec3::new(hi.x, lo.y, lo.z),
            -Vec3::X,
            long,
            side_windows(hi.x, -1.0, t),
        ),
        (
            Vec3::new(lo.x, lo.y, hi.z),
            Vec3::X,
            long,
            side_windows(lo.x, 1.0, t),
        ),
        (lo, Vec3::Z, short, end_windows(lo.z, 1.0, t)),
        (
            Vec3::new(hi.x, lo.y, hi.z),
            -Vec3::Z,
            short,
            end_windows(hi.z, -1.0, t),
        ),
    ]
}

/// The barrel vault, its ribs over the bay boundaries, the side arches over the windows and
/// the cornices.
fn vault(mesh: &mut Mesh, k: &Materials, d: Detail) {
    let (l, r, h) = (HALF_LENGTH, HALF_WIDTH, SPRING);
    // Inside of a half cylinder along x, facing its axis.
    mesh.patch(
        k.vault,
        d.steps(360.0, 4),
        d.steps(800.0, 1),
        false,
        |u, v| {
            let a = PI * u;
            Vec3::new(-l + 2.0 * l * v, h + r * a.sin(), r * a.cos())
        },
    );
    let segments = d.steps(240.0, 4);
    for e in 1..BAYS {
        // A rib in the yz plane: the arch's local z turned to +x.
        mesh.at(
            place(FRAC_PI_2, Vec3::new(bay_edge(e) - 0.4, h, 0.0)),
            |m| m.arch(k.gilt, r - 0.7, r - 0.01, 0.8, segments),
        );
    }
    // Side arches over each window, springing from the capitals' abaci, 1 m deep into the
    // hall; the window heads stay under the intrados.
    let (inner, outer) = SIDE_ARCH;
    for b in 0..BAYS {
        let x = 0.5 * (bay_edge(b) + bay_edge(b + 1));
        for (z, angle) in [(-HALF_WIDTH, 0.0), (HALF_WIDTH, PI)] {
            mesh.at(place(angle, Vec3::new(x, COLUMN.1, z)), |m| {
                m.arch(k.stone, inner, outer, 1.0, d.steps(96.0, 3))
            });
        }
    }
    // Cornices along both sides under the springing: a stepped moulding standing 0.8 m out.
    let profile = [
        Vec2::new(0.0, h - 1.4),
        Vec2::new(0.25, h - 1.3),
        Vec2::new(0.35, h - 1.05),
        Vec2::new(0.6, h - 0.9),
        Vec2::new(0.8, h - 0.55),
        Vec2::new(0.8, h - 0.35),
        Vec2::new(0.0, h - 0.35),
    ];
    let steps = d.steps(400.0, 1);
    // Local x (out of the wall) must point into the hall, local z along x.
    for (z, x, angle) in [(HALF_WIDTH, -l, FRAC_PI_2), (-HALF_WIDTH, l, -FRAC_PI_2)] {
        mesh.at(place(angle, Vec3::new(x, 0.0, z)), |m| {
            m.extrude(k.stone, &profile, 2.0 * l, steps)
        });
    }
}

/// An engaged column on the local origin: a square plinth, a moulded base, a fluted shaft
/// and a flared capital under an abacus, up to COLUMN.1.
fn column(mesh: &mut Mesh, k: &Materials, d: Detail) {
    let (r, top) = COLUMN;
    let cell = d.cell(0.25);
    mesh.cuboid(
        k.stone,
        Vec3::new(-1.1 * r, 0.0, -1.1 * r),
        Vec3::new(1.1 * r, 0.6, 1.1 * r),
        cell,
    );
    let around = d.steps(192.0, 6);
    let base: Vec<Vec2> = (0..=d.steps(24.0, 2))
        .map(|i| {
            let s = i as f32 / d.steps(24.0, 2) as f32;
            Vec2::new(
                r * (1.15 - 0.15 * s + 0.08 * (PI * 2.0 * s).sin()),
                0.6 + 0.6 * s,
            )
        })
        .collect();
    mesh.revolve(k.stone, &base, around, false);
    // The shaft: 24 flutes, 3% of the radius deep.
    let (y0, y1) = (1.2, top - 1.6);
    mesh.patch(k.stone, around, d.steps(96.0, 1), true, |u, v| {
        let a = 2.0 * PI * u;
        let rho = r * (1.0 - 0.03 * (0.5 + 0.5 * (24.0 * a).cos()));
        Vec3::new(rho * a.sin(), y0 + (y1 - y0) * v, rho * a.cos())
    });
    let capital: Vec<Vec2> = (0..=d.steps(32.0, 2))
        .map(|i| {
            let s = i as f32 / d.steps(32.0, 2) as f32;
            Vec2::new(r * (1.0 + 0.45 * s * s), y1 + 1.3 * s)
        })
        .collect();
    mesh.revolve(k.gilt, &capital, around, false);
    let a = 1.5 * r;
    mesh.cuboid(
        k.stone,
        Vec3::new(-a, top - 0.3, -a),
        Vec3::new(a, top, a),
        cell,
    );
}

/// The balconies along both sides and across the west end: floor slabs, and balustrades of
/// turned balusters between two rails.
fn balconies(mesh: &mut Mesh, k: &Materials, d: Detail, small: Detail, scale: f64) {
    let (y, depth) = BALCONY;
    let (l, w) = (HALF_LENGTH, HALF_WIDTH);
    let cell = d.cell(0.25);
    let edge = w - depth;
    let west = -l + depth;
    for side in [-1.0, 1.0] {
        let (za, zb) = (side * w, side * edge);
        mesh.cuboid(
            k.stone,
            Vec3::new(-l, y - 0.4, za.min(zb)),
            Vec3::new(l, y, za.max(zb)),
            cell,
        );
    }
    mesh.cuboid(
        k.stone,
        Vec3::new(-l, y - 0.4, -edge),
        Vec3::new(west, y, edge),
        cell,
    );
    // Each balustrade's run: from, to (on the slab's edge).
    let runs = [
        (Vec3::new(west, y, -edge), Vec3::new(l, y, -edge)),
        (Vec3::new(west, y, edge), Vec3::new(l, y, edge)),
        (Vec3::new(west, y, -edge), Vec3::new(west, y, -5.0)),
        (Vec3::new(west, y, 5.0), Vec3::new(west, y, edge)),
    ];
    let total: f32 = runs.iter().map(|(a, b)| (*b - *a).length()).sum();
    // 640 balusters at scale 1 (one every 0.3 m), their number following the scale.
    let count = (640.0 * scale).round().max(1.0) as usize;
    for (a, b) in runs {
        let len = (b - a).length();
        let n = (count as f32 * len / total).round().max(1.0) as usize;
        let (lo, hi) = (a.min(b), a.max(b));
        let rail = Vec3::new(0.1, 0.06, 0.1);
        mesh.cuboid(
            k.stone,
            lo - rail + Vec3::Y * 0.06,
            hi + rail + Vec3::Y * 0.12,
            cell,
        );
        mesh.cuboid(
            k.stone,
            lo - rail + Vec3::Y * 0.95,
            hi + rail + Vec3::Y * 1.05,
            cell,
        );
        for j in 0..n {
            let p = a.lerp(b, (j as f32 + 0.5) / n as f32) + Vec3::Y * 0.18;
            mesh.at(Affine3A::from_translation(p), |m| {
                objects::turned(m, k.stone, 0.05, 0.77, small)
            });
        }
    }
}

/// The staircase up to the west balcony: 28 steps of 0.25 m, 10 m wide, rising toward -x.
fn staircase(mesh: &mut Mesh, k: &Materials, d: Detail) {
    let (y, depth) = BALCONY;
    let steps = 28;
    let (rise, run) = (y / steps as f32, 0.3);
    let foot = -HALF_LENGTH + depth + run * steps as f32;
    for i in 0..steps {
        let x = foot - run * (i + 1) as f32;
        mesh.cuboid(
            k.stone,
            Vec3::new(x, 0.0, -5.0),
            Vec3::new(x + run, rise * (i + 1) as f32, 5.0),
            d.cell(0.25),
        );
    }
}

/// A bench on the local origin facing +z: a slatted seat, a back, two end frames and
/// brass arm rails.
fn bench(mesh: &mut Mesh, k: &Materials, small: Detail) {
    let c = 1.0;
    for i in 0..4 {
        let z = -0.2 + 0.11 * i as f32;
        mesh.cuboid(
            k.bench,
            Vec3::new(-1.2, 0.42, z),
            Vec3::new(1.2, 0.46, z + 0.09),
            c,
        );
    }
    mesh.cuboid(
        k.bench,
        Vec3::new(-1.2, 0.5, -0.3),
        Vec3::new(1.2, 0.95, -0.25),
        c,
    );
    for x in [-1.25, 1.15] {
        mesh.cuboid(
            k.bench,
            Vec3::new(x, 0.0, -0.3),
            Vec3::new(x + 0.1, 0.42, 0.25),
            c,
        );
        let path = [
            Vec3::new(x + 0.05, 0.46, 0.22),
            Vec3::new(x + 0.05, 0.68, 0.2),
            Vec3::new(x + 0.05, 0.7, -0.25),
        ];
        mesh.tube(k.brass, &path, small.steps(12.0, 3), |_| 0.02);
    }
}

/// The information booth in the middle of the hall: a round counter under a dome, and the
/// four-faced clock on a post above it.
fn booth(mesh: &mut Mesh, k: &Materials, d: Detail) {
    let around = d.steps(256.0, 6);
    let profile: Vec<Vec2> = [
        (0.0, 0.0),
        (3.6, 0.0),
        (3.6, 0.3),
        (3.4, 0.35),
        (3.4, 1.1),
        (3.7, 1.15),
        (3.7, 1.25),
        (3.2, 1.3),
        (3.2, 2.6),
        (3.5, 2.7),
        (3.5, 2.9),
    ]
    .into_iter()
    .map(|(r, y)| Vec2::new(r, y))
    .collect();
    mesh.revolve(k.booth, &profile, around, false);
    let n = d.steps(32.0, 2);
    let dome: Vec<Vec2> = (0..=n)
        .map(|i| {
            let a = FRAC_PI_2 * i as f32 / n as f32;
            Vec2::new(3.5 * a.cos(), 2.9 + 1.2 * a.sin())
        })
        .collect();
    mesh.revolve(k.brass, &dome, around, false);
    mesh.cylinder(k.brass, Vec3::Y * 4.1, 0.12, 1.0, d.steps(32.0, 3), 1);
    mesh.sphere(k.brass, Vec3::Y * 5.5, 0.6, d.steps(64.0, 4));
}

/// A chandelier at the local origin: a chain `chain` metres up to the vault, a body, and a
/// ring of `bulbs` bulbs. The architecture's detail `d` shapes it, `small` the bulbs.
fn chandelier(
    mesh: &mut Mesh,
    k: &Materials,
    (d, small): (Detail, Detail),
    bulbs: usize,
    chain: f32,
) {
    mesh.cylinder(k.iron, Vec3::ZERO, 0.05, chain + 0.5, d.steps(12.0, 3), 1);
    let body = |s: f32| 0.3 + 0.4 * (PI * s).sin();
    mesh.at(Affine3A::from_translation(-Vec3::Y * 1.2), |m| {
        objects::solid(m, k.brass, body, 1.4, (d.steps(48.0, 4), d.steps(24.0, 2)))
    });
    let (ring, y) = (1.6, -0.6);
    mesh.torus(
        k.brass,
        Vec3::Y * y,
        ring,
        0.05,
        d.steps(96.0, 3),
        d.steps(12.0, 3),
    );
    for i in 0..bulbs {
        let a = 2.0 * PI * (i as f32 + 0.5) / bulbs as f32;
        let c = Vec3::new(ring * a.cos(), y + 0.05 + BULB_RADIUS, ring * a.sin());
        mesh.sphere(k.bulb, c, BULB_RADIUS, small.steps(24.0, 6));
    }
}
