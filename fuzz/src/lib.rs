//! What the fuzz targets share: a scratch folder per process (the readers take paths) and a
//! tiny render of whatever scene loaded, whose pixels must all be finite.

use std::path::{Path, PathBuf};

use lightcuts::render::{Pixels, Prepared, RenderOptions, Selection, render};
use lightcuts::scene::{Method, Scene};

/// The Cornell box's mesh and materials, which the scene inputs may refer to.
pub const CORNELL_OBJ: &str = include_str!("../../scenes/cornell-box/cornell-box.obj");
/// Its MTL file.
pub const CORNELL_MTL: &str = include_str!("../../scenes/cornell-box/cornell-box.mtl");

/// A folder of this process's own, created on first use, holding the Cornell box's files
/// and a small environment map (`map.exr`).
pub fn scratch() -> &'static Path {
    static DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        // The process id at a fixed width: the prepared-file target's payload holds this
        // path, and an input's offsets must land on the same fields in every process.
        let dir = std::env::temp_dir().join(format!("lightcuts-fuzz-{:010}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("scratch folder");
        std::fs::write(dir.join("cornell-box.obj"), CORNELL_OBJ).expect("write");
        std::fs::write(dir.join("cornell-box.mtl"), CORNELL_MTL).expect("write");
        let pixels = (0..32 * 16).map(|i| [1.0, (i % 7) as f32, 0.5]).collect();
        lightcuts::image::write_exr(
            &dir.join("map.exr"),
            &lightcuts::image::Image::full(32, 16, pixels),
        )
        .expect("write map");
        dir
    })
}

/// Renders a loaded scene at 3 x 2 pixels with a few lights of each kind, by brute force and
/// by lightcuts, and panics (a finding) if a pixel is not finite or Embree reported an error:
/// an accepted scene must give a correct image, not NaN.
pub fn render_tiny(mut scene: Scene) {
    if scene.check_resources().is_err() {
        return;
    }
    scene.film.width = 3;
    scene.film.height = 2;
    scene.film.spp = 1;
    scene.area_light_samples = scene.area_light_samples.min(32);
    for map in [&mut scene.environment, &mut scene.sky]
        .into_iter()
        .flatten()
    {
        map.lights = map.lights.min(16);
    }
    scene.indirect.vpls = scene.indirect.vpls.min(16);
    scene.indirect.max_bounces = scene.indirect.max_bounces.min(3);
    let Ok(prepared) = Prepared::new(scene, 1) else {
        return;
    };
    render_finite(&prepared);
}

/// Renders `prepared` (its film as it is: keep it tiny) by brute force, lightcuts and mdlc,
/// and panics (a finding) if a pixel is not finite or Embree reported an error.
pub fn render_finite(prepared: &Prepared) {
    for method in [Method::Brute, Method::Lightcuts, Method::Mdlc] {
        let mut options = RenderOptions::new(method, Selection::Full);
        options.threads = 1;
        let output = render(prepared, &options).expect("a loaded scene renders");
        prepared
            .rays
            .check_queries()
            .expect("no Embree error during the ray queries");
        let Pixels::Image(image) = output.pixels else {
            unreachable!("a full frame is an image")
        };
        for p in &image.pixels {
            assert!(
                p.iter().all(|c| c.is_finite()),
                "{method:?} rendered a non-finite pixel {p:?}"
            );
        }
    }
}
