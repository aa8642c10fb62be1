//! Image textures (PNG or EXR), sampled bilinearly at a hit's UV.

use std::path::Path;

use glam::{Vec2, Vec3};

use super::texels::Texels;
use crate::error::{Error, Result};

/// An RGB texture in linear units.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "Texels")]
pub struct Texture {
    width: usize,
    height: usize,
    /// Row-major, first row at the top of the image.
    texels: Vec<Vec3>,
}

impl TryFrom<Texels> for Texture {
    type Error = String;

    fn try_from(t: Texels) -> std::result::Result<Texture, String> {
        let t = t.checked("texture")?;
        Ok(Texture {
            width: t.width,
            height: t.height,
            texels: t.texels,
        })
    }
}

impl Texture {
    /// Reads a PNG (8 or 16 bit, sRGB-encoded) or an OpenEXR file (linear).
    pub fn load(path: &Path) -> Result<Texture> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        match ext.as_str() {
            "png" => load_png(path),
            "exr" => {
                let image = crate::image::read_exr(path)?;
                if image.width == 0 || image.height == 0 {
                    return Err(Error::file(path, "texture has no pixels"));
                }
                if let Some(i) = image
                    .pixels
                    .iter()
                    .position(|p| p.iter().any(|c| !(c.is_finite() && *c >= 0.0)))
                {
                    let (x, y) = (i % image.width, i / image.width);
                    return Err(Error::file(
                        path,
                        format!("texel ({x}, {y}) is negative, NaN or infinite"),
                    ));
                }
                Ok(Texture {
                    width: image.width,
                    height: image.height,
                    texels: image.pixels.iter().map(|p| Vec3::from_array(*p)).collect(),
                })
            }
            _ => Err(Error::file(
                path,
                "unsupported texture format (use .png or .exr)",
            )),
        }
    }

    /// A texture of `width` x `height` texels, rows top first (for procedural textures).
    /// Panics if the sizes disagree: that is a bug of the caller, not bad input.
    pub fn new(width: usize, height: usize, texels: Vec<Vec3>) -> Texture {
        assert!(width > 0 && height > 0 && texels.len() == width * height);
        Texture {
            width,
            height,
            texels,
        }
    }

    /// The largest texel value per channel (what bounds the texture's contribution).
    pub fn max_value(&self) -> Vec3 {
        self.texels.iter().fold(Vec3::ZERO, |m, &t| m.max(t))
    }

    /// The texels, row-major, first row at the top.
    pub fn texels(&self) -> &[Vec3] {
        &self.texels
    }

    /// Columns and rows of texels.
    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// The texel value at `uv` (OBJ convention: v = 0 at the bottom), repeating outside
    /// [0, 1), bilinearly filtered.
    pub fn sample(&self, uv: Vec2) -> Vec3 {
        let x = uv.x.rem_euclid(1.0) * self.width as f32 - 0.5;
        let y = (1.0 - uv.y.rem_euclid(1.0)) * self.height as f32 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let at = |xi: f32, yi: f32| {
            let xi = (xi as i64).rem_euclid(self.width as i64) as usize;
            let yi = (yi as i64).rem_euclid(self.height as i64) as usize;
            self.texels[yi * self.width + xi]
        };
        let top = at(x0, y0).lerp(at(x0 + 1.0, y0), fx);
        let bottom = at(x0, y0 + 1.0).lerp(at(x0 + 1.0, y0 + 1.0), fx);
        top.lerp(bottom, fy)
    }
}

fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn load_png(path: &Path) -> Result<Texture> {
    let file = std::fs::File::open(path)
        .map_err(|e| Error::file(path, format!("cannot open texture: {e}")))?;
    let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
    decoder.set_transformations(png::Transformations::EXPAND);
    let bad = |e: png::DecodingError| Error::file(path, format!("malformed PNG: {e}"));
    let mut reader = decoder.read_info().map_err(bad)?;
    let header = reader.info();
    crate::limits::check_image_size(header.width as u64, header.height as u64)
        .map_err(|why| Error::file(path, format!("PNG: {why}")))?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| Error::file(path, "PNG too large"))?;
    let mut buf = vec![0; size];
    let info = reader.next_frame(&mut buf).map_err(bad)?;
    let (width, height) = (info.width as usize, info.height as usize);
    let channels = info.color_type.samples();
    let sixteen = info.bit_depth == png::BitDepth::Sixteen;
    let value = |i: usize| -> f32 {
        if sixteen {
            u16::from_be_bytes([buf[2 * i], buf[2 * i + 1]]) as f32 / 65535.0
        } else {
            buf[i] as f32 / 255.0
        }
    };
    if width == 0 || height == 0 {
        return Err(Error::file(path, "texture has no pixels"));
    }
    let mut texels = Vec::with_capacity(width * height);
    for p in 0..width * height {
        let base = p * channels;
        let rgb = if channels >= 3 {
            [value(base), value(base + 1), value(base + 2)]
        } else {
            [value(base); 3]
        };
        texels.push(Vec3::from_array(rgb.map(srgb_to_linear)));
    }
    Ok(Texture {
        width,
        height,
        texels,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_sampling_and_orientation() {
        // 2x1: left black, right white; rows: one.
        let t = Texture {
            width: 2,
            height: 2,
            texels: vec![Vec3::ZERO, Vec3::ONE, Vec3::splat(0.5), Vec3::splat(0.5)],
        };
        // Texel centres: u = 0.25 is the left column; v = 0.75 is the top row.
        assert_eq!(t.sample(Vec2::new(0.25, 0.75)), Vec3::ZERO);
        assert_eq!(t.sample(Vec2::new(0.75, 0.75)), Vec3::ONE);
        assert_eq!(t.sample(Vec2::new(0.75, 0.25)), Vec3::splat(0.5));
        assert!(
            (t.sample(Vec2::new(0.5, 0.75)) - Vec3::splat(0.5))
                .abs()
                .max_element()
                < 1e-6
        );
    }
}
