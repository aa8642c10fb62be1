//! Images in and out: OpenEXR (linear, 32-bit float), PNG previews (sRGB), the sparse pixel
//! files of `--pixels`, and the comparison metrics of `lightcuts compare`.

mod compare;
mod exr_io;
mod falsecolor;
pub mod font;
mod png_out;
mod sparse;
mod tiles;

pub use compare::{Comparison, compare, luminance_floor, relative_errors};
pub use exr_io::{TAG_ATTRIBUTE, read_exr, read_exr_tagged, write_exr, write_exr_tagged};
pub use falsecolor::{MARKED, Marks, Scale, write_false_color, write_false_color_marked};
pub use png_out::{write_png, write_rgb8};
pub use sparse::{read_sparse, write_sparse};
pub use tiles::{RenderTag, Tile, Tiling, merge_tiles};

use std::path::Path;

use crate::error::{Error, Result};

/// A dense RGB image in linear units, rows top first, placed at (`x0`, `y0`) of a frame of
/// `frame_width` x `frame_height` pixels (a crop of it, or all of it).
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Row-major pixels.
    pub pixels: Vec<[f32; 3]>,
    /// Column of the full frame where this image starts.
    pub x0: usize,
    /// Row of the full frame where this image starts.
    pub y0: usize,
    /// Width of the full frame.
    pub frame_width: usize,
    /// Height of the full frame.
    pub frame_height: usize,
}

/// Pixels of a frame, each with its position: what `compare` compares.
#[derive(Clone, Debug, PartialEq)]
pub struct PixelSamples {
    /// Width of the full frame.
    pub frame_width: usize,
    /// Height of the full frame.
    pub frame_height: usize,
    /// (x, y, linear RGB), in increasing order of y * width + x.
    pub pixels: Vec<(u32, u32, [f32; 3])>,
}

impl Image {
    /// A whole frame of `width` x `height` pixels, rows top first.
    pub fn full(width: usize, height: usize, pixels: Vec<[f32; 3]>) -> Image {
        Image {
            width,
            height,
            pixels,
            x0: 0,
            y0: 0,
            frame_width: width,
            frame_height: height,
        }
    }

    /// The pixels with their frame positions.
    pub fn to_samples(&self) -> PixelSamples {
        let pixels = (0..self.height)
            .flat_map(|y| (0..self.width).map(move |x| (x, y)))
            .map(|(x, y)| {
                (
                    (x + self.x0) as u32,
                    (y + self.y0) as u32,
                    self.pixels[y * self.width + x],
                )
            })
            .collect();
        PixelSamples {
            frame_width: self.frame_width,
            frame_height: self.frame_height,
            pixels,
        }
    }
}

/// The first four bytes of every OpenEXR file.
const EXR_MAGIC: [u8; 4] = [0x76, 0x2f, 0x31, 0x01];

/// Reads an EXR image or a sparse pixel file (told apart by their first bytes).
pub fn read_samples(path: &Path) -> Result<PixelSamples> {
    let mut head = [0u8; 4];
    let n = std::io::Read::read(
        &mut std::fs::File::open(path)
            .map_err(|e| Error::file(path, format!("cannot open: {e}")))?,
        &mut head,
    )
    .map_err(|e| Error::file(path, format!("cannot read: {e}")))?;
    if n == 4 && head == EXR_MAGIC {
        Ok(read_exr(path)?.to_samples())
    } else {
        read_sparse(path)
    }
}

/// Checks, before a long render, that `path` can be created: its directory exists and a file
/// can be written there. Leaves no file behind unless one was already there.
pub fn check_writable(path: &Path) -> Result<()> {
    if path.is_dir() {
        return Err(Error::file(path, "output path is a directory"));
    }
    let existed = path.exists();
    match std::fs::OpenOptions::new()
        .append(true)
        .create(true)
        .open(path)
    {
        Ok(_) => {
            if !existed {
                let _ = std::fs::remove_file(path);
            }
            Ok(())
        }
        Err(e) => Err(Error::file(path, format!("cannot write output: {e}"))),
    }
}

/// Writes a file by `write` under a temporary name beside `path`, then renames it to `path`:
/// a reader (a merge, `--skip-existing`) never finds half a file there, even when the writer
/// was killed.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&Path) -> std::io::Result<()>,
) -> Result<()> {
    let name = path
        .file_name()
        .map_or_else(|| std::ffi::OsString::from("output"), |n| n.to_os_string());
    let mut temporary = std::ffi::OsString::from(".");
    temporary.push(&name);
    temporary.push(format!(".{}.partial", std::process::id()));
    let temporary = path.with_file_name(temporary);
    let result = write(&temporary).and_then(|()| std::fs::rename(&temporary, path));
    result.map_err(|e| {
        let _ = std::fs::remove_file(&temporary);
        Error::Internal(format!("{}: cannot write: {e}", path.display()))
    })
}
