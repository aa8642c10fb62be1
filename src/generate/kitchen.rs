//! `kitchen`: after the paper's Kitchen scene. A 5 x 4.5 x 2.6 m room (metres; +y up, the
//! window in the back wall z = 4.5) with base and wall cabinets and counters on two walls, a
//! refrigerator, a table with five chairs, tableware, fruit, bottles, a kettle and a pot.
//! Five ceiling panels (MTL `Ke` quads) are its area lights; the sun and sky come in through
//! a real opening in the back wall, divided by a cross of mullions; indirect light by VPLs.
//! Surfaces are diffuse, Phong (MTL `Ks`/`Ns`: paint, steel, ceramics, glass) and Ward
//! (scene.toml: floor tiles, granite counters, varnished table, apples).
//!
//! The walls are two shells, the interior facing in and a black exterior facing out, so that
//! light paths from the sun and sky that strike the outside end there instead of leaving
//! VPLs nobody sees, and no light leaks through the seams of the interior.

use std::f32::consts::{FRAC_PI_2, PI};

use glam::{Affine3A, Quat, Vec2, Vec3};

use super::mesh::{Mat, Mesh, Mtl};
use super::objects;
use super::scene_file::{SceneSpec, portal_of};
use super::{Built, Detail, Lights, scaled};
use crate::sampling::{Rng, Stream};

/// Lights at scale 1: the paper's kitchen.
const TOTAL_LIGHTS: u32 = 59_672;
const AREA_SAMPLES: u32 = 4608;
const SKY_LIGHTS: u32 = 1000;
/// The rest are VPLs: 59,672 - 4,608 - 1 - 1,000.
const VPLS: u32 = TOTAL_LIGHTS - AREA_SAMPLES - 1 - SKY_LIGHTS;

/// Tessellation per axis at scale 1, relative to the shapes' base step counts: sets the
/// triangle count (about 384,000, near the paper's 388,552).
const DENSITY: f32 = 1.148;

/// Room interior, metres: x from 0 to WIDTH, y from 0 to HEIGHT, z from 0 to DEPTH.
const WIDTH: f32 = 5.0;
const HEIGHT: f32 = 2.6;
const DEPTH: f32 = 4.5;
/// Wall thickness: the gap between the interior and the exterior shell.
const WALL: f32 = 0.15;
/// The window in the back wall: [x0, y0, x1, y1].
const WINDOW: [f32; 4] = [1.7, 1.05, 3.3, 2.25];
/// Centres (x, z) of the five ceiling panels: one over the table, four round it.
const FIXTURES: [(f32, f32); 5] = [(2.4, 2.2), (1.2, 1.1), (3.7, 1.1), (1.2, 3.5), (3.7, 3.5)];
/// Side of a panel's emitting square, metres.
const PANEL: f32 = 0.54;
/// The panels' emitted radiance (warm white), chosen by rendering: at exposure 0 the lit
/// walls and counters come out mid grey, the panels themselves white.
const PANEL_RADIANCE: [f32; 3] = [10.0, 9.2, 8.0];
/// Toward the sun: 33 degrees up, behind the back wall and to the left of it, so that it
/// shines through the window onto the floor and the table.
const SUN: Vec3 = Vec3::new(-0.3, 0.55, 0.78);
/// The sun and sky are in kcd/m^2 and klx, some hundred times the panels; scaled by this,
/// the sun (75 klx at 33 degrees and turbidity 3) gives the floor tiles an irradiance of
/// about 3.3 and a radiance of about 0.37, the brightest surfaces of the room.
const SUN_SCALE: f32 = 0.08;

/// The kitchen's light counts at `scale`.
pub(super) fn lights(scale: f64) -> Lights {
    Lights {
        area: scaled(AREA_SAMPLES, scale),
        sun: 1,
        sky: scaled(SKY_LIGHTS, scale),
        environment: 0,
        vpls: scaled(VPLS, scale),
    }
}

/// The materials of the kitchen.
struct Materials {
    wall: Mat,
    ceiling: Mat,
    floor: Mat,
    exterior: Mat,
    frame: Mat,
    cabinet: Mat,
    plinth: Mat,
    counter: Mat,
    steel: Mat,
    table: Mat,
    chair: Mat,
    ceramic: Mat,
    glaze: Mat,
    fridge: Mat,
    fruit: [Mat; 3],
    bottle: Mat,
    hob: Mat,
    board: Mat,
    housing: Mat,
    lamp: Mat,
}

