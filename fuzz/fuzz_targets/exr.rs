//! The EXR readers: any bytes as an image (`compare`'s reader), an environment map and a
//! texture. Each gives an error or an image, and never allocates what the header merely
//! claims (libFuzzer's -rss_limit_mb catches that).
#![no_main]

use libfuzzer_sys::fuzz_target;
use lightcuts::image::{read_exr, read_samples};
use lightcuts::lights::LatLong;
use lightcuts::scene::Texture;
use lightcuts_fuzz::scratch;

fuzz_target!(|data: &[u8]| {
    let path = scratch().join("input.exr");
    std::fs::write(&path, data).expect("write");
    if let Ok(image) = read_exr(&path) {
        assert_eq!(image.pixels.len(), image.width * image.height);
    }
    let _ = read_samples(&path);
    let _ = LatLong::load(&path);
    let _ = Texture::load(&path);
});
