//! False-colour pictures of scalar images (cut sizes, relative errors): the viridis ramp, with a
//! colour bar, its numeric scale and a label drawn into the picture by a tiny bitmap font, so
//! the PNG can be read on its own.
//!
//! Layout: the image at its own pixel size at the top-left, the legend strip to its right
//! (label at the top, the vertical bar below it with the minimum at the bottom, tick marks left
//! of the bar and their labels right of it). The strip is at least `MIN_HEIGHT_UNITS` font
//! pixels tall whatever the image's height, so the legend of a thumbnail stays readable; the
//! picture is extended below the image with background where the strip is the taller.

use std::path::Path;

use super::png_out::write_rgb8;
use crate::error::{Error, Result};

/// How values map to the colour ramp.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scale {
    /// Linear from `min` (bottom of the ramp) to `max` (top).
    Linear {
        /// The value at the bottom of the ramp.
        min: f32,
        /// The value at the top of the ramp.
        max: f32,
    },
    /// Logarithmic (base 10) from `min` > 0 to `max`.
    Log {
        /// The value at the bottom of the ramp; positive.
        min: f32,
        /// The value at the top of the ramp.
        max: f32,
    },
}

impl Scale {
    fn bounds(self) -> (f32, f32) {
        match self {
            Scale::Linear { min, max } | Scale::Log { min, max } => (min, max),
        }
    }

    fn validate(self) -> Result<()> {
        let (min, max) = self.bounds();
        if !min.is_finite() || !max.is_finite() {
            return Err(Error::Usage(format!(
                "colour scale bounds must be finite (min {min}, max {max})"
            )));
        }
        if min >= max {
            return Err(Error::Usage(format!(
                "colour scale minimum {min} must be less than its maximum {max}"
            )));
        }
        if matches!(self, Scale::Log { .. }) && min <= 0.0 {
            return Err(Error::Usage(format!(
                "logarithmic colour scale minimum {min} must be positive"
            )));
        }
        Ok(())
    }

    /// Where `v` (finite) sits on the ramp, 0 at the bottom and 1 at the top. In f64 so that
    /// `max - min` of extreme f32 bounds cannot overflow.
    fn position(self, v: f64) -> f64 {
        let t = match self {
            Scale::Linear { min, max } => (v - f64::from(min)) / (f64::from(max) - f64::from(min)),
            Scale::Log { min, max } => {
                if v <= 0.0 {
                    0.0
                } else {
                    let low = f64::from(min).log10();
                    (v.log10() - low) / (f64::from(max).log10() - low)
                }
            }
        };
        t.clamp(0.0, 1.0)
    }

    fn colour(self, v: f32) -> [u8; 3] {
        if v.is_finite() {
            to_rgb8(ramp(self.position(f64::from(v))))
        } else {
            NON_FINITE
        }
    }
}

/// Writes `values` (row-major, `width` x `height`, first row at the top) as an 8-bit sRGB PNG
/// in false colour, with a colour bar and its numeric scale drawn into the picture, and `label`
/// (for example "cut size" or "relative error") written next to the bar.
///
/// Values outside the scale clamp to the ends of the ramp (on a log scale, values <= 0 to the
/// bottom); NaN and infinite values are drawn magenta. A bad scale or a `values` length that
/// does not match `width` x `height` is an [`Error::Usage`].
pub fn write_false_color(
    path: &Path,
    width: usize,
    height: usize,
    values: &[f32],
    scale: Scale,
    label: &str,
) -> Result<()> {
    write_false_color_marked(path, width, height, values, None, scale, label)
}

/// Pixels drawn in [`MARKED`] red instead of their value's colour, with a red swatch and
/// `label` at the foot of the legend (for example the pixels whose cut stopped at `max_cut`).
#[derive(Clone, Copy, Debug)]
pub struct Marks<'a> {
    /// One flag per pixel, row-major like the values.
    pub pixels: &'a [bool],
    /// What a red pixel means.
    pub label: &'a str,
}

