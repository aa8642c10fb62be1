//! OBJ + MTL: the input up to its first NUL byte is the OBJ file, the rest the MTL file
//! (written as both m.mtl and cornell-box.mtl, whichever the OBJ's mtllib names), under a
//! fixed scene that looks at the Cornell box's extent.
#![no_main]

use libfuzzer_sys::fuzz_target;
use lightcuts::scene::Scene;
use lightcuts_fuzz::{render_tiny, scratch};

const SCENE: &str = "[film]\nwidth = 3\nheight = 2\n\n[camera]\nposition = [278.0, 273.0, -800.0]\n\
look_at = [278.0, 273.0, 0.0]\nfov_y_deg = 39.3\n\n[[mesh]]\nobj = \"m.obj\"\n\n\
[area_lights]\nsamples = 32\n";

fuzz_target!(|data: &[u8]| {
    let dir = scratch().join("obj");
    std::fs::create_dir_all(&dir).expect("folder");
    let (obj, mtl) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &[][..]),
    };
    std::fs::write(dir.join("m.obj"), obj).expect("write");
    std::fs::write(dir.join("m.mtl"), mtl).expect("write");
    std::fs::write(dir.join("cornell-box.mtl"), mtl).expect("write");
    let path = dir.join("scene.toml");
    std::fs::write(&path, SCENE).expect("write");
    if let Ok(scene) = Scene::load(&path) {
        render_tiny(scene);
    }
});
