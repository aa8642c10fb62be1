//! The scene file: any text as scene.toml beside the Cornell box's OBJ and MTL and a small
//! EXR map. Loading gives an error or a scene, and a loaded scene renders finite pixels.
#![no_main]

use libfuzzer_sys::fuzz_target;
use lightcuts::scene::Scene;
use lightcuts_fuzz::{render_tiny, scratch};

fuzz_target!(|data: &[u8]| {
    let path = scratch().join("scene.toml");
    std::fs::write(&path, data).expect("write");
    if let Ok(scene) = Scene::load(&path) {
        render_tiny(scene);
    }
});
