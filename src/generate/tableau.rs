//! `tableau`: after the paper's Tableau scene. Finely tessellated objects on a 2.2 x 1.3 m
//! table (metres, +y up, the camera on +z looking toward -z): a teapot, vases, bowls with
//! fruit, plates, a cup, goblets and a bottle, a trefoil knot, polished spheres, tori and a
//! stack of books. Lit by a procedural lat-long environment map (a sky gradient over a dim
//! ground with four bright softboxes) and indirect light; no area lights.

use std::f32::consts::{FRAC_PI_2, PI, TAU};

use glam::{Affine3A, Quat, Vec2, Vec3};

use super::mesh::{Mat, Mesh, Mtl};
use super::objects;
use super::scene_file::SceneSpec;
use super::{Built, Detail, Lights, scaled};
use crate::image::Image;
use crate::sampling::{Rng, Stream};

/// The environment map's file name.
pub(super) const ENVIRONMENT_FILE: &str = "environment.exr";

/// Lights at scale 1: the paper's tableau.
const ENVIRONMENT_LIGHTS: u32 = 3000;
const VPLS: u32 = 10_000;

/// Tessellation per axis at scale 1 relative to the shapes' base step counts: sets the
/// triangle count (about 630,000).
const DENSITY: f32 = 1.516;

/// Width of the environment map, pixels (height: half): 0.7 degrees a pixel, fine for
/// softboxes tens of degrees across.
const MAP_WIDTH: usize = 512;

/// Height of the table top, metres.
const TOP: f32 = 0.76;

/// The tableau's light counts at `scale`.
pub(super) fn lights(scale: f64) -> Lights {
    Lights {
        environment: scaled(ENVIRONMENT_LIGHTS, scale),
        vpls: scaled(VPLS, scale),
        ..Lights::default()
    }
}

/// A rectangle of the sky, in degrees: azimuth phi (0 toward +z, 90 toward +x) and elevation
/// above the horizon, with its radiance.
struct Softbox {
    phi: (f32, f32),
    elevation: (f32, f32),
    radiance: [f32; 3],
}

/// Key light front left and high, a fill on the right, a rim light behind the objects and a
/// low window strip behind left. Radiance in the scene's relative units: the key alone
/// gives a surface facing it an irradiance of about 3.
const SOFTBOXES: [Softbox; 4] = [
    Softbox {
        phi: (305.0, 330.0),
        elevation: (35.0, 53.0),
        radiance: [30.0, 29.0, 27.0],
    },
    Softbox {
        phi: (55.0, 85.0),
        elevation: (15.0, 35.0),
        radiance: [5.0, 5.5, 6.0],
    },
    Softbox {
        phi: (170.0, 190.0),
        elevation: (55.0, 70.0),
        radiance: [14.0, 14.0, 14.0],
    },
    Softbox {
        phi: (230.0, 265.0),
        elevation: (3.0, 25.0),
        radiance: [4.0, 3.6, 3.0],
    },
];

/// The environment: a sky from a warm horizon (0.8) to a blue zenith (0.4), a dim ground
/// (0.15) below the horizon, and the softboxes. Orientation as `[environment]` reads it:
/// row 0 is the zenith, column u looks toward (sin theta sin phi, cos theta, sin theta
/// cos phi) with phi = 2 pi u.
fn environment() -> Image {
    let (width, height) = (MAP_WIDTH, MAP_WIDTH / 2);
    let mut pixels = Vec::with_capacity(width * height);
    for j in 0..height {
        let theta = PI * (j as f32 + 0.5) / height as f32;
        let elevation = (FRAC_PI_2 - theta).to_degrees();
        for i in 0..width {
            let phi = 360.0 * (i as f32 + 0.5) / width as f32;
            let up = theta.cos();
            let mut c = if up > 0.0 {
                let s = up.sqrt();
                Vec3::new(0.8, 0.75, 0.68).lerp(Vec3::new(0.3, 0.4, 0.55), s)
            } else {
                Vec3::new(0.15, 0.13, 0.11)
            };
            for b in &SOFTBOXES {
                let inside = (b.phi.0..b.phi.1).contains(&phi)
                    && (b.elevation.0..b.elevation.1).contains(&elevation);
                if inside {
                    c = Vec3::from(b.radiance);
                }
            }
            pixels.push(c.to_array());
        }
    }
    Image::full(width, height, pixels)
}

/// The materials of the tableau.
struct Materials {
    table: Mat,
    porcelain: Mat,
    glaze: Mat,
    terracotta: Mat,
    celadon: Mat,
    gold: Mat,
    chrome: Mat,
    rubber: Mat,
    marble: Mat,
    glass: Mat,
    fruit: [Mat; 3],
    books: [Mat; 3],
    pewter: Mat,
}