/// [`write_false_color`] with some pixels marked (see [`Marks`]); a `marks.pixels` length
/// other than `width` x `height` is an [`Error::Usage`].
pub fn write_false_color_marked(
    path: &Path,
    width: usize,
    height: usize,
    values: &[f32],
    marks: Option<Marks>,
    scale: Scale,
    label: &str,
) -> Result<()> {
    if width == 0 || height == 0 {
        return Err(Error::Usage(format!(
            "false-colour image must not be empty (got {width}x{height})"
        )));
    }
    if width.checked_mul(height) != Some(values.len()) {
        return Err(Error::Usage(format!(
            "false-colour image of {width}x{height} pixels given {} values",
            values.len()
        )));
    }
    if let Some(m) = marks
        && m.pixels.len() != values.len()
    {
        return Err(Error::Usage(format!(
            "false-colour image of {width}x{height} pixels given {} marks",
            m.pixels.len()
        )));
    }
    scale.validate()?;
    let layout = Layout::new(width, height, scale, label, marks.map(|m| m.label));
    // Checked before allocating: the canvas of a too-wide picture could overflow usize.
    let too_large = || {
        Error::Usage(format!(
            "false-colour picture of {}x{} pixels is too large for a PNG",
            layout.width, layout.height
        ))
    };
    let out_width = u32::try_from(layout.width).map_err(|_| too_large())?;
    let out_height = u32::try_from(layout.height).map_err(|_| too_large())?;

    let mut canvas = Canvas::new(layout.width, layout.height);
    for (i, &v) in values.iter().enumerate() {
        let marked = marks.is_some_and(|m| m.pixels[i]);
        let colour = if marked { MARKED } else { scale.colour(v) };
        canvas.fill_rect(i % width, i / width, 1, 1, colour);
    }
    layout.draw_legend(&mut canvas);
    write_rgb8(path, out_width, out_height, &canvas.rgb)
}

const BACKGROUND: [u8; 3] = [255, 255, 255];
const TEXT: [u8; 3] = [0, 0, 0];
const NON_FINITE: [u8; 3] = [255, 0, 255];
/// The colour of marked pixels: pure red is not on the viridis ramp.
pub const MARKED: [u8; 3] = [255, 0, 0];

/// Viridis (van der Walt and Smith, matplotlib 2.0's default colour map; CC0), every 15th entry
/// of its 256-entry sRGB table, so that the 18 points sit at t = k/17. Linear interpolation
/// between them stays within about 1/255 of the full table.
const VIRIDIS: [[f32; 3]; 18] = [
    [0.267004, 0.004874, 0.329415],
    [0.281924, 0.089666, 0.412415],
    [0.280255, 0.165693, 0.476498],
    [0.263663, 0.237631, 0.518762],
    [0.237441, 0.305202, 0.541921],
    [0.208623, 0.367752, 0.552675],
    [0.182256, 0.426184, 0.557120],
    [0.159194, 0.482237, 0.558073],
    [0.137770, 0.537492, 0.554906],
    [0.121148, 0.592739, 0.544641],
    [0.128087, 0.647749, 0.523491],
    [0.180653, 0.701402, 0.488189],
    [0.274149, 0.751988, 0.436601],
    [0.395174, 0.797475, 0.367757],
    [0.535621, 0.835785, 0.281908],
    [0.688944, 0.865448, 0.182725],
    [0.845561, 0.887322, 0.099702],
    [0.993248, 0.906157, 0.143936],
];

/// The sRGB colour at `t` in [0, 1] along the ramp.
fn ramp(t: f64) -> [f32; 3] {
    let x = t.clamp(0.0, 1.0) * (VIRIDIS.len() - 1) as f64;
    let i = (x as usize).min(VIRIDIS.len() - 2);
    let f = (x - i as f64) as f32;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    [0, 1, 2].map(|c| a[c] + (b[c] - a[c]) * f)
}

fn to_rgb8(c: [f32; 3]) -> [u8; 3] {
    c.map(|x| (x * 255.0).round() as u8)
}

/// Glyph cell of the font, in font pixels; characters advance by one more column.
const GLYPH_WIDTH: usize = 5;
const GLYPH_HEIGHT: usize = 7;
/// The strip's minimum height in font pixels: room for the label and a bar long enough for
/// three tick labels with space between them.
const MIN_HEIGHT_UNITS: usize = 80;
/// Smallest vertical distance between tick centres in font pixels: a glyph and two rows.
const TICK_GAP_UNITS: usize = GLYPH_HEIGHT + 2;