impl Materials {
    fn new(mesh: &mut Mesh) -> Materials {
        let mut m = |mtl| mesh.material(mtl);
        Materials {
            wall: m(Mtl::diffuse("wall", [0.72, 0.68, 0.6])),
            ceiling: m(Mtl::diffuse("ceiling", [0.8, 0.8, 0.78])),
            floor: m(Mtl::ward("floor_tiles", [0.42, 0.36, 0.3], [0.06; 3], 0.12)),
            exterior: m(Mtl::diffuse("exterior", [0.0; 3])),
            frame: m(Mtl::diffuse("window_frame", [0.85; 3])),
            cabinet: m(Mtl::phong(
                "cabinet_paint",
                [0.35, 0.45, 0.5],
                [0.04; 3],
                40.0,
            )),
            plinth: m(Mtl::diffuse("plinth", [0.12; 3])),
            counter: m(Mtl::ward("granite", [0.16, 0.15, 0.14], [0.2; 3], 0.06)),
            steel: m(Mtl::phong("steel", [0.15; 3], [0.55; 3], 120.0)),
            table: m(Mtl::ward(
                "varnished_oak",
                [0.42, 0.24, 0.11],
                [0.12; 3],
                0.15,
            )),
            chair: m(Mtl::diffuse("chair_wood", [0.5, 0.33, 0.18])),
            ceramic: m(Mtl::phong("ceramic", [0.78, 0.76, 0.7], [0.12; 3], 300.0)),
            glaze: m(Mtl::phong("blue_glaze", [0.15, 0.3, 0.55], [0.2; 3], 500.0)),
            fridge: m(Mtl::phong("enamel", [0.8, 0.8, 0.78], [0.12; 3], 80.0)),
            fruit: [
                m(Mtl::phong("orange", [0.8, 0.33, 0.04], [0.06; 3], 30.0)),
                m(Mtl::ward("apple", [0.55, 0.06, 0.04], [0.1; 3], 0.2)),
                m(Mtl::diffuse("lemon", [0.85, 0.75, 0.1])),
            ],
            bottle: m(Mtl::phong(
                "green_glass",
                [0.03, 0.18, 0.06],
                [0.3; 3],
                600.0,
            )),
            hob: m(Mtl::phong("black_glass", [0.02; 3], [0.4; 3], 800.0)),
            board: m(Mtl::diffuse("cutting_board", [0.6, 0.45, 0.28])),
            housing: m(Mtl::diffuse("fixture_housing", [0.85; 3])),
            lamp: m(Mtl::emitter("ceiling_panel", [0.85; 3], PANEL_RADIANCE)),
        }
    }
}

/// A turn about +y by `angle` radians, then a move to `at`.
fn place(angle: f32, at: Vec3) -> Affine3A {
    Affine3A::from_rotation_translation(Quat::from_rotation_y(angle), at)
}

/// The kitchen at `scale`.
pub(super) fn build(scale: f64) -> Built {
    let d = Detail::new(scale, DENSITY);
    let mut mesh = Mesh::default();
    let k = Materials::new(&mut mesh);
    room(&mut mesh, &k, d);
    cabinets(&mut mesh, &k, d);
    mesh.at(Affine3A::from_translation(Vec3::new(2.4, 0.0, 2.2)), |m| {
        table_and_chairs(m, &k, d)
    });
    tableware(&mut mesh, &k, d);
    for &(x, z) in &FIXTURES {
        let c = Vec3::new(x, HEIGHT, z);
        let h = 0.3 * Vec3::new(1.0, 0.0, 1.0);
        mesh.cuboid(k.housing, c - h - 0.05 * Vec3::Y, c + h, d.cell(0.1));
        // Just below the housing, facing down (x cross z = -y).
        let corner = c - 0.5 * PANEL * Vec3::new(1.0, 0.0, 1.0) - 0.051 * Vec3::Y;
        mesh.plane(k.lamp, corner, Vec3::X * PANEL, Vec3::Z * PANEL, 1, 1);
    }
    let lights = lights(scale);
    Built {
        mesh,
        spec: SceneSpec {
            about:
                "Kitchen (after Walter et al. 2005): units metres, +y up; five ceiling panels,\n\
                    sun and sky through the window in the back wall, indirect light."
                    .into(),
            eye: Vec3::new(4.55, 1.65, 0.35),
            look_at: Vec3::new(2.0, 0.85, 3.3),
            fov_y_deg: 62.0,
            lights,
            environment: None,
            sun: Some((SUN, 3.0, SUN_SCALE)),
            portals: vec![portal_of(outer_back(), (Vec3::X, Vec3::Y), outer_opening())],
            max_bounces: 3,
            clamp: 0.01,
        },
        environment: None,
        fixtures: FIXTURES.len(),
    }
}

