//! The sparse pixel file of `--pixels`: plain text, so that any tool can read it.
//!
//! ```text
//! lightcuts-sparse 1
//! frame 320 240
//! # x y r g b   (linear RGB; floats written so that they read back to the same bits)
//! 17 4 0.125 0.5 0.25
//! ```

use std::fmt::Write as _;
use std::path::Path;

use super::PixelSamples;
use crate::error::{Error, Result};

const MAGIC: &str = "lightcuts-sparse 1";

/// Writes `samples` in the sparse format.
pub fn write_sparse(path: &Path, samples: &PixelSamples) -> Result<()> {
    let mut text = format!(
        "{MAGIC}\nframe {} {}\n# x y r g b\n",
        samples.frame_width, samples.frame_height
    );
    for (x, y, [r, g, b]) in &samples.pixels {
        // `{}` on f32 prints the shortest text that parses back to the same value.
        let _ = writeln!(text, "{x} {y} {r} {g} {b}");
    }
    std::fs::write(path, text)
        .map_err(|e| Error::Internal(format!("{}: cannot write: {e}", path.display())))
}

/// Reads a sparse pixel file; errors name the line.
pub fn read_sparse(path: &Path) -> Result<PixelSamples> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::file(path, format!("neither an EXR nor a sparse pixel file: {e}")))?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim_start().starts_with('#') && !l.trim().is_empty());
    match lines.next() {
        Some((_, l)) if l.trim() == MAGIC => {}
        _ => {
            return Err(Error::at_line(
                path,
                1,
                format!("neither an EXR nor a sparse pixel file (expected '{MAGIC}')"),
            ));
        }
    }
    let (frame_line, (frame_width, frame_height)): (usize, (usize, usize)) = match lines.next() {
        Some((i, l)) => {
            let w: Vec<&str> = l.split_whitespace().collect();
            match (
                w.as_slice(),
                w.get(1).and_then(|s| s.parse().ok()),
                w.get(2).and_then(|s| s.parse().ok()),
            ) {
                (["frame", _, _], Some(a), Some(b)) => (i + 1, (a, b)),
                _ => return Err(Error::at_line(path, i + 1, "expected 'frame WIDTH HEIGHT'")),
            }
        }
        None => return Err(Error::at_line(path, 2, "expected 'frame WIDTH HEIGHT'")),
    };
    // Comparing allocates per pixel of the frame: a huge frame is refused here, not by the
    // allocator.
    crate::limits::check_image_size(frame_width as u64, frame_height as u64)
        .map_err(|why| Error::at_line(path, frame_line, format!("frame: {why}")))?;
    let mut pixels = Vec::new();
    for (i, l) in lines {
        let bad = || Error::at_line(path, i + 1, "expected 'x y r g b'");
        let w: Vec<&str> = l.split_whitespace().collect();
        if w.len() != 5 {
            return Err(bad());
        }
        let x: u32 = w[0].parse().map_err(|_| bad())?;
        let y: u32 = w[1].parse().map_err(|_| bad())?;
        let mut rgb = [0.0f32; 3];
        for c in 0..3 {
            rgb[c] = w[2 + c].parse().map_err(|_| bad())?;
        }
        if x as usize >= frame_width || y as usize >= frame_height {
            return Err(Error::at_line(
                path,
                i + 1,
                format!("pixel ({x}, {y}) is outside the {frame_width}x{frame_height} frame"),
            ));
        }
        pixels.push((x, y, rgb));
    }
    pixels.sort_by_key(|&(x, y, _)| (y, x));
    Ok(PixelSamples {
        frame_width,
        frame_height,
        pixels,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_bits() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.sparse");
        let s = PixelSamples {
            frame_width: 5,
            frame_height: 4,
            pixels: vec![(1, 0, [0.1, 1e-30, 3.4e38]), (4, 3, [1.0 / 3.0, 0.0, 7.25])],
        };
        write_sparse(&path, &s).unwrap();
        assert_eq!(read_sparse(&path).unwrap(), s);
    }
}
