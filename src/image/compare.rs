//! Image comparison: per-pixel relative error against a reference.
//!
//! A pixel's relative error is the luminance of the per-channel absolute difference divided by
//! the reference pixel's luminance, that luminance floored at `FLOOR_FRACTION` times the mean
//! reference luminance of the compared pixels, so that black pixels do not divide by zero and
//! errors far below what the image shows elsewhere do not dominate.

use serde::Serialize;

use super::PixelSamples;
use crate::color::luminance;

/// The luminance floor as a fraction of the reference's mean luminance. Pixels darker than 1%
/// of the image's mean are judged by their absolute error at that level (in the spirit of the
/// epsilon of Rousselle et al.'s relMSE, 2011, but scale-free): deep-penumbra pixels at 1/1000
/// of the mean otherwise dominate the RMSE with errors nobody can see. A floor of 1e-3 of the
/// mean gives a relative RMSE of 1.2% between the Cornell box at 4608 and at 65536 area-light
/// samples, from 15 such pixels out of 1500; 1e-2 gives 0.15% (docs/benchmarks.md).
pub const FLOOR_FRACTION: f64 = 1e-2;

/// The metrics of one comparison.
#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    /// Pixels compared (every pixel of the reference).
    pub pixels: usize,
    /// sqrt(mean(e^2)) of the per-pixel relative errors e.
    pub relative_rmse: f64,
    /// mean(e).
    pub mean_relative_error: f64,
    /// max(e).
    pub max_relative_error: f64,
    /// The threshold of `fraction_over_threshold`.
    pub threshold: f64,
    /// Fraction of pixels with e > threshold.
    pub fraction_over_threshold: f64,
    /// The luminance floor used.
    pub luminance_floor: f64,
}

fn lum(c: [f32; 3]) -> f64 {
    luminance(glam::Vec3::from(c)) as f64
}

/// The floor under the reference luminance for `reference`.
pub fn luminance_floor(reference: &PixelSamples) -> f64 {
    let n = reference.pixels.len().max(1) as f64;
    let mean = reference.pixels.iter().map(|p| lum(p.2)).sum::<f64>() / n;
    (FLOOR_FRACTION * mean).max(f64::MIN_POSITIVE)
}

/// Per-pixel relative errors of `test` against every pixel of `reference`.
pub fn relative_errors(reference: &PixelSamples, test: &PixelSamples) -> Result<Vec<f64>, String> {
    if (reference.frame_width, reference.frame_height) != (test.frame_width, test.frame_height) {
        return Err(format!(
            "frames differ: reference {}x{}, test {}x{}",
            reference.frame_width, reference.frame_height, test.frame_width, test.frame_height
        ));
    }
    // The test's pixels by position, for a binary search: memory for the pixels there are,
    // not for the frame (a sparse file may name a frame of millions of pixels and hold ten).
    let mut lookup: Vec<((u32, u32), [f32; 3])> =
        test.pixels.iter().map(|&(x, y, c)| ((y, x), c)).collect();
    lookup.sort_by_key(|&(at, _)| at);
    let floor = luminance_floor(reference);
    reference
        .pixels
        .iter()
        .map(|&(x, y, r)| {
            let t = lookup
                .binary_search_by_key(&(y, x), |&(at, _)| at)
                .map(|i| lookup[i].1)
                .map_err(|_| format!("the test image has no pixel ({x}, {y})"))?;
            let diff = [0, 1, 2].map(|c| (t[c] - r[c]).abs());
            let e = lum(diff) / lum(r).max(floor);
            Ok(if e.is_nan() { f64::INFINITY } else { e })
        })
        .collect()
}

/// Compares `test` with `reference` at every pixel of the reference.
pub fn compare(
    reference: &PixelSamples,
    test: &PixelSamples,
    threshold: f64,
) -> Result<Comparison, String> {
    let errors = relative_errors(reference, test)?;
    let n = errors.len().max(1) as f64;
    Ok(Comparison {
        pixels: errors.len(),
        relative_rmse: (errors.iter().map(|e| e * e).sum::<f64>() / n).sqrt(),
        mean_relative_error: errors.iter().sum::<f64>() / n,
        max_relative_error: errors.iter().copied().fold(0.0, f64::max),
        threshold,
        fraction_over_threshold: errors.iter().filter(|&&e| e > threshold).count() as f64 / n,
        luminance_floor: luminance_floor(reference),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn samples(values: &[[f32; 3]]) -> PixelSamples {
        PixelSamples {
            frame_width: values.len(),
            frame_height: 1,
            pixels: values
                .iter()
                .enumerate()
                .map(|(i, &c)| (i as u32, 0, c))
                .collect(),
        }
    }

    #[test]
    fn metrics_of_known_errors() {
        let r = samples(&[[1.0; 3], [2.0; 3], [0.0; 3], [4.0; 3]]);
        let t = samples(&[[1.01; 3], [2.0; 3], [0.0; 3], [3.0; 3]]);
        let c = compare(&r, &t, 0.02).unwrap();
        // Errors: 0.01, 0, 0, 0.25 (grey: luminance = value).
        assert!((c.mean_relative_error - 0.26 / 4.0).abs() < 1e-6);
        assert!((c.max_relative_error - 0.25).abs() < 1e-6);
        assert!((c.relative_rmse - ((0.0001f64 + 0.0625) / 4.0).sqrt()).abs() < 1e-6);
        assert_eq!(c.fraction_over_threshold, 0.25);
    }

    #[test]
    fn black_reference_pixels_use_the_floor() {
        let r = samples(&[[1.0; 3], [0.0; 3]]);
        let t = samples(&[[1.0; 3], [0.001; 3]]);
        let e = relative_errors(&r, &t).unwrap();
        // floor = 1e-2 * mean(1, 0) = 5e-3; error = 1e-3 / 5e-3 = 0.2.
        assert!((e[1] - 0.2).abs() < 1e-4, "{e:?}");
    }

    #[test]
    fn missing_pixels_and_frame_mismatch_are_errors() {
        let r = samples(&[[1.0; 3], [1.0; 3]]);
        let mut t = samples(&[[1.0; 3], [1.0; 3]]);
        t.pixels.pop();
        assert!(compare(&r, &t, 0.02).is_err());
        assert!(compare(&r, &samples(&[[1.0; 3]]), 0.02).is_err());
    }
}
