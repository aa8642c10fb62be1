//! Tiles of a frame and their merge: `lightcuts render --tile I/N` renders the I-th of N
//! tiles, `lightcuts merge` puts them back into one frame.
//!
//! Tile I of N owns every N-th block of whole rows, starting with block I - 1: rows y with
//! `floor(y / B) mod N = I - 1` ([`Tiling`]). B is 1 for the methods that render pixel by
//! pixel, so that tile I is rows I - 1, I - 1 + N, I - 1 + 2N, ...; for the methods that share
//! work over image regions (swz94, fernandez02, donikian06, reconstruction cuts) B is the
//! regions' height, so that no region is computed by two tiles. Interleaved rather than one
//! band each: every tile then takes an even share of every part of the image, and the tiles
//! cost the same without an estimate of where the work is (on grand-central, bands cut from
//! one render's measured rows were 1% to 8% off in another render of the same frame;
//! interleaved single rows 0.6%: docs/benchmarks.md, "Tiles of interleaved rows").
//!
//! A tile's EXR has the frame as its display window and as its data window the rows from its
//! first to its last, at their place in the frame; the rows of other tiles in it are zero
//! (a few bytes each, compressed). The merge takes each tile's own rows.
//!
//! Each render's EXR records what made it in one string-vector attribute ([`TAG_ATTRIBUTE`](super::TAG_ATTRIBUTE)),
//! its entries `key=value`:
//!
//! | key | value |
//! |---|---|
//! | `format` | the version of this list, `3` |
//! | `program` | `lightcuts` and its version |
//! | `scene` | SHA-256 of the scene's files ([`Fingerprint::digest`](crate::scene::Fingerprint::digest)), hex |
//! | `settings` | everything else the pixels depend on: method and its settings, seed, eye rays per pixel |
//! | `tile` | `I/N`, for a tile only |
//! | `block` | for a tile only: B, the rows of its blocks |
//!
//! Tiles merge only when all of these agree (but the tile), each tile's data window is its
//! rows', no tile comes twice and all N are there; the merged frame carries the same record
//! without `tile` and `block`, so that it is the same file, byte for byte, as one whole
//! render's.

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use super::Image;
use crate::error::{Error, Result};

/// Version of the record's list of entries (2: bands cut at equal work; 3: interleaved
/// blocks of rows, `block`). Tiles of an older format cut the frame otherwise and are
/// refused.
pub const TAG_FORMAT: u32 = 3;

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

/// How a frame's rows are dealt to N tiles: blocks of `block` whole rows, block k to tile
/// `k mod N + 1`, every tile owning at least one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tiling {
    /// How many tiles.
    count: u32,
    /// Rows per block (the last block of the frame may be shorter).
    block: u32,
    /// The frame's height.
    height: u32,
}

impl Tiling {
    /// `count` tiles of blocks of `block` rows of a frame `height` rows high, or a usage
    /// error if the frame has fewer blocks than tiles.
    pub fn new(count: u32, block: u32, height: u32) -> Result<Tiling> {
        let block = block.max(1);
        let blocks = height.div_ceil(block);
        if count == 0 || count > blocks {
            let unit = if block == 1 {
                format!("{height} rows")
            } else {
                format!("{blocks} blocks of {block} rows (this method's regions)")
            };
            return Err(Error::Usage(format!(
                "{count} tiles: the frame has {unit}, so at most {blocks} tiles"
            )));
        }
        Ok(Tiling {
            count,
            block,
            height,
        })
    }

    /// How many tiles.
    pub fn count(&self) -> u32 {
        self.count
    }

    /// Rows per block.
    pub fn block(&self) -> u32 {
        self.block
    }

    /// The frame's height.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Whether row `y` is tile `tile`'s.
    pub fn owns(&self, tile: Tile, y: u32) -> bool {
        (y / self.block) % self.count == tile.index - 1
    }

    /// The rows of tile `tile` (its count must be this tiling's), top first.
    pub fn rows(&self, tile: Tile) -> impl Iterator<Item = u32> + '_ {
        let first = (tile.index - 1) * self.block;
        let step = self.count * self.block;
        (first..self.height)
            .step_by(step as usize)
            .flat_map(move |y0| y0..(y0 + self.block).min(self.height))
    }

    /// The rows `y0..y1` from tile `tile`'s first to its last: its EXR's data window.
    pub fn window(&self, tile: Tile) -> (u32, u32) {
        let first = (tile.index - 1) * self.block;
        let step = self.count * self.block;
        // The start of the tile's last block, then its end.
        let last = first + (self.height - 1 - first) / step * step;
        (first, (last + self.block).min(self.height))
    }

    /// Per-pixel values of tile `tile`'s rows (`width` each, in the order of
    /// [`rows`](Self::rows)) laid over its [`window`](Self::window): each row at its place,
    /// the other tiles' rows `T::default()`.
    pub fn spread<T: Copy + Default>(&self, tile: Tile, values: &[T], width: usize) -> Vec<T> {
        let (y0, y1) = self.window(tile);
        let mut window = vec![T::default(); (y1 - y0) as usize * width];
        for (y, row) in self.rows(tile).zip(values.chunks(width)) {
            let at = (y - y0) as usize * width;
            window[at..at + width].copy_from_slice(row);
        }
        window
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
    /// Which tile, for a tile, and the rows of its blocks ([`Tiling`]).
    pub tile: Option<(Tile, u32)>,
}