/// The 5x7 glyph of `c`, one byte a row from the top, bit 4 the leftmost column. Lowercase
/// letters share the uppercase design; characters without a glyph are drawn as '?' rather than
/// dropped, so that a label is never silently shortened.
fn glyph(c: char) -> [u8; GLYPH_HEIGHT] {
    match c.to_ascii_uppercase() {
        ' ' => [0; GLYPH_HEIGHT],
        '0' => [
            0b01110, 0b10001, 0b10011, 0b10101, 0b11001, 0b10001, 0b01110,
        ],
        '1' => [
            0b00100, 0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110,
        ],
        '2' => [
            0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b01000, 0b11111,
        ],
        '3' => [
            0b11111, 0b00010, 0b00100, 0b00010, 0b00001, 0b10001, 0b01110,
        ],
        '4' => [
            0b00010, 0b00110, 0b01010, 0b10010, 0b11111, 0b00010, 0b00010,
        ],
        '5' => [
            0b11111, 0b10000, 0b11110, 0b00001, 0b00001, 0b10001, 0b01110,
        ],
        '6' => [
            0b00110, 0b01000, 0b10000, 0b11110, 0b10001, 0b10001, 0b01110,
        ],
        '7' => [
            0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b01000, 0b01000,
        ],
        '8' => [
            0b01110, 0b10001, 0b10001, 0b01110, 0b10001, 0b10001, 0b01110,
        ],
        '9' => [
            0b01110, 0b10001, 0b10001, 0b01111, 0b00001, 0b00010, 0b01100,
        ],
        '.' => [
            0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b01100, 0b01100,
        ],
        '-' => [
            0b00000, 0b00000, 0b00000, 0b01110, 0b00000, 0b00000, 0b00000,
        ],
        '+' => [
            0b00000, 0b00100, 0b00100, 0b11111, 0b00100, 0b00100, 0b00000,
        ],
        '%' => [
            0b11000, 0b11001, 0b00010, 0b00100, 0b01000, 0b10011, 0b00011,
        ],
        'A' => [
            0b01110, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001,
        ],
        'B' => [
            0b11110, 0b10001, 0b10001, 0b11110, 0b10001, 0b10001, 0b11110,
        ],
        'C' => [
            0b01110, 0b10001, 0b10000, 0b10000, 0b10000, 0b10001, 0b01110,
        ],
        'D' => [
            0b11100, 0b10010, 0b10001, 0b10001, 0b10001, 0b10010, 0b11100,
        ],
        'E' => [
            0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b11111,
        ],
        'F' => [
            0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b10000,
        ],
        'G' => [
            0b01110, 0b10001, 0b10000, 0b10111, 0b10001, 0b10001, 0b01111,
        ],
        'H' => [
            0b10001, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001,
        ],
        'I' => [
            0b01110, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110,
        ],
        'J' => [
            0b00111, 0b00010, 0b00010, 0b00010, 0b00010, 0b10010, 0b01100,
        ],
        'K' => [
            0b10001, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010, 0b10001,
        ],
        'L' => [
            0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b11111,
        ],
        'M' => [
            0b10001, 0b11011, 0b10101, 0b10101, 0b10001, 0b10001, 0b10001,
        ],
        'N' => [
            0b10001, 0b10001, 0b11001, 0b10101, 0b10011, 0b10001, 0b10001,
        ],
        'O' => [
            0b01110, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110,
        ],
        'P' => [
            0b11110, 0b10001, 0b10001, 0b11110, 0b10000, 0b10000, 0b10000,
        ],
        'Q' => [
            0b01110, 0b10001, 0b10001, 0b10001, 0b10101, 0b10010, 0b01101,
        ],
        'R' => [
            0b11110, 0b10001, 0b10001, 0b11110, 0b10100, 0b10010, 0b10001,
        ],
        'S' => [
            0b01111, 0b10000, 0b10000, 0b01110, 0b00001, 0b00001, 0b11110,
        ],
        'T' => [
            0b11111, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100,
        ],
        'U' => [
            0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110,
        ],
        'V' => [
            0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100,
        ],
        'W' => [
            0b10001, 0b10001, 0b10001, 0b10101, 0b10101, 0b10101, 0b01010,
        ],
        'X' => [
            0b10001, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001, 0b10001,
        ],
        'Y' => [
            0b10001, 0b10001, 0b10001, 0b01010, 0b00100, 0b00100, 0b00100,
        ],
        'Z' => [
            0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b11111,
        ],
        _ => [
            0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b00000, 0b00100,
        ],
    }
}

fn text_width(text: &str, unit: usize) -> usize {
    let n = text.chars().count();
    if n == 0 {
        0
    } else {
        (n * (GLYPH_WIDTH + 1) - 1) * unit
    }
}