/// The origin of the exterior shell's back face, whose coordinates run along +x and +y.
fn outer_back() -> Vec3 {
    Vec3::new(-WALL, -WALL, DEPTH + WALL)
}

/// The window's opening in the exterior shell's back face: the window's, in the face's
/// coordinates (which start WALL beyond the room's).
fn outer_opening() -> [f32; 4] {
    let [x0, y0, x1, y1] = WINDOW;
    [x0 + WALL, y0 + WALL, x1 + WALL, y1 + WALL]
}

/// Floor, ceiling, the four walls (the back one with the window), the black exterior shell,
/// the window's reveals and mullions.
fn room(mesh: &mut Mesh, k: &Materials, d: Detail) {
    let (w, h, dp, t) = (WIDTH, HEIGHT, DEPTH, WALL);
    let cell = d.cell(0.1);
    mesh.tiles(k.floor, Vec3::ZERO, Vec3::Z * dp, Vec3::X * w, cell);
    mesh.tiles(k.ceiling, Vec3::Y * h, Vec3::X * w, Vec3::Z * dp, cell);
    let [x0, y0, x1, y1] = WINDOW;
    let (front, side) = (Vec2::new(w, h), Vec2::new(dp, h));
    // Interior walls, facing into the room (u x v points in).
    mesh.wall(k.wall, Vec3::ZERO, (Vec3::X, Vec3::Y), front, &[], cell);
    let window = [w - x1, y0, w - x0, y1];
    let back = (Vec3::new(w, 0.0, dp), (-Vec3::X, Vec3::Y));
    mesh.wall(k.wall, back.0, back.1, front, &[window], cell);
    mesh.wall(
        k.wall,
        Vec3::new(0.0, 0.0, dp),
        (-Vec3::Z, Vec3::Y),
        side,
        &[],
        cell,
    );
    mesh.wall(
        k.wall,
        Vec3::new(w, 0.0, 0.0),
        (Vec3::Z, Vec3::Y),
        side,
        &[],
        cell,
    );
    // The exterior shell, facing out, with the same opening.
    let coarse = 4.0 * cell;
    let (lo, hi) = (Vec3::splat(-t), Vec3::new(w + t, h + t, dp + t));
    let size = hi - lo;
    let (outer_front, outer_side) = (Vec2::new(size.x, size.y), Vec2::new(size.z, size.y));
    let ex = k.exterior;
    mesh.wall(ex, lo, (Vec3::Z, Vec3::Y), outer_side, &[], coarse);
    mesh.wall(
        ex,
        Vec3::new(hi.x, lo.y, hi.z),
        (-Vec3::Z, Vec3::Y),
        outer_side,
        &[],
        coarse,
    );
    mesh.wall(
        ex,
        Vec3::new(hi.x, lo.y, lo.z),
        (-Vec3::X, Vec3::Y),
        outer_front,
        &[],
        coarse,
    );
    mesh.wall(
        ex,
        outer_back(),
        (Vec3::X, Vec3::Y),
        outer_front,
        &[outer_opening()],
        coarse,
    );
    mesh.box_ends(ex, lo, hi);
    // The reveals: sill, head and jambs, from the interior to the exterior face.
    mesh.reveal(k.frame, back.0, back.1, window, Vec3::Z * t);
    let wh = y1 - y0;
    // A cross of mullions in the middle of the reveal: its shadow crosses the sunlit patch.
    let (xm, ym, bar) = (0.5 * (x0 + x1), y0 + 0.6 * wh, 0.025);
    let (z0, z1) = (dp + 0.05, dp + 0.1);
    let c = d.cell(0.1);
    mesh.cuboid(
        k.frame,
        Vec3::new(xm - bar, y0, z0),
        Vec3::new(xm + bar, y1, z1),
        c,
    );
    mesh.cuboid(
        k.frame,
        Vec3::new(x0, ym - bar, z0),
        Vec3::new(x1, ym + bar, z1),
        c,
    );
}