impl RenderTag {
    /// The record of this program's render of the scene of digest `scene` (hex) with
    /// `settings`; of a tile, with its blocks' rows.
    pub fn new(scene: String, settings: String, tile: Option<(Tile, u32)>) -> RenderTag {
        RenderTag {
            program: concat!("lightcuts ", env!("CARGO_PKG_VERSION")).to_string(),
            scene,
            settings,
            tile,
        }
    }

    /// The attribute's entries.
    pub fn entries(&self) -> Vec<String> {
        let mut entries = vec![
            format!("format={TAG_FORMAT}"),
            format!("program={}", self.program),
            format!("scene={}", self.scene),
            format!("settings={}", self.settings),
        ];
        if let Some((tile, block)) = self.tile {
            entries.push(format!("tile={tile}"));
            entries.push(format!("block={block}"));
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
            Some(f) if f == TAG_FORMAT.to_string() => {}
            Some(f) => {
                return Err(format!(
                    "its lightcuts record is of format {f}, this lightcuts reads {TAG_FORMAT} \
                     (render it again)"
                ));
            }
            None => return Err("its lightcuts record has no format".into()),
        }
        let need = |key: &str| {
            get(key)
                .map(str::to_string)
                .ok_or_else(|| format!("its lightcuts record has no {key}"))
        };
        let tile = match get("tile") {
            None => None,
            Some(t) => {
                let tile = t.parse::<Tile>().map_err(|e| format!("tile: {e}"))?;
                let block = need("block")?
                    .parse::<u32>()
                    .ok()
                    .filter(|&b| b > 0)
                    .ok_or("block: expected a whole number of rows, at least 1")?;
                Some((tile, block))
            }
        };
        Ok(RenderTag {
            program: need("program")?,
            scene: need("scene")?,
            settings: need("settings")?,
            tile,
        })
    }
}

