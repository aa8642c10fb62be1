//! The false-colour pictures' tests: the ramp, the legend's layout and text, bad input.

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
            // Anti-aliased text: the pixels mostly ink.
            .filter(|&(x, y)| self.at(x, y).iter().all(|&c| c < 128))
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
    let bottom = y + TEXT_UNITS * layout.unit;
    assert!(png.text_pixels(layout.tick_text_x, y, right, bottom) > 40);
    // A mark per pixel or none.
    let short = Marks {
        pixels: &marked[1..],
        label: "x",
    };
    assert!(
        write_false_color_marked(&path, w, h, &[5.0; 32 * 24], Some(short), scale, "c").is_err()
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
    let label_bottom = layout.label_y + TEXT_UNITS * u;
    assert!(png.text_pixels(layout.label_x, layout.label_y, label_right, label_bottom) > 40);
    // Nothing but background between the label and the bar.
    assert_eq!(
        png.text_pixels(w, label_bottom, png.width, label_bottom + u),
        0
    );

    let texts: Vec<&str> = layout.ticks.iter().map(|t| t.text.as_str()).collect();
    assert_eq!(texts, ["1", "10", "100", "1e3", "1e4"]);
    for tick in &layout.ticks {
        let top = tick.y - TEXT_UNITS * u / 2;
        let right = layout.tick_text_x + text_width(&tick.text, u);
        let found = png.text_pixels(layout.tick_text_x, top, right, top + TEXT_UNITS * u);
        // Ink in the label's box: at least one stroke as tall as half the line ("1").
        assert!(
            found >= TEXT_UNITS * u / 2,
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
fn the_font_sets_every_character_the_legend_uses() {
    font::register().unwrap();
    let width = |t: &str| text_width(t, 2);
    for c in "0123456789.-+e%abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ".chars() {
        assert!(width(&c.to_string()) > 0, "{c}");
    }
    // Proportional, and longer text is wider.
    assert!(width("1") < width("M"));
    assert!(width("cut size") > width("cut"));
    assert_eq!(width(""), 0);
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