/// A run of base cabinets `length` long in its local frame: along +x from 0, front face on
/// z = 0 facing +z, back against a wall at z = -0.6; doors with bar handles, plinth,
/// countertop.
fn base_run(mesh: &mut Mesh, k: &Materials, length: f32, d: Detail) {
    let cell = d.cell(0.1);
    mesh.cuboid(
        k.cabinet,
        Vec3::new(0.0, 0.1, -0.58),
        Vec3::new(length, 0.86, -0.02),
        cell,
    );
    mesh.cuboid(
        k.plinth,
        Vec3::new(0.0, 0.0, -0.52),
        Vec3::new(length, 0.1, -0.06),
        cell,
    );
    mesh.cuboid(
        k.counter,
        Vec3::new(0.0, 0.86, -0.6),
        Vec3::new(length, 0.9, 0.02),
        cell,
    );
    doors(mesh, k, length, (0.12, 0.84), 0.62, d);
}

/// A run of wall cabinets `length` long, local frame as [`base_run`], 0.35 m deep.
fn upper_run(mesh: &mut Mesh, k: &Materials, length: f32, d: Detail) {
    let cell = d.cell(0.1);
    mesh.cuboid(
        k.cabinet,
        Vec3::new(0.0, 1.45, -0.35),
        Vec3::new(length, 2.2, -0.02),
        cell,
    );
    doors(mesh, k, length, (1.47, 2.18), 1.55, d);
}

/// Doors about 0.6 m wide across `length`, from height `y.0` to `y.1`, each with a vertical
/// bar handle from `handle_y` up 0.18 m, on the face z = 0.
fn doors(mesh: &mut Mesh, k: &Materials, length: f32, y: (f32, f32), handle_y: f32, d: Detail) {
    let count = (length / 0.6).round().max(1.0) as usize;
    let width = length / count as f32;
    for i in 0..count {
        let x = i as f32 * width;
        let (a, b) = (
            Vec3::new(x + 0.004, y.0, -0.02),
            Vec3::new(x + width - 0.004, y.1, 0.0),
        );
        mesh.cuboid(k.cabinet, a, b, d.cell(0.1));
        let hx = if i % 2 == 0 {
            x + width - 0.05
        } else {
            x + 0.05
        };
        let (h0, h1) = (handle_y, handle_y + 0.18);
        let path = [
            Vec3::new(hx, h0, -0.005),
            Vec3::new(hx, h0, 0.03),
            Vec3::new(hx, h1, 0.03),
            Vec3::new(hx, h1, -0.005),
        ];
        mesh.tube(k.steel, &path, d.steps(12.0, 3), |_| 0.007);
    }
}

