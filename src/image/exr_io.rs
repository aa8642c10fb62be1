//! OpenEXR through the exr crate.

use std::path::Path;

use exr::prelude::*;

use super::Image;
use crate::error::{Error, Result};

/// Writes `image` as 32-bit float RGB, its data window at (`x0`, `y0`) of a display window the
/// size of the full frame (so a crop sits where it belongs).
pub fn write_exr(path: &Path, image: &Image) -> Result<()> {
    let channels = SpecificChannels::rgb(|p: Vec2<usize>| {
        let [r, g, b] = image.pixels[p.y() * image.width + p.x()];
        (r, g, b)
    });
    let attributes = LayerAttributes {
        layer_position: Vec2(image.x0 as i32, image.y0 as i32),
        ..LayerAttributes::default()
    };
    let layer = Layer::new(
        (image.width, image.height),
        attributes,
        Encoding::FAST_LOSSLESS,
        channels,
    );
    let mut exr_image = exr::image::Image::from_layer(layer);
    exr_image.attributes.display_window =
        IntegerBounds::new(Vec2(0, 0), Vec2(image.frame_width, image.frame_height));
    exr_image
        .write()
        .to_file(path)
        .map_err(|e| Error::Internal(format!("{}: cannot write EXR: {e}", path.display())))
}

/// Reads the first RGB(A) layer of an EXR file (scanline or tiled, half or float; the largest
/// mip level), alpha dropped.
pub fn read_exr(path: &Path) -> Result<Image> {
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
