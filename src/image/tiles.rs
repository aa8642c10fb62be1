//! Tiles of a frame and their merge: `lightcuts render --tile I/N` renders the I-th of N
//! bands of whole rows, `lightcuts merge` puts the bands back into one frame.
//!
//! Tile I of N (1 <= I <= N <= the frame's height) is a band of whole rows of every column,
//! top first. Without a pilot the bands are as even as whole rows allow, rows
//! `floor((I - 1) * H / N) <= y < floor(I * H / N)`; with the pilot a prepared scene records
//! (an estimate of each row's work, [`Bands::by_work`]) they are cut at equal work, and the
//! tile's record names its bands. Bands rather than blocks: a band is one EXR data window of
//! whole scanlines, the merge is a concatenation, and any N up to the height works with every
//! band non-empty.
//!
//! Each render's EXR records what made it in one string-vector attribute ([`TAG_ATTRIBUTE`](super::TAG_ATTRIBUTE)),
//! its entries `key=value`:
//!
//! | key | value |
//! |---|---|
//! | `format` | the version of this list, `1` |
//! | `program` | `lightcuts` and its version |
//! | `scene` | SHA-256 of the scene's files ([`Fingerprint::digest`](crate::scene::Fingerprint::digest)), hex |
//! | `settings` | everything else the pixels depend on: method and its settings, seed, eye rays per pixel |
//! | `tile` | `I/N`, for a tile only |
//! | `bands` | for a tile of bands cut at equal work only: the first row of each band and the frame's height, `0,57,...,480` |
//!
//! The frame size is the display window, the tile's place its data window. Tiles merge only
//! when all of these agree (but the tile), their data windows are their bands, none overlaps
//! another and together they cover the frame; the merged frame carries the same record
//! without `tile`, so that it is the same file, byte for byte, as one whole render's.

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use super::Image;
use crate::error::{Error, Result};

/// Version of the record's list of entries (2: `bands`; a record of format 1 reads as one
/// without them).
pub const TAG_FORMAT: u32 = 2;

/// The I-th of N tiles (1-based).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    /// Which tile, 1 to `count`.
    pub index: u32,
    /// How many tiles.
    pub count: u32,
}

impl FromStr for Tile {
    type Err = String;

    fn from_str(s: &str) -> std::result::Result<Tile, String> {
        let expected = || format!("expected I/N with 1 <= I <= N, found '{s}'");
        let (i, n) = s.split_once('/').ok_or_else(expected)?;
        let (index, count) = (
            i.trim().parse::<u32>().map_err(|_| expected())?,
            n.trim().parse::<u32>().map_err(|_| expected())?,
        );
        if index == 0 || index > count {
            return Err(expected());
        }
        Ok(Tile { index, count })
    }
}

impl fmt::Display for Tile {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Tile {
    /// The tile's rows `y0..y1` of a frame `height` rows high, or a usage error if the frame
    /// has fewer rows than tiles.
    pub fn rows(self, height: u32) -> Result<(u32, u32)> {
        if self.count > height {
            return Err(Error::Usage(format!(
                "--tile {self}: the frame has {height} rows, so at most {height} tiles"
            )));
        }
        let at = |i: u32| (i as u64 * height as u64 / self.count as u64) as u32;
        Ok((at(self.index - 1), at(self.index)))
    }
}

/// How a frame's rows are cut into tiles: bands of whole rows, top first, every one
/// non-empty.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Bands {
    /// The first row of each band, then the frame's height: strictly increasing from 0.
    starts: Vec<u32>,
}

impl Bands {
    /// `count` bands as even as whole rows allow ([`Tile::rows`]), or a usage error if the
    /// frame has fewer rows than that.
    pub fn even(count: u32, height: u32) -> Result<Bands> {
        let starts = (0..=count)
            .map(|i| {
                let rows = Tile {
                    index: i.max(1),
                    count,
                }
                .rows(height)?;
                Ok(if i == 0 { rows.0 } else { rows.1 })
            })
            .collect::<Result<Vec<u32>>>()?;
        Ok(Bands { starts })
    }

