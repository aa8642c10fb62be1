//! The font every picture's text is drawn in, carried in the binary (plotters draws text only
//! with a font it is given, and a font read from a system path is a package a fresh machine
//! may not have): DejaVu Sans 2.37, `assets/fonts/DejaVuSans.ttf`, under the Bitstream Vera
//! licence in `assets/fonts/DejaVuSans-LICENSE.txt`.

use std::sync::OnceLock;

use plotters::style::FontStyle;

use crate::error::{Error, Result};

const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// The family name the font is registered under: what plotters' text styles name.
pub const FAMILY: &str = "sans-serif";

/// Registers the font with plotters, once per process; every drawing of text calls it first.
pub fn register() -> Result<()> {
    static REGISTERED: OnceLock<std::result::Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font(FAMILY, FontStyle::Normal, FONT)
                .map_err(|_| "the embedded font is not one plotters can read".to_string())
        })
        .clone()
        .map_err(Error::Internal)
}
