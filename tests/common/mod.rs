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