    /// `count` bands of about equal work, `work[y]` (finite, positive) the work of row y:
    /// band k ends at the row boundary whose work above comes closest to k / count of the
    /// whole, every band keeping at least one row; or a usage error if the frame has fewer
    /// rows than bands.
    pub fn by_work(count: u32, work: &[f32]) -> Result<Bands> {
        let height = work.len() as u32;
        let even = Bands::even(count, height)?;
        if work.iter().any(|w| !w.is_finite() || *w <= 0.0) {
            return Ok(even);
        }
        // Work above each row boundary, in f64: a million rows must not lose the small ones.
        let mut above = Vec::with_capacity(work.len() + 1);
        above.push(0.0f64);
        for &w in work {
            above.push(above.last().copied().unwrap_or(0.0) + w as f64);
        }
        let total = above[work.len()];
        let mut starts = vec![0u32];
        for k in 1..count {
            let goal = total * k as f64 / count as f64;
            // The first boundary with at least the goal above it, or the one before it.
            let at = above.partition_point(|&a| a < goal) as u32;
            let closer = if at > 0 && goal - above[at as usize - 1] < above[at as usize] - goal {
                at - 1
            } else {
                at
            };
            // At least one row in this band and in each of the count - k after it.
            let previous = *starts.last().expect("starts at 0");
            starts.push(closer.clamp(previous + 1, height - (count - k)));
        }
        starts.push(height);
        Ok(Bands { starts })
    }

    /// How many bands.
    pub fn count(&self) -> u32 {
        self.starts.len() as u32 - 1
    }

    /// The rows `y0..y1` of tile `tile` (its count must be the bands').
    pub fn rows(&self, tile: Tile) -> (u32, u32) {
        let i = tile.index as usize;
        (self.starts[i - 1], self.starts[i])
    }

    /// The frame's height.
    pub fn height(&self) -> u32 {
        self.starts[self.starts.len() - 1]
    }
}

impl fmt::Display for Bands {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let words: Vec<String> = self.starts.iter().map(u32::to_string).collect();
        f.write_str(&words.join(","))
    }
}

impl FromStr for Bands {
    type Err = String;

    fn from_str(s: &str) -> std::result::Result<Bands, String> {
        let starts = s
            .split(',')
            .map(|w| w.trim().parse::<u32>())
            .collect::<std::result::Result<Vec<u32>, _>>()
            .map_err(|_| format!("expected rows separated by commas, found '{s}'"))?;
        if starts.len() < 2 || starts[0] != 0 || starts.windows(2).any(|w| w[0] >= w[1]) {
            return Err(format!(
                "expected rows increasing from 0, at least two, found '{s}'"
            ));
        }
        Ok(Bands { starts })
    }
}

/// What a render's EXR records of what made it (see the module's documentation).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RenderTag {
    /// `lightcuts` and its version.
    pub program: String,
    /// SHA-256 of the scene's files, hex.
    pub scene: String,
    /// Method, its settings, seed and eye rays per pixel, as `key=value` words.
    pub settings: String,
    /// Which tile, for a tile.
    pub tile: Option<Tile>,
    /// A tile's bands where they are not the even ones.
    pub bands: Option<Bands>,
}

impl RenderTag {
    /// The record of this program's render of the scene of digest `scene` (hex) with
    /// `settings`.
    pub fn new(scene: String, settings: String, tile: Option<Tile>) -> RenderTag {
        RenderTag {
            program: concat!("lightcuts ", env!("CARGO_PKG_VERSION")).to_string(),
            scene,
            settings,
            tile,
            bands: None,
        }
    }

    /// The record of tile `self.tile` of `bands`: they are named unless they are the even
    /// ones.
    pub fn with_bands(self, bands: &Bands) -> RenderTag {
        let even = Bands::even(bands.count(), bands.height()).ok();
        RenderTag {
            bands: (even.as_ref() != Some(bands)).then(|| bands.clone()),
            ..self
        }
    }

    /// The bands of this tile's frame of `height` rows: the named ones, else the even ones.
    pub fn bands(&self, height: u32) -> Option<Result<Bands>> {
        let tile = self.tile?;
        Some(match &self.bands {
            Some(b) => Ok(b.clone()),
            None => Bands::even(tile.count, height),
        })
    }