/// Puts the tiles at `paths` back into one frame, with the record of the whole, reading each
/// with `read` (its image and record) and letting it go once its rows are copied, so that a
/// merge holds the frame and one tile however many there are. Every one must be a tile of the
/// same frame size, program, scene, settings, tile count and blocks as the first, its data
/// window its rows' ([`Tiling::window`]), no tile may come twice and all must be there:
/// otherwise an error naming the file (or listing the missing tiles).
pub fn merge_tiles(
    paths: &[PathBuf],
    mut read: impl FnMut(&Path) -> Result<(Image, RenderTag)>,
) -> Result<(Image, RenderTag)> {
    let name = |p: &Path| p.display().to_string();
    for (a, path) in paths.iter().enumerate() {
        if paths[..a].contains(path) {
            return Err(Error::file(path, "is given twice"));
        }
    }
    let Some(first_path) = paths.first() else {
        return Err(Error::Usage("merge needs at least one tile".into()));
    };
    let not_a_tile = |path: &Path| {
        Error::file(
            path,
            "not a tile: its record names no tile (render it with --tile I/N)",
        )
    };
    // The first tile sets the frame, the record and the tiling the others must match.
    let (first, first_tag) = read(first_path)?;
    let (tile, block) = first_tag.tile.ok_or_else(|| not_a_tile(first_path))?;
    let (w, h) = (first.frame_width, first.frame_height);
    let tiling = Tiling::new(tile.count, block, h as u32)
        .map_err(|e| Error::file(first_path, e.to_string()))?;
    let mut frame = Image::full(w, h, vec![[0.0; 3]; w * h]);
    // Which file (its place in `paths`) gave each tile.
    let mut seen: Vec<Option<usize>> = vec![None; tiling.count() as usize];
    let mut add = |at: usize, image: Image, tag: &RenderTag| -> Result<()> {
        let path = &paths[at];
        let (tile, block) = tag.tile.ok_or_else(|| not_a_tile(path))?;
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
        if tile.count != tiling.count() {
            return Err(differs(
                "tile count",
                &tile.to_string(),
                &format!("of {}", tiling.count()),
            ));
        }
        if block != tiling.block() {
            return Err(differs(
                "blocks",
                &format!("{block} rows"),
                &format!("{} rows", tiling.block()),
            ));
        }
        let (y0, y1) = tiling.window(tile);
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
        let slot = &mut seen[tile.index as usize - 1];
        if let Some(other) = slot {
            return Err(Error::file(
                path,
                format!("overlaps {}: both are tile {tile}", name(&paths[*other])),
            ));
        }
        *slot = Some(at);
        for y in tiling.rows(tile) {
            let from = (y as usize - image.y0) * w;
            let at = y as usize * w;
            frame.pixels[at..at + w].copy_from_slice(&image.pixels[from..from + w]);
        }
        Ok(())
    };
    add(0, first, &first_tag)?;
    for (at, path) in paths.iter().enumerate().skip(1) {
        let (image, tag) = read(path)?;
        add(at, image, &tag)?;
    }
    let absent: Vec<String> = (1..=tiling.count())
        .filter(|&i| seen[i as usize - 1].is_none())
        .map(|i| format!("{i}/{}", tiling.count()))
        .collect();
    if !absent.is_empty() {
        return Err(Error::Usage(format!(
            "incomplete: {} of {} tiles missing: {}",
            absent.len(),
            tiling.count(),
            absent.join(", ")
        )));
    }
    let tag = RenderTag {
        tile: None,
        ..first_tag
    };
    Ok((frame, tag))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tiling_deals_every_row_to_one_tile_in_blocks() {
        for height in 1..40u32 {
            for block in 1..6u32 {
                let blocks = height.div_ceil(block);
                for count in 1..=blocks {
                    let tiling = Tiling::new(count, block, height).unwrap();
                    let mut owner = vec![0u32; height as usize];
                    let mut sizes = Vec::new();
                    for index in 1..=count {
                        let tile = Tile { index, count };
                        let rows: Vec<u32> = tiling.rows(tile).collect();
                        assert!(!rows.is_empty(), "{tile} of {height}, blocks of {block}");
                        assert!(rows.windows(2).all(|r| r[0] < r[1]), "top first");
                        for &y in &rows {
                            assert!(tiling.owns(tile, y));
                            assert_eq!(y / block % count, index - 1);
                            owner[y as usize] += 1;
                        }
                        let (y0, y1) = tiling.window(tile);
                        assert_eq!((y0, y1), (rows[0], rows[rows.len() - 1] + 1));
                        sizes.push(rows.len() as u32);
                    }
                    assert!(owner.iter().all(|&o| o == 1), "every row once");
                    // Within one block of each other.
                    let (lo, hi) = (sizes.iter().min().unwrap(), sizes.iter().max().unwrap());
                    assert!(hi - lo <= block, "{height} rows, {count} tiles of {block}");
                }
                let err = Tiling::new(blocks + 1, block, height).unwrap_err();
                assert_eq!(err.exit_code(), 2);
                assert!(err.to_string().contains(&format!("at most {blocks} tiles")));
            }
        }
        let rows: Vec<u32> = Tiling::new(3, 2, 11)
            .unwrap()
            .rows(Tile { index: 2, count: 3 })
            .collect();
        assert_eq!(rows, [2, 3, 8, 9]);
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
            Some((Tile { index: 3, count: 7 }, 8)),
        );
        assert!(tag.entries().contains(&"block=8".to_string()));
        assert_eq!(RenderTag::parse(&tag.entries()), Ok(tag.clone()));
        let whole = RenderTag { tile: None, ..tag };
        assert_eq!(RenderTag::parse(&whole.entries()), Ok(whole));
        assert!(
            RenderTag::parse(&["format=9".into()])
                .unwrap_err()
                .contains("format 9")
        );
        // A tile of bands (format 2) is refused: its rows are not these.
        let old = ["format=2", "program=p", "scene=s", "settings=x", "tile=1/2"];
        let old: Vec<String> = old.iter().map(|e| e.to_string()).collect();
        assert!(RenderTag::parse(&old).unwrap_err().contains("format 2"));
        let mut no_block = RenderTag::new(
            "s".into(),
            "x".into(),
            Some((Tile { index: 1, count: 2 }, 1)),
        )
        .entries();
        no_block.retain(|e| !e.starts_with("block="));
        assert!(
            RenderTag::parse(&no_block)
                .unwrap_err()
                .contains("no block")
        );
    }

    /// Tile `index` of `count` of a frame 3 pixels wide and `h` high in blocks of `block`
    /// rows: pixel i of the frame is (i, 0, 1) on its rows, 0 elsewhere in its window.
    fn tile(index: u32, count: u32, block: u32, h: usize) -> (PathBuf, Image, RenderTag) {
        let t = Tile { index, count };
        let tiling = Tiling::new(count, block, h as u32).unwrap();
        let (y0, y1) = tiling.window(t);
        let pixels = (y0..y1)
            .flat_map(|y| {
                (0..3).map(move |x| match tiling.owns(t, y) {
                    true => [(y as usize * 3 + x) as f32, 0.0, 1.0],
                    false => [0.0; 3],
                })
            })
            .collect();
        let image = Image {
            width: 3,
            height: (y1 - y0) as usize,
            pixels,
            x0: 0,
            y0: y0 as usize,
            frame_width: 3,
            frame_height: h,
        };
        (
            PathBuf::from(format!("t{index}.exr")),
            image,
            RenderTag::new("s".into(), "x".into(), Some((t, block))),
        )
    }

    /// [`merge_tiles`] of tiles in memory.
    fn merge(tiles: &[(PathBuf, Image, RenderTag)]) -> Result<(Image, RenderTag)> {
        let paths: Vec<PathBuf> = tiles.iter().map(|t| t.0.clone()).collect();
        let mut read = 0;
        merge_tiles(&paths, |path| {
            let (p, image, tag) = &tiles[read];
            assert_eq!(p, path, "read in the order given");
            read += 1;
            Ok((image.clone(), tag.clone()))
        })
    }

    #[test]
    fn a_merge_puts_each_pixel_back_and_names_what_is_wrong() {
        let want: Vec<[f32; 3]> = (0..21).map(|i| [i as f32, 0.0, 1.0]).collect();
        for block in [1, 2, 3] {
            let tiles: Vec<_> = [3, 1, 2].map(|i| tile(i, 3, block, 7)).into();
            let (frame, tag) = merge(&tiles).unwrap();
            assert_eq!(tag.tile, None);
            assert_eq!(frame.pixels, want, "blocks of {block}");
        }
        let tiles: Vec<_> = [3, 1, 2].map(|i| tile(i, 3, 1, 7)).into();
        let err = merge(&tiles[..2]).unwrap_err();
        assert_eq!(err.exit_code(), 2);
        assert_eq!(err.to_string(), "incomplete: 1 of 3 tiles missing: 2/3");
        let twice = [
            tile(1, 3, 1, 7),
            tile(2, 3, 1, 7),
            tile(2, 3, 1, 7),
            tile(3, 3, 1, 7),
        ];
        let err = merge(&twice).unwrap_err();
        assert_eq!(err.exit_code(), 2);
        assert_eq!(err.to_string(), "t2.exr: is given twice");
        let mut copy = tile(2, 3, 1, 7);
        copy.0 = PathBuf::from("copy.exr");
        let overlapping = [tile(1, 3, 1, 7), tile(2, 3, 1, 7), copy, tile(3, 3, 1, 7)];
        let err = merge(&overlapping).unwrap_err().to_string();
        assert_eq!(err, "copy.exr: overlaps t2.exr: both are tile 2/3");

        let mut other = tiles.clone();
        other[1].2.settings = "y".into();
        let err = merge(&other).unwrap_err().to_string();
        assert!(
            err.starts_with("t1.exr: other settings than t3.exr"),
            "{err}"
        );
        let mut other = tiles.clone();
        other[2].2.scene = "t".into();
        let err = merge(&other).unwrap_err().to_string();
        assert!(err.starts_with("t2.exr: other scene"), "{err}");
        let mut other = tiles.clone();
        other[2].1.frame_height = 8;
        let err = merge(&other).unwrap_err().to_string();
        assert!(err.starts_with("t2.exr: other frame size"), "{err}");
        let other = [tile(3, 3, 1, 7), tile(1, 3, 2, 7)];
        let err = merge(&other).unwrap_err().to_string();
        assert!(err.starts_with("t1.exr: other blocks"), "{err}");
        let other = [tile(3, 3, 1, 7), tile(1, 4, 1, 7)];
        let err = merge(&other).unwrap_err().to_string();
        assert!(err.starts_with("t1.exr: other tile count"), "{err}");
        // A data window that is not the tile's rows; a render that is no tile.
        let mut other = tiles.clone();
        other[0].1.y0 = 0;
        let err = merge(&other).unwrap_err().to_string();
        assert!(err.starts_with("t3.exr: its data window"), "{err}");
        let mut other = tiles.clone();
        other[1].2.tile = None;
        let err = merge(&other).unwrap_err().to_string();
        assert!(err.starts_with("t1.exr: not a tile"), "{err}");
    }
}