impl Materials {
    fn new(mesh: &mut Mesh) -> Materials {
        let mut m = |mtl| mesh.material(mtl);
        Materials {
            table: m(Mtl::ward("table_walnut", [0.3, 0.18, 0.1], [0.1; 3], 0.18)),
            porcelain: m(Mtl::phong("porcelain", [0.8, 0.8, 0.78], [0.15; 3], 400.0)),
            glaze: m(Mtl::phong(
                "cobalt_glaze",
                [0.08, 0.15, 0.45],
                [0.25; 3],
                600.0,
            )),
            terracotta: m(Mtl::diffuse("terracotta", [0.6, 0.3, 0.18])),
            celadon: m(Mtl::ward("celadon", [0.4, 0.55, 0.45], [0.15; 3], 0.1)),
            gold: m(Mtl::phong(
                "gold",
                [0.25, 0.18, 0.05],
                [0.6, 0.5, 0.25],
                150.0,
            )),
            chrome: m(Mtl::phong("chrome", [0.05; 3], [0.85; 3], 2000.0)),
            rubber: m(Mtl::diffuse("red_rubber", [0.6, 0.08, 0.06])),
            marble: m(Mtl::ward("marble", [0.7, 0.68, 0.64], [0.1; 3], 0.05)),
            glass: m(Mtl::phong(
                "smoked_glass",
                [0.04, 0.05, 0.06],
                [0.4; 3],
                900.0,
            )),
            fruit: [
                m(Mtl::phong("orange", [0.8, 0.33, 0.04], [0.06; 3], 30.0)),
                m(Mtl::ward("apple", [0.55, 0.06, 0.04], [0.1; 3], 0.2)),
                m(Mtl::diffuse("lemon", [0.85, 0.75, 0.1])),
            ],
            books: [
                m(Mtl::diffuse("book_green", [0.1, 0.3, 0.15])),
                m(Mtl::diffuse("book_red", [0.45, 0.08, 0.06])),
                m(Mtl::diffuse("book_cream", [0.75, 0.7, 0.55])),
            ],
            pewter: m(Mtl::ward("pewter", [0.25; 3], [0.4; 3], 0.25)),
        }
    }
}

/// On the table top at (x, z), turned by `angle` about +y.
fn on(x: f32, z: f32, angle: f32) -> Affine3A {
    Affine3A::from_rotation_translation(Quat::from_rotation_y(angle), Vec3::new(x, TOP, z))
}

/// The tableau at `scale`.
pub(super) fn build(scale: f64) -> Built {
    let d = Detail::new(scale, DENSITY);
    let mut mesh = Mesh::default();
    let k = Materials::new(&mut mesh);
    table(&mut mesh, &k, d);
    mesh.at(on(-0.3, -0.05, 0.4), |m| {
        objects::teapot(m, k.porcelain, k.porcelain, 0.26, d)
    });
    mesh.at(on(0.35, -0.28, 0.2), |m| knot(m, k.gold, d));
    for (x, z, h, mat) in [
        (-0.75, -0.4, 0.42, k.glaze),
        (0.78, -0.42, 0.34, k.terracotta),
        (-0.95, 0.02, 0.26, k.celadon),
    ] {
        mesh.at(on(x, z, 0.0), |m| objects::vase(m, mat, h, d));
    }
    mesh.at(on(0.3, 0.22, 0.0), |m| {
        objects::bowl(m, k.porcelain, 0.14, 0.08, d)
    });
    mesh.at(on(-0.68, 0.36, 0.0), |m| {
        objects::bowl(m, k.glaze, 0.1, 0.06, d)
    });
    // Fruit in the big bowl: sizes and kinds from the scene's fixed random sequence.
    let mut rng = Rng::new(1, Stream::Generate, &[1]);
    for i in 0..5 {
        let a = TAU * (i as f32 / 5.0 + 0.08 * rng.next_f32());
        let r = 0.035 + 0.01 * rng.next_f32();
        let c = Vec3::new(0.3 + 0.06 * a.cos(), TOP + 0.012 + r, 0.22 + 0.06 * a.sin());
        mesh.sphere(k.fruit[rng.below(3) as usize], c, r, d.steps(48.0, 4));
    }
    mesh.at(on(-0.22, 0.42, 0.0), |m| {
        objects::plate(m, k.porcelain, 0.12, d);
        m.at(Affine3A::from_translation(Vec3::Y * 0.006), |m| {
            objects::cup(m, k.porcelain, 0.04, d)
        });
    });
    mesh.at(on(-0.5, -0.3, 0.0), |m| {
        objects::bottle(m, k.glass, 0.32, d)
    });
    for (x, z) in [(-0.42, 0.05), (0.02, -0.35)] {
        mesh.at(on(x, z, 0.0), |m| goblet(m, k.pewter, d));
    }
    // A row of polished spheres, each resting on the table.
    for (i, (r, mat)) in [
        (0.05, k.chrome),
        (0.04, k.rubber),
        (0.055, k.marble),
        (0.045, k.glass),
    ]
    .into_iter()
    .enumerate()
    {
        let c = Vec3::new(0.55 + 0.13 * i as f32, TOP + r, 0.08);
        mesh.sphere(mat, c, r, d.steps(96.0, 4));
    }
    // Tori: one lying flat, one standing on its rim.
    mesh.torus(
        k.gold,
        Vec3::new(0.05, TOP + 0.02, 0.2),
        0.07,
        0.02,
        d.steps(96.0, 3),
        d.steps(32.0, 3),
    );
    let standing = Affine3A::from_rotation_translation(
        Quat::from_rotation_y(0.6) * Quat::from_rotation_x(FRAC_PI_2),
        Vec3::new(0.62, TOP + 0.075, 0.42),
    );
    mesh.at(standing, |m| {
        m.torus(
            k.celadon,
            Vec3::ZERO,
            0.055,
            0.02,
            d.steps(96.0, 3),
            d.steps(32.0, 3),
        )
    });
    // A stack of three books, each turned a little on the one below.
    let mut y = TOP;
    for (i, (size, angle)) in [
        (Vec3::new(0.24, 0.04, 0.17), 0.1),
        (Vec3::new(0.21, 0.035, 0.15), -0.12),
        (Vec3::new(0.18, 0.03, 0.13), 0.25),
    ]
    .into_iter()
    .enumerate()
    {
        let place = Affine3A::from_rotation_translation(
            Quat::from_rotation_y(angle),
            Vec3::new(0.92, y, 0.38),
        );
        mesh.at(place, |m| {
            let h = Vec3::new(0.5 * size.x, 0.0, 0.5 * size.z);
            m.cuboid(k.books[i], -h, h + Vec3::Y * size.y, d.cell(0.01))
        });
        y += size.y;
    }
    Built {
        mesh,
        spec: SceneSpec {
            about:
                "Tableau (after Walter et al. 2005): units metres, +y up; objects on a table lit\n\
                    by the environment map environment.exr and indirect light."
                    .into(),
            eye: Vec3::new(0.1, 1.45, 1.85),
            look_at: Vec3::new(0.1, 0.78, -0.05),
            fov_y_deg: 45.0,
            lights: lights(scale),
            environment: Some((ENVIRONMENT_FILE.into(), 1.0)),
            sun: None,
            portals: Vec::new(),
            max_bounces: 3,
            clamp: 0.01,
        },
        environment: Some(environment()),
        fixtures: 0,
    }
}