    /// The attribute's entries.
    pub fn entries(&self) -> Vec<String> {
        let mut entries = vec![
            format!("format={TAG_FORMAT}"),
            format!("program={}", self.program),
            format!("scene={}", self.scene),
            format!("settings={}", self.settings),
        ];
        if let Some(tile) = self.tile {
            entries.push(format!("tile={tile}"));
        }
        if let Some(bands) = &self.bands {
            entries.push(format!("bands={bands}"));
        }
        entries
    }

    /// Reads the attribute's entries back.
    pub fn parse(entries: &[String]) -> std::result::Result<RenderTag, String> {
        let get = |key: &str| {
            entries
                .iter()
                .find_map(|e| e.strip_prefix(key).and_then(|v| v.strip_prefix('=')))
        };
        match get("format") {
            Some(f) if f == TAG_FORMAT.to_string() || f == "1" => {}
            Some(f) => {
                return Err(format!(
                    "its lightcuts record is of format {f}, this lightcuts reads {TAG_FORMAT}"
                ));
            }
            None => return Err("its lightcuts record has no format".into()),
        }
        let need = |key: &str| {
            get(key)
                .map(str::to_string)
                .ok_or_else(|| format!("its lightcuts record has no {key}"))
        };
        Ok(RenderTag {
            program: need("program")?,
            scene: need("scene")?,
            settings: need("settings")?,
            tile: get("tile")
                .map(|t| t.parse::<Tile>().map_err(|e| format!("tile: {e}")))
                .transpose()?,
            bands: get("bands")
                .map(|b| b.parse::<Bands>().map_err(|e| format!("bands: {e}")))
                .transpose()?,
        })
    }
}

/// Puts `tiles` (each file's path, image and record) back into one frame, with the record
/// of the whole. Every tile must be of the same frame size, program, scene and settings as
/// the first, a tile's data window must be its band, and the tiles must cover the frame
/// with no pixel twice: otherwise an error naming the tile (or listing the missing ones),
/// checked before any pixel is copied.
pub fn merge_tiles(tiles: &[(PathBuf, Image, RenderTag)]) -> Result<(Image, RenderTag)> {
    let Some((first_path, first, first_tag)) = tiles.first() else {
        return Err(Error::Usage("merge needs at least one tile".into()));
    };
    let (w, h) = (first.frame_width, first.frame_height);
    let name = |p: &Path| p.display().to_string();
    for (path, image, tag) in tiles {
        let differs = |what: &str, this: &str, that: &str| {
            Error::file(
                path,
                format!(
                    "other {what} than {}: {this} against {that}",
                    name(first_path)
                ),
            )
        };
        if (image.frame_width, image.frame_height) != (w, h) {
            return Err(differs(
                "frame size",
                &format!("{}x{}", image.frame_width, image.frame_height),
                &format!("{w}x{h}"),
            ));
        }
        if tag.program != first_tag.program {
            return Err(differs("program", &tag.program, &first_tag.program));
        }
        if tag.scene != first_tag.scene {
            return Err(differs(
                "scene (its files' hash)",
                &tag.scene,
                &first_tag.scene,
            ));
        }
        if tag.settings != first_tag.settings {
            return Err(differs("settings", &tag.settings, &first_tag.settings));
        }
        if let Some(tile) = tag.tile {
            if let Some(b) = first_tag.tile.map(|t| t.count)
                && tile.count != b
            {
                return Err(differs("tile count", &tile.to_string(), &format!("of {b}")));
            }
            let bands = tag
                .bands(h as u32)
                .expect("a tile")
                .map_err(|e| Error::file(path, e.to_string()))?;
            if first_tag.tile.is_some() && tag.bands != first_tag.bands {
                let name = |b: &Option<Bands>| b.as_ref().map_or("even".into(), Bands::to_string);
                return Err(differs("bands", &name(&tag.bands), &name(&first_tag.bands)));
            }
            if bands.count() != tile.count || bands.height() != h as u32 {
                return Err(Error::file(
                    path,
                    format!("its bands ({bands}) are not {} of {h} rows", tile.count),
                ));
            }
            let (y0, y1) = bands.rows(tile);
            if (image.x0, image.y0, image.width, image.height)
                != (0, y0 as usize, w, (y1 - y0) as usize)
            {
                return Err(Error::file(
                    path,
                    format!(
                        "its data window ({}x{} at {},{}) is not tile {tile}'s rows {y0} to {}",
                        image.width,
                        image.height,
                        image.x0,
                        image.y0,
                        y1 - 1
                    ),
                ));
            }
        }
    }
    // Overlaps, named by both files.
    let rect = |i: &Image| (i.x0, i.y0, i.x0 + i.width, i.y0 + i.height);
    for (a, (path_a, image_a, _)) in tiles.iter().enumerate() {
        let (ax0, ay0, ax1, ay1) = rect(image_a);
        for (path_b, image_b, _) in &tiles[a + 1..] {
            let (bx0, by0, bx1, by1) = rect(image_b);
            if path_a == path_b {
                return Err(Error::file(path_b, "is given twice"));
            }
            if ax0 < bx1 && bx0 < ax1 && ay0 < by1 && by0 < ay1 {
                return Err(Error::file(
                    path_b,
                    format!(
                        "overlaps {} (rows {} to {})",
                        name(path_a),
                        ay0.max(by0),
                        ay1.min(by1) - 1
                    ),
                ));
            }
        }
    }
    // No overlaps and every tile inside the frame: the frame is covered when the areas add
    // up to it.
    let covered: usize = tiles.iter().map(|(_, i, _)| i.width * i.height).sum();
    if covered != w * h {
        return Err(Error::Usage(missing(tiles, w, h)));
    }
    let mut frame = Image::full(w, h, vec![[0.0; 3]; w * h]);
    for (_, image, _) in tiles {
        for y in 0..image.height {
            let from = &image.pixels[y * image.width..(y + 1) * image.width];
            let at = (image.y0 + y) * w + image.x0;
            frame.pixels[at..at + image.width].copy_from_slice(from);
        }
    }
    let tag = RenderTag {
        tile: None,
        bands: None,
        ..first_tag.clone()
    };
    Ok((frame, tag))
}

