//! Helpers shared by the whole-program tests: scenes written to temporary folders, and the
//! `lightcuts` binary run on them.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Output;

/// A temporary folder holding a test scene.
pub struct Dir {
    dir: tempfile::TempDir,
}

impl Dir {
    /// An empty folder.
    pub fn new() -> Dir {
        Dir {
            dir: tempfile::tempdir().expect("temporary folder"),
        }
    }

    /// Writes `contents` to `name` in the folder and returns its path.
    pub fn write(&self, name: &str, contents: impl AsRef<[u8]>) -> PathBuf {
        let path = self.path(name);
        std::fs::write(&path, contents).expect("write test file");
        path
    }

    /// The path of `name` in the folder.
    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }
}

/// Runs the `lightcuts` binary.
pub fn lightcuts<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_lightcuts"))
        .args(args)
        .output()
        .expect("run lightcuts")
}

/// Runs `lightcuts args`, asserts exit code 2 (bad input) with no panic, and returns stderr.
pub fn fails(args: &[&str]) -> String {
    let o = lightcuts(args);
    let err = stderr(&o);
    assert_eq!(
        o.status.code(),
        Some(2),
        "expected exit code 2; stderr: {err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    err
}

/// `lightcuts render SCENE -o OUT --quiet` plus `args`, expected to fail as [`fails`] does;
/// returns stderr.
pub fn render_fails(scene: &Path, out: &Path, args: &[&str]) -> String {
    let mut all = vec![
        "render",
        scene.to_str().expect("UTF-8 path"),
        "-o",
        out.to_str().expect("UTF-8 path"),
        "--quiet",
    ];
    all.extend(args);
    fails(&all)
}

/// stderr as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A 2000 x 2000 square in the plane y = 0, centred on the origin, facing +y, with material
/// `material` (defined in the scene file).
pub const FLOOR_OBJ: &str = "\
v -1000 0 -1000
v -1000 0 1000
v 1000 0 1000
v 1000 0 -1000
f 1 2 3 4
";

/// A 200 x 200 square at height 150, centred over the origin.
pub const OCCLUDER_OBJ: &str = "\
v -100 150 -100
v -100 150 100
v 100 150 100
v 100 150 -100
f 1 2 3 4
";

/// The scene text for a camera 800 above the origin looking down (image top toward -z),
/// `width` x `height` pixels, diffuse floor of albedo `ALBEDO`, plus `extra` TOML.
pub fn floor_scene(width: u32, height: u32, extra: &str) -> String {
    format!(
        "[film]\nwidth = {width}\nheight = {height}\n\n\
         [camera]\nposition = [0.0, 800.0, 0.0]\nlook_at = [0.0, 0.0, 0.0]\nup = [0.0, 0.0, -1.0]\nfov_y_deg = 60.0\n\n\
         [[mesh]]\nobj = \"floor.obj\"\nmaterial = \"floor\"\n\n\
         [[material]]\nname = \"floor\"\ntype = \"diffuse\"\nalbedo = [{}, {}, {}]\n\n{extra}",
        ALBEDO[0], ALBEDO[1], ALBEDO[2]
    )
}

/// The floor's albedo.
pub const ALBEDO: [f32; 3] = [0.5, 0.25, 0.8];

/// Path of the Cornell box scene in the repository.
pub fn cornell_box() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/cornell-box/scene.toml")
}

