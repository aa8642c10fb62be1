//! OpenEXR through the exr crate.

use std::path::Path;

use exr::prelude::*;

use super::Image;
use crate::error::{Error, Result};
use crate::limits::check_image_size;

/// Name of the custom attribute (a string vector) in which renders record what made them
/// ([`RenderTag`](super::RenderTag)). One attribute, not one per entry: the exr crate keeps
/// custom attributes in a hash map and writes them in its random order, and the same render
/// must give the same bytes.
pub const TAG_ATTRIBUTE: &str = "lightcuts";

/// Writes `image` as 32-bit float RGB, its data window at (`x0`, `y0`) of a display window the
/// size of the full frame (so a crop sits where it belongs). Blocks are written in increasing
/// order, not in the order the parallel compressor finishes them, so that the same image
/// always gives the same bytes.
pub fn write_exr(path: &Path, image: &Image) -> Result<()> {
    write_exr_tagged(path, image, &[])
}

/// [`write_exr`] with `tag` (if not empty) in the [`TAG_ATTRIBUTE`] attribute and the
/// program's name and version in the standard `software` attribute, written under a
/// temporary name and renamed into place, so that no reader sees half an image.
pub fn write_exr_tagged(path: &Path, image: &Image, tag: &[String]) -> Result<()> {
    let channels = SpecificChannels::rgb(|p: Vec2<usize>| {
        let [r, g, b] = image.pixels[p.y() * image.width + p.x()];
        (r, g, b)
    });
    let mut attributes = LayerAttributes {
        layer_position: Vec2(image.x0 as i32, image.y0 as i32),
        ..LayerAttributes::default()
    };
    if !tag.is_empty() {
        let texts = tag
            .iter()
            .map(|t| {
                Text::new_or_none(t).ok_or_else(|| {
                    Error::Internal(format!("EXR attribute text is not Latin-1: {t}"))
                })
            })
            .collect::<Result<Vec<Text>>>()?;
        attributes.software_name =
            Some(Text::from(concat!("lightcuts ", env!("CARGO_PKG_VERSION"))));
        attributes
            .other
            .insert(Text::from(TAG_ATTRIBUTE), AttributeValue::TextVector(texts));
    }
    let layer = Layer::new(
        (image.width, image.height),
        attributes,
        Encoding {
            line_order: LineOrder::Increasing,
            ..Encoding::FAST_LOSSLESS
        },
        channels,
    );
    let mut exr_image = exr::image::Image::from_layer(layer);
    exr_image.attributes.display_window =
        IntegerBounds::new(Vec2(0, 0), Vec2(image.frame_width, image.frame_height));
    super::write_atomically(path, |to| {
        exr_image
            .write()
            .to_file(to)
            .map_err(|e| std::io::Error::other(format!("EXR: {e}")))
    })
}

/// Reads an EXR as [`read_exr`] does, with the entries of its [`TAG_ATTRIBUTE`] attribute
/// (`None` if it has none: not written by a lightcuts render).
pub fn read_exr_tagged(path: &Path) -> Result<(Image, Option<Vec<String>>)> {
    let image = read_exr(path)?;
    let meta = exr::meta::MetaData::read_from_file(path, false)
        .map_err(|e| Error::file(path, format!("cannot read EXR: {e}")))?;
    let tag = meta.headers.first().and_then(|h| {
        match h.own_attributes.other.get(&Text::from(TAG_ATTRIBUTE)) {
            Some(AttributeValue::TextVector(texts)) => {
                Some(texts.iter().map(|t| t.to_string()).collect())
            }
            _ => None,
        }
    });
    Ok((image, tag))
}

