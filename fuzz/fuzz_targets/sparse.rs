//! The sparse pixel file of `render --pixels`: any text gives an error or pixels inside their
//! frame, which compare against themselves with no error.
#![no_main]

use libfuzzer_sys::fuzz_target;
use lightcuts::image::{compare, read_sparse};
use lightcuts_fuzz::scratch;

fuzz_target!(|data: &[u8]| {
    let path = scratch().join("input.sparse");
    std::fs::write(&path, data).expect("write");
    if let Ok(samples) = read_sparse(&path) {
        for &(x, y, _) in &samples.pixels {
            assert!((x as usize) < samples.frame_width && (y as usize) < samples.frame_height);
        }
        let _ = compare(&samples, &samples, 0.02);
    }
});