/// A room 1000 units wide (floor, back and side walls) with four box pillars, as OBJ text.
pub fn room_obj() -> String {
    let mut obj = String::new();
    let quad = |obj: &mut String, c: [[f32; 3]; 4]| {
        for v in c {
            obj.push_str(&format!("v {} {} {}\n", v[0], v[1], v[2]));
        }
        obj.push_str("f -4 -3 -2 -1\n");
    };
    quad(
        &mut obj,
        [
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 1000.0],
            [1000.0, 0.0, 1000.0],
            [1000.0, 0.0, 0.0],
        ],
    );
    quad(
        &mut obj,
        [
            [0.0, 0.0, 1000.0],
            [0.0, 600.0, 1000.0],
            [1000.0, 600.0, 1000.0],
            [1000.0, 0.0, 1000.0],
        ],
    );
    quad(
        &mut obj,
        [
            [0.0, 0.0, 0.0],
            [0.0, 600.0, 0.0],
            [0.0, 600.0, 1000.0],
            [0.0, 0.0, 1000.0],
        ],
    );
    quad(
        &mut obj,
        [
            [1000.0, 0.0, 0.0],
            [1000.0, 0.0, 1000.0],
            [1000.0, 600.0, 1000.0],
            [1000.0, 600.0, 0.0],
        ],
    );
    for (x, z) in [
        (250.0, 300.0),
        (700.0, 350.0),
        (400.0, 700.0),
        (800.0, 750.0),
    ] {
        let (x0, x1, z0, z1, h) = (x - 40.0, x + 40.0, z - 40.0, z + 40.0, 350.0);
        quad(
            &mut obj,
            [[x0, h, z0], [x0, h, z1], [x1, h, z1], [x1, h, z0]],
        );
        quad(
            &mut obj,
            [[x0, 0.0, z0], [x0, h, z0], [x1, h, z0], [x1, 0.0, z0]],
        );
        quad(
            &mut obj,
            [[x1, 0.0, z1], [x1, h, z1], [x0, h, z1], [x0, 0.0, z1]],
        );
        quad(
            &mut obj,
            [[x0, 0.0, z1], [x0, h, z1], [x0, h, z0], [x0, 0.0, z0]],
        );
        quad(
            &mut obj,
            [[x1, 0.0, z0], [x1, h, z0], [x1, h, z1], [x1, 0.0, z1]],
        );
    }
    obj
}

/// The room's scene file: camera in front looking in, `width` x `height`, diffuse walls.
pub fn room_scene(width: u32, height: u32) -> String {
    format!(
        "[film]\nwidth = {width}\nheight = {height}\n\n\
         [camera]\nposition = [500.0, 450.0, -700.0]\nlook_at = [500.0, 150.0, 500.0]\nfov_y_deg = 50.0\n\n\
         [[mesh]]\nobj = \"room.obj\"\nmaterial = \"wall\"\n\n\
         [[material]]\nname = \"wall\"\ntype = \"diffuse\"\nalbedo = [0.7, 0.6, 0.5]\n"
    )
}

/// `n` lights in the room, half omni and half oriented, of random colour and of intensities
/// spread over four orders of magnitude, drawn from `seed`.
pub fn room_lights(n: usize, seed: u64) -> lightcuts::lights::LightSet {
    use glam::Vec3;
    use lightcuts::lights::{LightSet, OmniLight, OrientedLight};
    use lightcuts::sampling::{Rng, Stream};
    let mut rng = Rng::new(seed, Stream::Camera, &[0x11]);
    let mut set = LightSet::default();
    for i in 0..n {
        let mut f = || rng.next_f32();
        let position = Vec3::new(20.0 + 960.0 * f(), 30.0 + 540.0 * f(), 20.0 + 960.0 * f());
        let colour = Vec3::new(0.2 + f(), 0.2 + f(), 0.2 + f());
        let intensity = colour * 10f32.powf(4.0 * f() - 2.0) * (2e6 / n as f32);
        if i % 2 == 0 {
            set.omni.push(OmniLight {
                position,
                intensity,
            });
        } else {
            let normal = Vec3::new(f() - 0.5, -f(), f() - 0.5).normalize();
            set.oriented.push(OrientedLight {
                position,
                normal,
                intensity: intensity * 3.0,
                clamp_distance_squared: 0.0,
            });
        }
    }
    set
}

/// The Cornell box at `width` x `height`, prepared.
pub fn cornell(width: u32, height: u32) -> lightcuts::render::Prepared {
    let mut scene = lightcuts::scene::Scene::load(&cornell_box()).expect("Cornell box loads");
    (scene.film.width, scene.film.height) = (width, height);
    lightcuts::render::Prepared::new(scene, 2).expect("Cornell box prepares")
}