/// Reads the first RGB(A) layer of an EXR file (scanline or tiled, half or float; the largest
/// mip level), alpha dropped. The header's sizes are checked against
/// [`MAX_IMAGE_PIXELS`](crate::limits::MAX_IMAGE_PIXELS) and the available memory before any
/// pixel is allocated: a few hundred bytes can claim gigapixels.
pub fn read_exr(path: &Path) -> Result<Image> {
    check_exr_header(path)?;
    let read = exr::prelude::read_first_rgba_layer_from_file(
        path,
        |size, _| {
            (
                size.width(),
                vec![[0.0f32; 3]; size.width() * size.height()],
            )
        },
        |(width, pixels), p, (r, g, b, _a): (f32, f32, f32, f32)| {
            pixels[p.y() * *width + p.x()] = [r, g, b]
        },
    )
    .map_err(|e| Error::file(path, format!("cannot read EXR: {e}")))?;
    let layer = &read.layer_data;
    let (width, pixels) = layer.channel_data.pixels.clone();
    let display = read.attributes.display_window;
    let position = layer.attributes.layer_position;
    let x0 = position.x() - display.position.x();
    let y0 = position.y() - display.position.y();
    if x0 < 0 || y0 < 0 {
        return Err(Error::file(
            path,
            "data window starts outside the display window",
        ));
    }
    Ok(Image {
        width,
        height: layer.size.height(),
        pixels,
        x0: x0 as usize,
        y0: y0 as usize,
        frame_width: display.size.width(),
        frame_height: display.size.height(),
    })
}

/// A block (a tile or a group of scan lines) may claim this many bytes even where it is larger
/// than its image: 1024 x 1024 tiles of four f32 channels.
const SMALL_BLOCK_BYTES: usize = 16 << 20;