/// Cabinets and counters on the back and left walls, the hob, the sink and the
/// refrigerator.
fn cabinets(mesh: &mut Mesh, k: &Materials, d: Detail) {
    let back_end = 4.25;
    // Back wall: turned half round, so that local +z (the fronts) faces -z.
    mesh.at(place(PI, Vec3::new(back_end, 0.0, DEPTH - 0.6)), |m| {
        base_run(m, k, back_end, d)
    });
    // Left wall: a quarter turn, fronts facing +x, running from the back toward z = 0.5.
    mesh.at(place(FRAC_PI_2, Vec3::new(0.6, 0.0, DEPTH - 0.6)), |m| {
        base_run(m, k, DEPTH - 0.6 - 0.5, d)
    });
    mesh.at(place(FRAC_PI_2, Vec3::new(0.35, 0.0, DEPTH)), |m| {
        upper_run(m, k, DEPTH - 0.5, d)
    });
    for (x0, x1) in [(0.35, 1.45), (3.55, back_end)] {
        mesh.at(place(PI, Vec3::new(x1, 0.0, DEPTH - 0.35)), |m| {
            upper_run(m, k, x1 - x0, d)
        });
    }
    let cell = d.cell(0.1);
    // The hob on the left counter, the sink under the window with its tap.
    mesh.cuboid(
        k.hob,
        Vec3::new(0.05, 0.9, 1.7),
        Vec3::new(0.55, 0.906, 2.3),
        cell,
    );
    let sink = (
        Vec3::new(2.1, 0.9, DEPTH - 0.5),
        Vec3::new(2.9, 0.905, DEPTH - 0.12),
    );
    mesh.cuboid(k.steel, sink.0, sink.1, cell);
    // A gooseneck: up from the counter, then a half circle over toward the basin.
    let n = d.steps(24.0, 3);
    let mut tap = vec![Vec3::new(2.5, 0.905, DEPTH - 0.08)];
    tap.extend((0..=n).map(|i| {
        let a = PI * i as f32 / n as f32;
        Vec3::new(2.5, 1.1 + 0.06 * a.sin(), DEPTH - 0.14 + 0.06 * a.cos())
    }));
    mesh.tube(k.steel, &tap, d.steps(16.0, 3), |_| 0.012);
    // The refrigerator, against the back wall at the end of the counter, with its handle.
    let (fa, fb) = (
        Vec3::new(4.3, 0.0, DEPTH - 0.7),
        Vec3::new(4.98, 1.95, DEPTH - 0.02),
    );
    mesh.cuboid(k.fridge, fa, fb, cell);
    let z = fa.z;
    let path = [
        Vec3::new(4.38, 0.95, z + 0.005),
        Vec3::new(4.38, 0.95, z - 0.04),
        Vec3::new(4.38, 1.6, z - 0.04),
        Vec3::new(4.38, 1.6, z + 0.005),
    ];
    mesh.tube(k.steel, &path, d.steps(12.0, 3), |_| 0.01);
}

/// The table (1.6 x 0.9 m, 0.76 m high) centred on the local origin, and five chairs.
fn table_and_chairs(mesh: &mut Mesh, k: &Materials, d: Detail) {
    let cell = d.cell(0.1);
    mesh.cuboid(
        k.table,
        Vec3::new(-0.8, 0.72, -0.45),
        Vec3::new(0.8, 0.76, 0.45),
        cell,
    );
    mesh.cuboid(
        k.table,
        Vec3::new(-0.7, 0.63, -0.36),
        Vec3::new(0.7, 0.72, 0.36),
        cell,
    );
    for (sx, sz) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
        mesh.at(
            Affine3A::from_translation(Vec3::new(0.7 * sx, 0.0, 0.36 * sz)),
            |m| objects::turned(m, k.table, 0.035, 0.63, d),
        );
    }
    // Two chairs on each long side facing the table, one at the +x end.
    let chairs = [
        (-0.4, -0.62, 0.0),
        (0.4, -0.62, 0.0),
        (-0.4, 0.62, PI),
        (0.4, 0.62, PI),
        (1.05, 0.0, -FRAC_PI_2),
    ];
    for (x, z, angle) in chairs {
        mesh.at(place(angle, Vec3::new(x, 0.0, z)), |m| chair(m, k, d));
    }
}

/// A chair on the local origin, its sitter facing +z: turned legs and back posts, a
/// spindle back with a top rail, stretchers.
fn chair(mesh: &mut Mesh, k: &Materials, d: Detail) {
    let cell = d.cell(0.1);
    let wood = k.chair;
    mesh.cuboid(
        wood,
        Vec3::new(-0.22, 0.43, -0.21),
        Vec3::new(0.22, 0.47, 0.21),
        cell,
    );
    for (x, z) in [(-0.19, -0.18), (0.19, -0.18), (-0.19, 0.18), (0.19, 0.18)] {
        mesh.at(Affine3A::from_translation(Vec3::new(x, 0.0, z)), |m| {
            objects::turned(m, wood, 0.02, 0.43, d)
        });
    }
    for x in [-0.19, 0.19] {
        mesh.at(Affine3A::from_translation(Vec3::new(x, 0.47, -0.19)), |m| {
            objects::turned(m, wood, 0.02, 0.51, d)
        });
    }
    mesh.cuboid(
        wood,
        Vec3::new(-0.21, 0.9, -0.21),
        Vec3::new(0.21, 0.97, -0.17),
        cell,
    );
    for i in 0..5 {
        let x = -0.12 + 0.06 * i as f32;
        mesh.at(Affine3A::from_translation(Vec3::new(x, 0.47, -0.19)), |m| {
            objects::turned(m, wood, 0.01, 0.43, d)
        });
    }
    let around = d.steps(12.0, 3);
    for x in [-0.19, 0.19] {
        let path = [Vec3::new(x, 0.15, -0.18), Vec3::new(x, 0.15, 0.18)];
        mesh.tube(wood, &path, around, |_| 0.012);
    }
    let path = [Vec3::new(-0.19, 0.12, 0.0), Vec3::new(0.19, 0.12, 0.0)];
    mesh.tube(wood, &path, around, |_| 0.012);
}

