//! False-colour pictures of scalar images (cut sizes, relative errors): the viridis ramp,
//! with a colour bar, its numeric scale and a label drawn into the picture with plotters in the
//! embedded font ([`super::font`]), so the PNG can be read on its own.
//!
//! Layout: the image at its own pixel size at the top-left, the legend strip to its right
//! (label at the top, the vertical bar below it with the minimum at the bottom, tick marks left
//! of the bar and their labels right of it). The strip is at least `MIN_HEIGHT_UNITS` layout
//! units tall whatever the image's height, so the legend of a thumbnail stays readable; the
//! picture is extended below the image with background where the strip is the taller.

use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::font;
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
    // Before the layout, which measures text in the font.
    font::register()?;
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
    layout.draw_legend(&mut canvas)?;
    write_rgb8(path, out_width, out_height, &canvas.rgb)
}

const BACKGROUND: [u8; 3] = [255, 255, 255];
const TEXT: [u8; 3] = [0, 0, 0];
const NON_FINITE: [u8; 3] = [255, 0, 255];
/// The colour of marked pixels: pure red is not on the viridis ramp.
pub const MARKED: [u8; 3] = [255, 0, 0];

/// Viridis (van der Walt and Smith, matplotlib 2.0's default colour map; CC0), every 15th entry
/// of its 256-entry sRGB table, so that the 18 points sit at t = k/17. Linear interpolation
/// between them stays within about 1/255 of the full table (plotters' copy has 8 stops, up to
/// several 1/255 off it).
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

/// Height of a line of text in layout units (the pixel size of the font is this many units).
const TEXT_UNITS: usize = 7;
/// The strip's minimum height in layout units: room for the label and a bar long enough for
/// three tick labels with space between them.
const MIN_HEIGHT_UNITS: usize = 80;
/// Smallest vertical distance between tick centres in layout units: a line and two rows.
const TICK_GAP_UNITS: usize = TEXT_UNITS + 2;

/// The text style at `unit` pixels per layout unit.
fn text_style(unit: usize) -> TextStyle<'static> {
    (font::FAMILY, (TEXT_UNITS * unit) as f64)
        .into_font()
        .color(&BLACK)
}

/// Width of `text` in pixels as the font sets it at `unit` (0 for no text). A font that
/// cannot measure it (none here: the embedded font has every glyph the legend uses) is
/// counted at a wide glyph per character, so that the layout keeps room.
fn text_width(text: &str, unit: usize) -> usize {
    if text.is_empty() {
        return 0;
    }
    match text_style(unit).font.box_size(text) {
        Ok((w, _)) => w as usize,
        Err(_) => text.chars().count() * TEXT_UNITS * unit,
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
        let glyph_height = TEXT_UNITS * unit;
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

    fn draw_legend(&self, canvas: &mut Canvas) -> Result<()> {
        let u = self.unit;
        canvas.draw_text(self.label_x, self.label_y, &self.label);
        let last = (self.bar_bottom - self.bar_top - 1) as f64;
        for y in self.bar_top..self.bar_bottom {
            let t = (self.bar_bottom - 1 - y) as f64 / last;
            canvas.fill_rect(self.bar_x, y, self.bar_width, 1, to_rgb8(ramp(t)));
        }
        for tick in &self.ticks {
            canvas.fill_rect(self.mark_x, tick.y - u / 2, 2 * u, u, TEXT);
            canvas.draw_text_centred(self.tick_text_x, tick.y, &tick.text);
        }
        if let Some((y, text)) = &self.mark {
            canvas.fill_rect(self.bar_x, *y, self.bar_width, TEXT_UNITS * u, MARKED);
            canvas.draw_text(self.tick_text_x, *y, text);
        }
        canvas.set_texts(u)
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
    /// Text to set: left end and top (or, if centred, middle) in pixels.
    texts: Vec<(usize, usize, String, VPos)>,
}

impl Canvas {
    fn new(width: usize, height: usize) -> Canvas {
        Canvas {
            width,
            height,
            rgb: BACKGROUND.repeat(width * height),
            texts: Vec::new(),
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

    /// Queues `text` with its top-left corner at (x, y); [`Canvas::set_texts`] draws it.
    fn draw_text(&mut self, x: usize, y: usize, text: &str) {
        self.texts.push((x, y, text.to_string(), VPos::Top));
    }

    /// Queues `text` starting at x, centred on row y (a tick's label on its mark).
    fn draw_text_centred(&mut self, x: usize, y: usize, text: &str) {
        self.texts.push((x, y, text.to_string(), VPos::Center));
    }

    /// Sets the queued text at `unit` pixels per layout unit, with plotters onto the pixels.
    fn set_texts(&mut self, unit: usize) -> Result<()> {
        font::register()?;
        let style = text_style(unit);
        let (width, height) = (self.width as u32, self.height as u32);
        let area = BitMapBackend::with_buffer(&mut self.rgb, (width, height)).into_drawing_area();
        for (x, y, text, v) in &self.texts {
            let style = style.pos(Pos::new(HPos::Left, *v));
            area.draw_text(text, &style, (*x as i32, *y as i32))
                .map_err(|e| Error::Internal(format!("drawing the legend: {e}")))?;
        }
        area.present()
            .map_err(|e| Error::Internal(format!("drawing the legend: {e}")))
    }
}

#[cfg(test)]
mod tests;