/// Refuses an EXR whose header claims more pixels (in any layer, or in its display window)
/// than we are willing to allocate, or blocks larger than their image.
///
/// The exr crate sizes the buffer of a block's bytes by the size the block claims, up to the
/// header's largest block (tile area or scan lines per block times bytes per pixel), before it
/// reads them: a tile of 64 x 4,194,304 pixels on a 3 x 3 image let a few hundred bytes ask
/// for 1.8 GB (found by `fuzz/fuzz_targets/exr.rs`). Edge tiles and blocks are cut to the data
/// window, so no real block holds more than its image, or a small block's worth.
fn check_exr_header(path: &Path) -> Result<()> {
    let meta = exr::meta::MetaData::read_from_file(path, false)
        .map_err(|e| Error::file(path, format!("cannot read EXR: {e}")))?;
    for header in &meta.headers {
        let display = header.shared_attributes.display_window.size;
        for (what, size) in [
            ("data window", header.layer_size),
            ("display window", display),
        ] {
            check_image_size(size.width() as u64, size.height() as u64)
                .map_err(|why| Error::file(path, format!("EXR {what}: {why}")))?;
        }
        let bytes_per_pixel = header.channels.bytes_per_pixel;
        let block = match header.blocks {
            exr::meta::BlockDescription::Tiles(tiles) => {
                tiles.tile_size.0.saturating_mul(tiles.tile_size.1)
            }
            exr::meta::BlockDescription::ScanLines => header
                .compression
                .scan_lines_per_block()
                .saturating_mul(header.layer_size.width()),
        }
        .saturating_mul(bytes_per_pixel);
        let image = header.layer_size.area().saturating_mul(bytes_per_pixel);
        if block > image.max(SMALL_BLOCK_BYTES) {
            return Err(Error::file(
                path,
                format!(
                    "EXR blocks of {} are larger than the image ({})",
                    crate::limits::format_bytes(block as f64),
                    crate::limits::format_bytes(image as f64)
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use exr::math::RoundingMode;
    use exr::prelude::f16;

    /// The channels `names` with one value per pixel from `value(channel, pixel)`, at full
    /// resolution only, or with mip levels below it filled with 7 (so that reading a lower
    /// level would show).
    fn channels(
        names: &[&str],
        size: Vec2<usize>,
        half: bool,
        mip: bool,
        value: impl Fn(usize, usize) -> f32,
    ) -> AnyChannels<Levels<FlatSamples>> {
        let samples = |values: Vec<f32>| {
            if half {
                FlatSamples::F16(values.into_iter().map(f16::from_f32).collect())
            } else {
                FlatSamples::F32(values)
            }
        };
        let list = names
            .iter()
            .enumerate()
            .map(|(c, name)| {
                let top: Vec<f32> = (0..size.area()).map(|i| value(c, i)).collect();
                let levels = if mip {
                    let level_data = exr::meta::mip_map_levels(RoundingMode::Down, size)
                        .map(|(i, s)| {
                            samples(if i == 0 {
                                top.clone()
                            } else {
                                vec![7.0; s.area()]
                            })
                        })
                        .collect();
                    Levels::Mip {
                        rounding_mode: RoundingMode::Down,
                        level_data,
                    }
                } else {
                    Levels::Singular(samples(top))
                };
                AnyChannel::new(*name, levels)
            })
            .collect();
        AnyChannels::sort(list)
    }

    #[test]
    fn reads_scanline_and_tiled_half_and_float_rgb_and_rgba_with_and_without_mips() {
        let dir = tempfile::tempdir().unwrap();
        let size = Vec2(16, 8);
        // Distinct per channel and pixel, and exact in half floats.
        let value = |c: usize, i: usize| (i * 4 + c) as f32 * 0.25;
        let mut cases = 0;
        for blocks in [Blocks::ScanLines, Blocks::Tiles(Vec2(8, 8))] {
            for half in [false, true] {
                for names in [&["R", "G", "B"][..], &["R", "G", "B", "A"][..]] {
                    // Mip levels need tiles.
                    for mip in [false, true]
                        .into_iter()
                        .filter(|m| !m || blocks != Blocks::ScanLines)
                    {
                        let encoding = Encoding {
                            compression: Compression::ZIP16,
                            blocks,
                            line_order: LineOrder::Increasing,
                        };
                        let layer = Layer::new(
                            size,
                            LayerAttributes::default(),
                            encoding,
                            channels(names, size, half, mip, value),
                        );
                        let path = dir.path().join(format!("case{cases}.exr"));
                        exr::image::Image::from_layer(layer)
                            .write()
                            .to_file(&path)
                            .unwrap();
                        let image = read_exr(&path).unwrap();
                        let what = format!("{blocks:?} half {half} {names:?} mip {mip}");
                        assert_eq!((image.width, image.height), (16, 8), "{what}");
                        for (i, p) in image.pixels.iter().enumerate() {
                            // R, G, B were made from channels 0, 1, 2 of `names`.
                            assert_eq!(*p, [0, 1, 2].map(|c| value(c, i)), "{what}, pixel {i}");
                        }
                        cases += 1;
                    }
                }
            }
        }
        assert_eq!(cases, 12);
    }

    #[test]
    fn a_tile_larger_than_its_image_is_read_and_a_huge_one_refused() {
        let dir = tempfile::tempdir().unwrap();
        let size = Vec2(3, 3);
        let encoding = Encoding {
            compression: Compression::Uncompressed,
            blocks: Blocks::Tiles(Vec2(64, 64)),
            line_order: LineOrder::Increasing,
        };
        let value = |c: usize, i: usize| (i * 3 + c) as f32;
        let layer = Layer::new(
            size,
            LayerAttributes::default(),
            encoding,
            channels(&["R", "G", "B"], size, false, false, value),
        );
        let path = dir.path().join("small.exr");
        exr::image::Image::from_layer(layer)
            .write()
            .to_file(&path)
            .unwrap();
        // A 64 x 64 tile on a 3 x 3 image is legal (edge tiles are cut to the image).
        let image = read_exr(&path).unwrap();
        assert_eq!(image.pixels[4], [12.0, 13.0, 14.0]);
        // The same file claiming tiles 4,194,304 pixels high: 3 GB blocks.
        let mut bytes = std::fs::read(&path).unwrap();
        let at = bytes
            .windows(9)
            .position(|w| w == b"tiledesc\0")
            .expect("a tile description");
        // The type name "tiledesc", the size (4 bytes), the x size (4 bytes), then the y size.
        let y = at + 9 + 4 + 4;
        assert_eq!(&bytes[y..y + 4], &64u32.to_le_bytes());
        bytes[y..y + 4].copy_from_slice(&4_194_304u32.to_le_bytes());
        let huge = dir.path().join("huge.exr");
        std::fs::write(&huge, &bytes).unwrap();
        let err = read_exr(&huge).unwrap_err().to_string();
        assert!(err.contains("larger than the image"), "{err}");
    }
}