/// What stands on the table and the counters: a fruit bowl with fruit, a vase, plates,
/// cups, a kettle and a pot on the hob, bottles, jars and a cutting board.
fn tableware(mesh: &mut Mesh, k: &Materials, d: Detail) {
    let top = 0.76;
    let on = |x: f32, y: f32, z: f32| Affine3A::from_translation(Vec3::new(x, y, z));
    mesh.at(on(2.4, top, 2.2), |m| {
        objects::bowl(m, k.ceramic, 0.15, 0.08, d)
    });
    // Fruit heaped in the bowl: positions and kinds from the scene's fixed random sequence.
    let mut rng = Rng::new(1, Stream::Generate, &[0]);
    for i in 0..7 {
        let a = 2.0 * PI * (i as f32 / 6.0 + 0.1 * rng.next_f32());
        let (rho, layer) = if i < 6 { (0.065, 0.0) } else { (0.0, 0.04) };
        let r = 0.035 + 0.01 * rng.next_f32();
        let c = Vec3::new(
            2.4 + rho * a.cos(),
            top + 0.012 + r + layer,
            2.2 + rho * a.sin(),
        );
        let kind = rng.below(3) as usize;
        mesh.sphere(k.fruit[kind], c, r, d.steps(48.0, 4));
    }
    mesh.at(on(3.0, top, 2.2), |m| objects::vase(m, k.glaze, 0.3, d));
    for (x, z) in [(2.0, 1.95), (2.8, 1.95), (2.0, 2.45), (2.8, 2.45)] {
        mesh.at(on(x, top, z), |m| objects::plate(m, k.ceramic, 0.12, d));
    }
    for (x, z, angle) in [(1.75, 2.1, 0.5), (2.55, 2.6, 2.5)] {
        mesh.at(place(angle, Vec3::new(x, top, z)), |m| {
            objects::cup(m, k.ceramic, 0.04, d)
        });
    }
    let counter = 0.906;
    mesh.at(place(0.3, Vec3::new(0.3, counter, 1.85)), |m| {
        objects::teapot(m, k.steel, k.steel, 0.2, d)
    });
    mesh.at(on(0.3, counter, 2.15), |m| {
        objects::vessel(
            m,
            k.steel,
            |_| 0.1,
            0.14,
            0.004,
            (d.steps(64.0, 4), d.steps(8.0, 1)),
        )
    });
    for (i, (x, z, h)) in [(0.8, 4.2, 0.3), (0.95, 4.27, 0.27), (1.1, 4.2, 0.33)]
        .into_iter()
        .enumerate()
    {
        let m = if i == 1 { k.glaze } else { k.bottle };
        mesh.at(on(x, 0.9, z), |mesh| objects::bottle(mesh, m, h, d));
    }
    for z in [3.0, 3.2, 3.4] {
        mesh.at(on(0.3, 0.9, z), |m| {
            objects::vessel(
                m,
                k.ceramic,
                |s| 0.06 - 0.01 * s,
                0.16,
                0.004,
                (d.steps(48.0, 4), d.steps(12.0, 1)),
            )
        });
    }
    mesh.cuboid(
        k.board,
        Vec3::new(3.4, 0.9, 4.0),
        Vec3::new(3.8, 0.92, 4.3),
        d.cell(0.1),
    );
}