/// Compact text for a value: `digits` significant digits at most, in decimal or exponent form
/// (`1e3`, `2.5e-4`), whichever is shorter, decimal on a tie.
fn format_value(v: f64, digits: usize) -> String {
    if v == 0.0 {
        return "0".to_string();
    }
    let exponent_form = {
        let s = format!("{v:.*e}", digits - 1);
        match s.split_once('e') {
            Some((mantissa, exponent)) => format!("{}e{exponent}", trim_fraction(mantissa)),
            None => s,
        }
    };
    let decimals = (digits as i64 - 1 - v.abs().log10().floor() as i64).max(0) as usize;
    let decimal_form = trim_fraction(&format!("{v:.decimals$}")).to_string();
    if exponent_form.len() < decimal_form.len() {
        exponent_form
    } else {
        decimal_form
    }
}

fn trim_fraction(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

/// The one of 1, 2, 5 and 10 times a power of ten nearest to `x` (> 0) in ratio: within a
/// factor of 1.6 of it.
fn nice_step(x: f64) -> f64 {
    let power = 10f64.powf(x.log10().floor());
    let off = |step: f64| (step / x).ln().abs();
    [2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * power)
        .fold(
            power,
            |best, step| if off(step) < off(best) { step } else { best },
        )
}

struct Tick {
    /// Row of the bar the tick points at.
    y: usize,
    text: String,
}

/// Where everything of the picture goes, in output pixels.
struct Layout {
    width: usize,
    height: usize,
    /// Size of a font pixel.
    unit: usize,
    label: String,
    label_x: usize,
    label_y: usize,
    /// Left of the tick marks, which are left of the bar.
    mark_x: usize,
    bar_x: usize,
    bar_width: usize,
    bar_top: usize,
    /// One past the bar's last row.
    bar_bottom: usize,
    /// From the minimum (bottom) to the maximum (top).
    ticks: Vec<Tick>,
    tick_text_x: usize,
    /// The marks' swatch (top row) and label, under the bar.
    mark: Option<(usize, String)>,
}

impl Layout {
    fn new(
        image_width: usize,
        image_height: usize,
        scale: Scale,
        label: &str,
        mark: Option<&str>,
    ) -> Layout {
        // Text about 1/37 of the image's height on large images, never below 14 px.
        let unit = (image_height / 256).max(2);
        let pad = 4 * unit;
        let glyph_height = GLYPH_HEIGHT * unit;
        let height = image_height.max(MIN_HEIGHT_UNITS * unit);
        // Half a glyph of margin at both ends of the bar: the end labels are centred on them.
        let bar_top = pad + glyph_height + pad + glyph_height / 2;
        // The marks' key, a swatch and its label, takes a row of text under the bar.
        let key_height = if mark.is_some() {
            glyph_height + pad
        } else {
            0
        };
        let bar_bottom = height - pad - glyph_height / 2 - key_height;
        // Marks left of the bar, text right of it: a mark next to the text would read as a
        // minus sign.
        let mark_x = image_width + pad;
        let bar_x = mark_x + 2 * unit;
        let bar_width = 6 * unit;
        let tick_text_x = bar_x + bar_width + 2 * unit;
        let ticks = ticks(scale, bar_top, bar_bottom, TICK_GAP_UNITS * unit);
        let tick_text_width = ticks
            .iter()
            .map(|t| text_width(&t.text, unit))
            .max()
            .unwrap_or(0);
        let key_width = mark.map_or(0, |m| tick_text_x - mark_x + text_width(m, unit));
        let content = text_width(label, unit)
            .max(tick_text_x - mark_x + tick_text_width)
            .max(key_width);
        Layout {
            width: mark_x + content + pad,
            height,
            unit,
            label: label.to_string(),
            label_x: mark_x,
            label_y: pad,
            mark_x,
            bar_x,
            bar_width,
            bar_top,
            bar_bottom,
            ticks,
            tick_text_x,
            mark: mark.map(|m| (height - pad - glyph_height, m.to_string())),
        }
    }

    fn draw_legend(&self, canvas: &mut Canvas) {
        let u = self.unit;
        canvas.draw_text(self.label_x, self.label_y, &self.label, u);
        let last = (self.bar_bottom - self.bar_top - 1) as f64;
        for y in self.bar_top..self.bar_bottom {
            let t = (self.bar_bottom - 1 - y) as f64 / last;
            canvas.fill_rect(self.bar_x, y, self.bar_width, 1, to_rgb8(ramp(t)));
        }
        for tick in &self.ticks {
            canvas.fill_rect(self.mark_x, tick.y - u / 2, 2 * u, u, TEXT);
            let text_y = tick.y - GLYPH_HEIGHT * u / 2;
            canvas.draw_text(self.tick_text_x, text_y, &tick.text, u);
        }
        if let Some((y, text)) = &self.mark {
            canvas.fill_rect(self.bar_x, *y, self.bar_width, GLYPH_HEIGHT * u, MARKED);
            canvas.draw_text(self.tick_text_x, *y, text, u);
        }
    }
}

/// The ticks of the bar rows `top..bottom`: the minimum, the maximum, and between them round
/// values (decades on a log scale) at least `gap` rows from each other and from the ends; the
/// midpoint where no round value fits.
fn ticks(scale: Scale, top: usize, bottom: usize, gap: usize) -> Vec<Tick> {
    let (min, max) = scale.bounds();
    let (min, max) = (f64::from(min), f64::from(max));
    let row =
        |v: f64| bottom - 1 - (scale.position(v) * (bottom - top - 1) as f64).round() as usize;
    let candidates: Vec<f64> = match scale {
        Scale::Linear { .. } => {
            // About a fifth of the range, so that two to seven steps fall inside.
            let step = nice_step((max - min) / 5.0);
            let first = (min / step).floor() as i64 + 1;
            let last = (max / step).ceil() as i64 - 1;
            (first..=last).map(|k| k as f64 * step).collect()
        }
        Scale::Log { .. } => {
            let first = min.log10().floor() as i32 + 1;
            let last = max.log10().ceil() as i32 - 1;
            (first..=last).map(|k| 10f64.powi(k)).collect()
        }
    };
    let (min_row, max_row) = (row(min), row(max));
    let mut inner: Vec<f64> = Vec::new();
    let mut previous_row = min_row;
    for v in candidates.into_iter().filter(|&v| v > min && v < max) {
        let y = row(v);
        if previous_row - y >= gap && y - max_row >= gap {
            inner.push(v);
            previous_row = y;
        }
    }
    if inner.is_empty() {
        inner.push(match scale {
            Scale::Linear { .. } => 0.5 * (min + max),
            Scale::Log { .. } => (min * max).sqrt(),
        });
    }
    let values: Vec<f64> = std::iter::once(min)
        .chain(inner)
        .chain(std::iter::once(max))
        .collect();
    // Three digits unless a narrow range needs more to tell its ticks apart; nine, enough for
    // any two f32 bounds, as the last resort.
    let texts_with =
        |digits| -> Vec<String> { values.iter().map(|&v| format_value(v, digits)).collect() };
    let texts = (3..9)
        .map(texts_with)
        .find(|texts| texts.windows(2).all(|pair| pair[0] != pair[1]))
        .unwrap_or_else(|| texts_with(9));
    values
        .iter()
        .zip(texts)
        .map(|(&v, text)| Tick { y: row(v), text })
        .collect()
}

struct Canvas {
    width: usize,
    height: usize,
    rgb: Vec<u8>,
}

impl Canvas {
    fn new(width: usize, height: usize) -> Canvas {
        Canvas {
            width,
            height,
            rgb: BACKGROUND.repeat(width * height),
        }
    }

    /// Clipped to the canvas, so that no layout slip can index out of bounds.
    fn fill_rect(&mut self, x: usize, y: usize, w: usize, h: usize, colour: [u8; 3]) {
        for row in y..(y + h).min(self.height) {
            for column in x..(x + w).min(self.width) {
                let i = 3 * (row * self.width + column);
                self.rgb[i..i + 3].copy_from_slice(&colour);
            }
        }
    }

    fn draw_text(&mut self, x: usize, y: usize, text: &str, unit: usize) {
        for (i, c) in text.chars().enumerate() {
            let left = x + i * (GLYPH_WIDTH + 1) * unit;
            for (r, bits) in glyph(c).into_iter().enumerate() {
                for column in 0..GLYPH_WIDTH {
                    if bits & (1 << (GLYPH_WIDTH - 1 - column)) != 0 {
                        let (gx, gy) = (left + column * unit, y + r * unit);
                        self.fill_rect(gx, gy, unit, unit, TEXT);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BOTTOM: [u8; 3] = [68, 1, 84];
    const TOP: [u8; 3] = [253, 231, 37];

    struct Decoded {
        width: usize,
        height: usize,
        rgb: Vec<u8>,
    }

    impl Decoded {
        fn read(path: &Path) -> Decoded {
            let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
            let mut reader = png::Decoder::new(file).read_info().unwrap();
            let mut rgb = vec![0; reader.output_buffer_size().unwrap()];
            let info = reader.next_frame(&mut rgb).unwrap();
            assert_eq!(info.color_type, png::ColorType::Rgb);
            assert_eq!(info.bit_depth, png::BitDepth::Eight);
            rgb.truncate(info.buffer_size());
            Decoded {
                width: info.width as usize,
                height: info.height as usize,
                rgb,
            }
        }

        fn at(&self, x: usize, y: usize) -> [u8; 3] {
            let i = 3 * (y * self.width + x);
            [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
        }

        fn text_pixels(&self, x0: usize, y0: usize, x1: usize, y1: usize) -> usize {
            (y0..y1)
                .flat_map(|y| (x0..x1).map(move |x| (x, y)))
                .filter(|&(x, y)| self.at(x, y) == TEXT)
                .count()
        }
    }

    fn ramp_of(values: &[f32], scale: Scale) -> Vec<[u8; 3]> {
        values.iter().map(|&v| scale.colour(v)).collect()
    }

    #[test]
    fn ramp_ends_are_the_viridis_ends_and_values_clamp() {
        let linear = Scale::Linear {
            min: -2.0,
            max: 6.0,
        };
        assert_eq!(
            ramp_of(&[-2.0, -1e30, 6.0, 1e30], linear),
            [BOTTOM, BOTTOM, TOP, TOP]
        );
        // Entries of the full 256-entry table that are not control points.
        for (index, table) in [
            (64, [0.229739, 0.322361, 0.545706]),
            (127, [0.128729, 0.563265, 0.551229]),
            (200, [0.440137, 0.811138, 0.340967]),
        ] {
            let got = ramp(f64::from(index) / 255.0);
            for c in 0..3 {
                assert!(
                    (got[c] - table[c]).abs() < 1.0 / 255.0,
                    "entry {index}: {got:?}"
                );
            }
        }
        let log = Scale::Log {
            min: 0.01,
            max: 100.0,
        };
        assert_eq!(
            ramp_of(&[0.01, 1e-9, 0.0, -5.0, 100.0, 1e9], log),
            [BOTTOM, BOTTOM, BOTTOM, BOTTOM, TOP, TOP]
        );
        // The middle of the log scale is the middle of the ramp.
        assert_eq!(log.colour(1.0), linear.colour(2.0));
        assert_eq!(linear.colour(2.0), to_rgb8(ramp(0.5)));
    }

    #[test]
    fn ramp_luminance_increases() {
        let decode = |c: f32| {
            let c = f64::from(c);
            if c <= 0.04045 {
                c / 12.92
            } else {
                ((c + 0.055) / 1.055).powf(2.4)
            }
        };
        let luminance = |t: f64| {
            let [r, g, b] = ramp(t).map(decode);
            0.2126 * r + 0.7152 * g + 0.0722 * b
        };
        let samples: Vec<f64> = (0..=1000)
            .map(|i| luminance(f64::from(i) / 1000.0))
            .collect();
        for (i, pair) in samples.windows(2).enumerate() {
            assert!(
                pair[1] > pair[0],
                "luminance falls after t = {}",
                i as f64 / 1000.0
            );
        }
        assert!(samples[1000] > 10.0 * samples[0]);
    }

    #[test]
    fn marked_pixels_are_red_with_a_red_key_under_the_bar() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.png");
        let (w, h) = (32, 24);
        let marked: Vec<bool> = (0..w * h).map(|i| i % 7 == 0).collect();
        let scale = Scale::Log { min: 1.0, max: 1e3 };
        let marks = Marks {
            pixels: &marked,
            label: "at max cut",
        };
        write_false_color_marked(&path, w, h, &[5.0; 32 * 24], Some(marks), scale, "cut").unwrap();
        let png = Decoded::read(&path);
        let layout = Layout::new(w, h, scale, "cut", Some("at max cut"));
        assert_eq!((png.width, png.height), (layout.width, layout.height));
        for (i, &m) in marked.iter().enumerate() {
            let c = png.at(i % w, i / w);
            assert_eq!(c == MARKED, m, "pixel {i}: {c:?}");
        }
        let (y, _) = layout.mark.clone().unwrap();
        assert!(y >= layout.bar_bottom, "the key is under the bar");
        assert_eq!(png.at(layout.bar_x, y), MARKED);
        let right = layout.tick_text_x + text_width("at max cut", layout.unit);
        assert!(right <= png.width);
        let bottom = y + GLYPH_HEIGHT * layout.unit;
        assert!(png.text_pixels(layout.tick_text_x, y, right, bottom) > 40);
        // A mark per pixel or none.
        let short = Marks {
            pixels: &marked[1..],
            label: "x",
        };
        assert!(
            write_false_color_marked(&path, w, h, &[5.0; 32 * 24], Some(short), scale, "c")
                .is_err()
        );
    }

    #[test]
    fn picture_is_larger_and_keeps_the_image_pixels() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.png");
        let (w, h) = (32, 24);
        let values: Vec<f32> = (0..w * h).map(|i| (i as f32 * 0.37).sin() * 1.2).collect();
        let scale = Scale::Linear {
            min: -1.0,
            max: 1.0,
        };
        write_false_color(&path, w, h, &values, scale, "relative error").unwrap();
        let png = Decoded::read(&path);
        assert!(
            png.width > w && png.height >= h,
            "{}x{}",
            png.width,
            png.height
        );
        assert!(png.height >= 60 && png.width - w >= 60);
        for y in 0..h {
            for x in 0..w {
                assert_eq!(
                    png.at(x, y),
                    scale.colour(values[y * w + x]),
                    "pixel {x},{y}"
                );
            }
        }
        // Below the image where the strip is taller.
        assert_eq!(png.at(0, png.height - 1), BACKGROUND);
    }

    #[test]
    fn non_finite_pixels_are_magenta() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.png");
        let values = [
            f32::NAN,
            1.0,
            f32::INFINITY,
            f32::NEG_INFINITY,
            -f32::NAN,
            0.0,
        ];
        let scale = Scale::Log {
            min: 1e-3,
            max: 1e3,
        };
        write_false_color(&path, 3, 2, &values, scale, "cut size").unwrap();
        let png = Decoded::read(&path);
        let row = |y| [png.at(0, y), png.at(1, y), png.at(2, y)];
        assert_eq!(row(0), [NON_FINITE, scale.colour(1.0), NON_FINITE]);
        assert_eq!(row(1), [NON_FINITE, NON_FINITE, BOTTOM]);
    }

    #[test]
    fn legend_has_bar_ticks_and_label() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.png");
        let (w, h) = (32, 24);
        let scale = Scale::Log { min: 1.0, max: 1e4 };
        write_false_color(&path, w, h, &[5.0; 32 * 24], scale, "cut size").unwrap();
        let png = Decoded::read(&path);
        let layout = Layout::new(w, h, scale, "cut size", None);
        assert_eq!((png.width, png.height), (layout.width, layout.height));
        let u = layout.unit;

        assert_eq!(png.at(layout.bar_x, layout.bar_bottom - 1), BOTTOM);
        assert_eq!(
            png.at(layout.bar_x + layout.bar_width - 1, layout.bar_top),
            TOP
        );
        assert!(layout.bar_bottom - layout.bar_top >= 60);

        let label_right = layout.label_x + text_width("cut size", u);
        let label_bottom = layout.label_y + GLYPH_HEIGHT * u;
        assert!(png.text_pixels(layout.label_x, layout.label_y, label_right, label_bottom) > 40);
        // Nothing but background between the label and the bar.
        assert_eq!(
            png.text_pixels(w, label_bottom, png.width, label_bottom + u),
            0
        );

        let texts: Vec<&str> = layout.ticks.iter().map(|t| t.text.as_str()).collect();
        assert_eq!(texts, ["1", "10", "100", "1e3", "1e4"]);
        for tick in &layout.ticks {
            let top = tick.y - GLYPH_HEIGHT * u / 2;
            let right = layout.tick_text_x + text_width(&tick.text, u);
            let found = png.text_pixels(layout.tick_text_x, top, right, top + GLYPH_HEIGHT * u);
            assert!(
                found >= 8 * u * u,
                "tick {}: {found} text pixels",
                tick.text
            );
            assert!(right <= png.width);
        }
        // The tick marks touch the bar on its left; a background column separates it from the
        // tick labels.
        for y in [layout.bar_top, layout.bar_bottom - 1] {
            assert_eq!(png.at(layout.bar_x - 1, y), TEXT);
            assert_eq!(png.at(layout.mark_x, y), TEXT);
            assert_eq!(png.at(layout.bar_x + layout.bar_width, y), BACKGROUND);
        }
    }

    #[test]
    fn ticks_include_the_ends_and_fit_between_them() {
        let texts = |scale| -> Vec<String> {
            ticks(scale, 40, 146, 18)
                .into_iter()
                .map(|t| t.text)
                .collect()
        };
        assert_eq!(
            texts(Scale::Linear { min: 0.0, max: 1.0 }),
            ["0", "0.2", "0.4", "0.6", "0.8", "1"]
        );
        assert_eq!(
            texts(Scale::Linear {
                min: 0.39,
                max: 1.18
            }),
            ["0.39", "0.6", "0.8", "1", "1.18"]
        );
        assert_eq!(texts(Scale::Log { min: 2.0, max: 5.0 }), ["2", "3.16", "5"]);
        // Eight decades in 106 rows: every other one fits.
        assert_eq!(
            texts(Scale::Log {
                min: 1e-4,
                max: 1e4
            }),
            ["1e-4", "0.01", "1", "100", "1e4"]
        );
        // A narrow range gets the digits that tell its ticks apart.
        assert_eq!(
            texts(Scale::Linear {
                min: 0.3999,
                max: 0.4001
            }),
            ["0.3999", "0.39995", "0.4", "0.40005", "0.4001"]
        );
        for scale in [
            Scale::Linear {
                min: -3.7,
                max: 41.0,
            },
            Scale::Linear {
                min: 1e6,
                max: 1e6 + 0.5,
            },
            Scale::Log {
                min: 0.9,
                max: 11.0,
            },
            Scale::Log {
                min: 1e-30,
                max: 3e38,
            },
        ] {
            let ticks = ticks(scale, 40, 146, 18);
            assert!(ticks.len() >= 3, "{scale:?}");
            assert_eq!((ticks[0].y, ticks[ticks.len() - 1].y), (145, 40));
            for pair in ticks.windows(2) {
                assert!(
                    pair[0].y >= pair[1].y + 18,
                    "{scale:?}: {} {}",
                    pair[0].text,
                    pair[1].text
                );
                assert_ne!(pair[0].text, pair[1].text, "{scale:?}");
            }
        }
    }

    #[test]
    fn numbers_are_compact() {
        let cases = [
            (0.0, "0"),
            (1.0, "1"),
            (10.0, "10"),
            (100.0, "100"),
            (1000.0, "1e3"),
            (1234.0, "1234"),
            (12_345_678.0, "1.23e7"),
            (0.02, "0.02"),
            (0.001, "1e-3"),
            (0.000_25, "2.5e-4"),
            (-0.5, "-0.5"),
            (0.1 + 0.2, "0.3"),
            (9.999, "10"),
            (f64::from(0.1f32), "0.1"),
        ];
        for (v, text) in cases {
            assert_eq!(format_value(v, 3), text, "{v}");
        }
    }

    #[test]
    fn font_covers_the_required_characters() {
        let fallback = glyph('\u{1F600}');
        assert_eq!(glyph(' '), [0; GLYPH_HEIGHT]);
        for c in "0123456789.-+e%abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ".chars() {
            let g = glyph(c);
            assert_ne!(g, fallback, "{c}");
            assert_ne!(g, [0; GLYPH_HEIGHT], "{c}");
            assert!(g.iter().all(|&row| row < 1 << GLYPH_WIDTH), "{c}");
        }
        let digits: Vec<_> = "0123456789".chars().map(glyph).collect();
        for (i, a) in digits.iter().enumerate() {
            assert!(digits[i + 1..].iter().all(|b| b != a), "digit {i} repeats");
        }
    }

    #[test]
    fn bad_input_is_a_usage_error() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.png");
        let good = Scale::Linear { min: 0.0, max: 1.0 };
        let cases: [(usize, usize, usize, Scale); 10] = [
            (2, 2, 4, Scale::Linear { min: 1.0, max: 1.0 }),
            (2, 2, 4, Scale::Linear { min: 2.0, max: 1.0 }),
            (
                2,
                2,
                4,
                Scale::Linear {
                    min: f32::NAN,
                    max: 1.0,
                },
            ),
            (
                2,
                2,
                4,
                Scale::Linear {
                    min: 0.0,
                    max: f32::INFINITY,
                },
            ),
            (2, 2, 4, Scale::Log { min: 0.0, max: 1.0 }),
            (
                2,
                2,
                4,
                Scale::Log {
                    min: -1.0,
                    max: 1.0,
                },
            ),
            (2, 2, 3, good),
            (2, 2, 5, good),
            (0, 2, 0, good),
            (2, 0, 0, good),
        ];
        for (w, h, n, scale) in cases {
            let result = write_false_color(&path, w, h, &vec![0.5; n], scale, "x");
            assert!(
                matches!(result, Err(Error::Usage(_))),
                "{w}x{h}, {n} values, {scale:?}"
            );
            assert!(!path.exists());
        }
        let unwritable = dir.path().join("missing").join("f.png");
        let result = write_false_color(&unwritable, 1, 1, &[0.5], good, "x");
        assert!(matches!(result, Err(Error::Internal(_))));
    }
}