/// The room at `width` x `height` lit by `room_lights(lights, 7)`, prepared.
pub fn room(width: u32, height: u32, lights: usize) -> lightcuts::render::Prepared {
    let dir = Dir::new();
    dir.write("room.obj", room_obj());
    let path = dir.write("scene.toml", room_scene(width, height));
    let mut scene = lightcuts::scene::Scene::load(&path).expect("room loads");
    scene.lights = room_lights(lights, 7);
    lightcuts::render::Prepared::new(scene, 2).expect("room prepares")
}

/// Renders `selection` of `prepared` by `method` (its default settings, but `cut` for
/// lightcuts and mdlc) with seed 1 on two threads.
pub fn run(
    prepared: &lightcuts::render::Prepared,
    method: lightcuts::scene::Method,
    selection: lightcuts::render::Selection,
    cut: lightcuts::cuts::CutSettings,
) -> lightcuts::render::RenderOutput {
    let integrator = lightcuts::scene::MethodSettings::defaults(method).with_cut(cut);
    let options = lightcuts::render::RenderOptions {
        threads: 2,
        ..lightcuts::render::RenderOptions::new(integrator, selection)
    };
    lightcuts::render::render(prepared, &options).expect("render")
}

/// Writes a `width` x `height` OpenEXR image of radiance `value` in every channel.
pub fn write_constant_exr(path: &Path, width: usize, height: usize, value: f32) {
    let image = lightcuts::image::Image::full(width, height, vec![[value; 3]; width * height]);
    lightcuts::image::write_exr(path, &image).expect("write EXR");
}

/// The pixels of a full-frame render of `prepared` by `method` (its default settings) with
/// seed 1 on `threads` threads: what the same-bits tests compare.
pub fn full_frame_pixels(
    prepared: &lightcuts::render::Prepared,
    method: lightcuts::scene::Method,
    threads: usize,
) -> Vec<[f32; 3]> {
    let options = lightcuts::render::RenderOptions {
        threads,
        ..lightcuts::render::RenderOptions::new(
            lightcuts::scene::MethodSettings::defaults(method),
            lightcuts::render::Selection::Full,
        )
    };
    match lightcuts::render::render(prepared, &options)
        .expect("render")
        .pixels
    {
        lightcuts::render::Pixels::Image(image) => image.pixels,
        lightcuts::render::Pixels::Samples(_) => unreachable!("a full frame is an image"),
    }
}

/// `scene` at `width` pixels across (its aspect kept) and `spp` eye rays per pixel: the
/// benchmarks' frame.
pub fn resized(
    mut scene: lightcuts::scene::Scene,
    width: u32,
    spp: u32,
) -> lightcuts::scene::Scene {
    let aspect = scene.film.height as f32 / scene.film.width as f32;
    scene.film.width = width;
    scene.film.height = ((width as f32 * aspect).round() as u32).max(1);
    scene.film.spp = spp;
    scene
}

/// A render's error against a reference, over pixels: relative RMSE, mean and median
/// relative error (as `lightcuts compare` computes a pixel's). Where a method draws lights
/// at random, a few pixels decide the RMSE; the median and mean say what is typical.
#[derive(Clone, Copy, Debug)]
pub struct Errors {
    /// Relative RMSE.
    pub rmse: f64,
    /// Mean relative error.
    pub mean: f64,
    /// Median relative error.
    pub median: f64,
}

/// The [`Errors`] of `test` against `reference`, which it must cover.
pub fn errors(
    reference: &lightcuts::image::PixelSamples,
    test: &lightcuts::image::PixelSamples,
) -> Errors {
    let rmse = lightcuts::image::compare(reference, test, 0.02)
        .expect("the test covers the reference")
        .relative_rmse;
    let mut e =
        lightcuts::image::relative_errors(reference, test).expect("the test covers the reference");
    e.sort_by(f64::total_cmp);
    Errors {
        rmse,
        mean: e.iter().sum::<f64>() / e.len().max(1) as f64,
        median: e[e.len() / 2],
    }
}