/// The table: a walnut top 2.2 x 1.3 m, 4 cm thick, on an apron and four turned legs.
fn table(mesh: &mut Mesh, k: &Materials, d: Detail) {
    let cell = d.cell(0.05);
    mesh.cuboid(
        k.table,
        Vec3::new(-1.1, TOP - 0.04, -0.65),
        Vec3::new(1.1, TOP, 0.65),
        cell,
    );
    mesh.cuboid(
        k.table,
        Vec3::new(-1.0, TOP - 0.14, -0.55),
        Vec3::new(1.0, TOP - 0.04, 0.55),
        cell,
    );
    for (x, z) in [(-1.0, -0.55), (1.0, -0.55), (-1.0, 0.55), (1.0, 0.55)] {
        mesh.at(Affine3A::from_translation(Vec3::new(x, 0.0, z)), |m| {
            objects::turned(m, k.table, 0.04, TOP - 0.14, d)
        });
    }
}

/// A trefoil knot tube about 0.27 m across, standing in the local xy plane with its lowest
/// point on the local origin.
fn knot(mesh: &mut Mesh, m: Mat, d: Detail) {
    let (size, r) = (0.045, 0.016);
    let n = d.steps(600.0, 12);
    // (sin t + 2 sin 2t, cos t - 2 cos 2t, -sin 3t): its lowest y is -3, at t = pi.
    let path: Vec<Vec3> = (0..=n)
        .map(|i| {
            let t = TAU * i as f32 / n as f32;
            let p = Vec3::new(
                t.sin() + 2.0 * (2.0 * t).sin(),
                t.cos() - 2.0 * (2.0 * t).cos() + 3.0,
                -(3.0 * t).sin(),
            );
            p * size + Vec3::Y * r
        })
        .collect();
    mesh.tube(m, &path, d.steps(32.0, 3), |_| r);
}

/// A goblet 0.18 m tall: a foot, a stem and a cup.
fn goblet(mesh: &mut Mesh, m: Mat, d: Detail) {
    let foot: Vec<Vec2> = vec![
        Vec2::new(0.0, 0.0),
        Vec2::new(0.035, 0.0),
        Vec2::new(0.035, 0.004),
        Vec2::new(0.008, 0.012),
        Vec2::new(0.006, 0.09),
        Vec2::new(0.0, 0.09),
    ];
    mesh.revolve(m, &foot, d.steps(64.0, 4), false);
    mesh.at(Affine3A::from_translation(Vec3::Y * 0.085), |mesh| {
        objects::vessel(
            mesh,
            m,
            |s| 0.012 + 0.03 * (s * FRAC_PI_2).sin(),
            0.095,
            0.002,
            (d.steps(64.0, 4), d.steps(24.0, 1)),
        )
    });
}