/// What `tiles` leave out of a frame of `w` x `h` pixels: the missing tiles by number and
/// rows when they are numbered, else the uncovered pixels.
fn missing(tiles: &[(PathBuf, Image, RenderTag)], w: usize, h: usize) -> String {
    let covered: usize = tiles.iter().map(|(_, i, _)| i.width * i.height).sum();
    let uncovered = w * h - covered;
    let count = tiles.iter().find_map(|(_, _, t)| t.tile.map(|t| t.count));
    let Some(count) = count else {
        return format!(
            "incomplete: {uncovered} of the frame's {} pixels are in no tile",
            w * h
        );
    };
    let present: Vec<u32> = tiles
        .iter()
        .filter_map(|(_, _, t)| t.tile.map(|t| t.index))
        .collect();
    let bands = tiles
        .iter()
        .find_map(|(_, _, t)| t.bands(h as u32))
        .and_then(|b| b.ok());
    let absent: Vec<String> = (1..=count)
        .filter(|i| !present.contains(i))
        .map(|index| {
            let tile = Tile { index, count };
            match &bands {
                Some(b) if b.count() == count => {
                    let (y0, y1) = b.rows(tile);
                    format!("{tile} (rows {y0} to {})", y1 - 1)
                }
                _ => tile.to_string(),
            }
        })
        .collect();
    format!(
        "incomplete: {} of {count} tiles missing ({uncovered} of {} pixels): {}",
        absent.len(),
        w * h,
        absent.join(", ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiles_are_even_bands_that_cover_the_frame_once() {
        for height in 1..40 {
            for count in 1..=height {
                let mut next = 0;
                for index in 1..=count {
                    let (y0, y1) = Tile { index, count }.rows(height).unwrap();
                    assert_eq!(y0, next, "{index}/{count} of {height}");
                    let rows = y1 - y0;
                    assert!(rows == height / count || rows == height / count + 1);
                    next = y1;
                }
                assert_eq!(next, height);
            }
            assert!(
                Tile {
                    index: 1,
                    count: height + 1
                }
                .rows(height)
                .is_err()
            );
        }
    }

    #[test]
    fn bands_by_work_cover_the_frame_at_about_equal_work() {
        let mut rng = crate::sampling::Rng::new(5, crate::sampling::Stream::Camera, &[]);
        for height in [1u32, 2, 7, 40, 480] {
            // Uniform, heavy-tailed and one-hot work: a light band, a bright spot.
            let shapes: [&dyn Fn(u32) -> f32; 3] = [
                &|_| 1.0,
                &|y| 1e-3 + (y as f32 / height as f32).powi(6) * 1e3,
                &|y| if y == height / 2 { 1e6 } else { 1.0 },
            ];
            for (s, shape) in shapes.into_iter().enumerate() {
                let work: Vec<f32> = (0..height)
                    .map(|y| shape(y) * (0.5 + rng.next_f32()))
                    .collect();
                let total: f64 = work.iter().map(|&w| w as f64).sum();
                let heaviest = work.iter().copied().fold(0.0f32, f32::max) as f64;
                for count in [1, 2, 3, 8, 16].into_iter().filter(|&c| c <= height) {
                    let bands = Bands::by_work(count, &work).unwrap();
                    assert_eq!((bands.count(), bands.height()), (count, height));
                    let mut next = 0;
                    let mut above = 0.0f64;
                    for index in 1..=count {
                        let (y0, y1) = bands.rows(Tile { index, count });
                        assert!(y0 == next && y1 > y0, "{index}/{count} of {height}");
                        above += work[y0 as usize..y1 as usize]
                            .iter()
                            .map(|&w| w as f64)
                            .sum::<f64>();
                        // Each cut at the row boundary nearest its goal: within half the
                        // heaviest row of it (where no band has to be given a row it would
                        // not have had: not for the bright spot, nor in a few rows).
                        let goal = total * index as f64 / count as f64;
                        if s < 2 && height >= 30 * count {
                            let off = (above - goal).abs();
                            assert!(
                                off <= 0.5 * heaviest + 1e-6 * total,
                                "{index}/{count} of {height}: {off} ({bands})"
                            );
                        }
                        next = y1;
                    }
                    assert_eq!(next, height);
                    assert_eq!(bands.to_string().parse::<Bands>(), Ok(bands.clone()));
                }
            }
        }
        // Uniform work gives the even bands; bad work falls back to them.
        let even = Bands::even(8, 480).unwrap();
        assert_eq!(Bands::by_work(8, &[2.0; 480]).unwrap(), even);
        assert_eq!(Bands::by_work(8, &[f32::NAN; 480]).unwrap(), even);
        assert!(Bands::by_work(9, &[1.0; 8]).is_err());
        for bad in ["", "0", "1,2", "0,3,3", "0,4,2", "0,a"] {
            assert!(bad.parse::<Bands>().is_err(), "{bad}");
        }
    }

    #[test]
    fn uneven_bands_are_recorded_and_merge() {
        let bands: Bands = "0,1,5,7".parse().unwrap();
        let tile = |index: u32| {
            let t = Tile { index, count: 3 };
            let (y0, y1) = bands.rows(t);
            let rows = (y1 - y0) as usize;
            let image = Image {
                width: 3,
                height: rows,
                pixels: (0..rows * 3)
                    .map(|i| [(y0 as usize * 3 + i) as f32, 0.0, 1.0])
                    .collect(),
                x0: 0,
                y0: y0 as usize,
                frame_width: 3,
                frame_height: 7,
            };
            let tag = RenderTag::new("s".into(), "x".into(), Some(t)).with_bands(&bands);
            (PathBuf::from(format!("t{index}.exr")), image, tag)
        };
        let tiles: Vec<_> = [2, 3, 1].map(tile).into();
        assert_eq!(
            RenderTag::parse(&tiles[0].2.entries()),
            Ok(tiles[0].2.clone())
        );
        assert!(tiles[0].2.entries().contains(&"bands=0,1,5,7".to_string()));
        let (frame, tag) = merge_tiles(&tiles).unwrap();
        assert_eq!((tag.tile, tag.bands), (None, None));
        let want: Vec<[f32; 3]> = (0..21).map(|i| [i as f32, 0.0, 1.0]).collect();
        assert_eq!(frame.pixels, want);
        // Missing: named with its rows from the record; another tiling refused.
        let err = merge_tiles(&tiles[..2]).unwrap_err().to_string();
        assert!(err.contains("1/3 (rows 0 to 0)"), "{err}");
        let mut other = tiles.clone();
        other[1].2.bands = None;
        let err = merge_tiles(&other).unwrap_err().to_string();
        assert!(err.contains("other bands"), "{err}");
        // Even bands are not named: a tile's record is as before.
        let even = Bands::even(3, 7).unwrap();
        let plain = RenderTag::new("s".into(), "x".into(), Some(Tile { index: 1, count: 3 }));
        assert_eq!(plain.clone().with_bands(&even), plain);
    }

    #[test]
    fn tile_numbers_are_checked() {
        assert_eq!("2/4".parse::<Tile>(), Ok(Tile { index: 2, count: 4 }));
        for bad in ["0/4", "5/4", "2", "a/4", "2/", "-1/4"] {
            assert!(bad.parse::<Tile>().is_err(), "{bad}");
        }
    }

    #[test]
    fn the_record_reads_back() {
        let tag = RenderTag::new(
            "ab".into(),
            "method=brute seed=1".into(),
            Some(Tile { index: 3, count: 7 }),
        );
        assert_eq!(RenderTag::parse(&tag.entries()), Ok(tag.clone()));
        let whole = RenderTag { tile: None, ..tag };
        assert_eq!(RenderTag::parse(&whole.entries()), Ok(whole));
        assert!(
            RenderTag::parse(&["format=9".into()])
                .unwrap_err()
                .contains("format 9")
        );
    }

    fn tile(index: u32, count: u32, h: usize) -> (PathBuf, Image, RenderTag) {
        let t = Tile { index, count };
        let (y0, y1) = t.rows(h as u32).unwrap();
        let rows = (y1 - y0) as usize;
        let pixels = (0..rows * 3)
            .map(|i| [(y0 as usize * 3 + i) as f32, 0.0, 1.0])
            .collect();
        let image = Image {
            width: 3,
            height: rows,
            pixels,
            x0: 0,
            y0: y0 as usize,
            frame_width: 3,
            frame_height: h,
        };
        (
            PathBuf::from(format!("t{index}.exr")),
            image,
            RenderTag::new("s".into(), "x".into(), Some(t)),
        )
    }

    #[test]
    fn a_merge_puts_each_pixel_back_and_names_what_is_wrong() {
        let tiles: Vec<_> = [3, 1, 2].map(|i| tile(i, 3, 7)).into();
        let (frame, tag) = merge_tiles(&tiles).unwrap();
        assert_eq!(tag.tile, None);
        let want: Vec<[f32; 3]> = (0..21).map(|i| [i as f32, 0.0, 1.0]).collect();
        assert_eq!(frame.pixels, want);

        let err = merge_tiles(&tiles[..2]).unwrap_err().to_string();
        assert!(
            err.contains("1 of 3 tiles missing") && err.contains("2/3 (rows 2 to 3)"),
            "{err}"
        );
        let twice = [tile(1, 3, 7), tile(2, 3, 7), tile(2, 3, 7), tile(3, 3, 7)];
        let err = merge_tiles(&twice).unwrap_err();
        assert_eq!(err.exit_code(), 2);
        assert_eq!(err.to_string(), "t2.exr: is given twice");
        let mut copy = tile(2, 3, 7);
        copy.0 = PathBuf::from("copy.exr");
        let overlapping = [tile(1, 3, 7), tile(2, 3, 7), copy, tile(3, 3, 7)];
        let err = merge_tiles(&overlapping).unwrap_err().to_string();
        assert_eq!(err, "copy.exr: overlaps t2.exr (rows 2 to 3)");

        let mut other = tiles.clone();
        other[1].2.settings = "y".into();
        let err = merge_tiles(&other).unwrap_err().to_string();
        assert!(
            err.starts_with("t1.exr: other settings than t3.exr"),
            "{err}"
        );
        let mut other = tiles.clone();
        other[2].2.scene = "t".into();
        let err = merge_tiles(&other).unwrap_err().to_string();
        assert!(err.starts_with("t2.exr: other scene"), "{err}");
        let mut other = tiles.clone();
        other[2].1.frame_height = 8;
        let err = merge_tiles(&other).unwrap_err().to_string();
        assert!(err.starts_with("t2.exr: other frame size"), "{err}");
    }
}
