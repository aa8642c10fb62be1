//! Renders at scale: a prepared scene gives the same bits as making its lights and trees
//! anew and is refused once stale; the tiles of a frame merge into the same bits as the whole
//! frame for every method, at 1 to 16 tiles, on the bundled and the generated scenes; sets
//! of tiles that miss or overlap are refused; `--skip-existing` leaves complete tiles alone.

mod common;

use std::path::{Path, PathBuf};

use common::{Dir, lightcuts, stderr};
use lightcuts::image::{Image, RenderTag, Tile, Tiling, merge_tiles, read_exr};
use lightcuts::render::{Pixels, Prepared, RenderOptions, Selection, render, tile_block};
use lightcuts::scene::{Method, MethodSettings, Scene};

const METHODS: [Method; 9] = [
    Method::Brute,
    Method::Lightcuts,
    Method::Mdlc,
    Method::Power,
    Method::LightBvh,
    Method::Ward91,
    Method::Swz94,
    Method::Fernandez02,
    Method::Donikian06,
];

fn repository(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// Copies the Cornell box (scene files and mesh) into `dir`, so that a test can edit it.
fn cornell_copy(dir: &Dir) -> PathBuf {
    for name in [
        "scene.toml",
        "indirect.toml",
        "cornell-box.obj",
        "cornell-box.mtl",
    ] {
        let from = repository(&format!("scenes/cornell-box/{name}"));
        std::fs::copy(&from, dir.path(name)).expect("copy the Cornell box");
    }
    dir.path("indirect.toml")
}

fn ok<S: AsRef<std::ffi::OsStr> + std::fmt::Debug>(args: &[S]) -> String {
    let o = lightcuts(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    stderr(&o)
}

/// Runs a command that must fail as bad input (exit 2); its stderr.
fn refused<S: AsRef<std::ffi::OsStr> + std::fmt::Debug>(args: &[S]) -> String {
    let o = lightcuts(args);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    let err = stderr(&o);
    assert!(!err.contains("panicked"), "{err}");
    err
}

fn bytes(path: &Path) -> Vec<u8> {
    std::fs::read(path).expect("read output")
}

const SIZE: [&str; 4] = ["--width", "24", "--height", "16"];

#[test]
fn a_prepared_scene_renders_the_same_bits_as_making_it_anew() {
    let dir = Dir::new();
    let scene = cornell_copy(&dir);
    let s = scene.to_str().unwrap();
    let prep = dir.path("cb.prep");
    let p = prep.to_str().unwrap();
    let err = ok(&["prepare", s, "-o", p, "--spp", "2"]);
    assert!(err.contains("VPLs"), "{err}");
    for method in ["lightcuts", "mdlc", "swz94"] {
        let (fresh, read) = (dir.path("fresh.exr"), dir.path("read.exr"));
        let common = [&SIZE[..], &["--spp", "2", "--method", method, "--quiet"]].concat();
        ok(&[&["render", s, "-o", fresh.to_str().unwrap()], &common[..]].concat());
        ok(&[
            &["render", s, "-o", read.to_str().unwrap(), "--prepared", p],
            &common[..],
        ]
        .concat());
        let (a, b) = (read_exr(&fresh).unwrap(), read_exr(&read).unwrap());
        assert_eq!(a.pixels.len(), 24 * 16);
        assert!(a.pixels.iter().any(|p| p[0] > 0.0), "{method}: lit");
        assert_eq!(a.pixels, b.pixels, "{method}");
        assert_eq!(bytes(&fresh), bytes(&read), "{method}: the same file");
    }
}

/// A floor with UVs under a textured, partly emitting material, an environment map with a
/// gradient, and a sun and sky: the parts of a scene the bundled scenes do not have, written
/// into `dir`; the scene file's path. Its film is 32 x 24, its seed 1.
fn textured_sky_scene(dir: &Dir) -> PathBuf {
    dir.write(
        "floor.obj",
        "mtllib floor.mtl\nusemtl tex\nv -1000 0 -1000\nv -1000 0 1000\nv 1000 0 1000\n\
         v 1000 0 -1000\nvt 0 1\nvt 0 0\nvt 1 0\nvt 1 1\nf 1/1 2/2 3/3 4/4\n",
    );
    dir.write(
        "floor.mtl",
        "newmtl tex\nKd 0.5 1.0 0.8\nmap_Kd tex.exr\nKe 0.1 0.1 0.1\nmap_Ke tex.exr\n",
    );
    let texels: Vec<[f32; 3]> = (0..12).map(|i| [i as f32 / 12.0, 0.5, 1.0]).collect();
    lightcuts::image::write_exr(&dir.path("tex.exr"), &Image::full(4, 3, texels)).unwrap();
    let sky: Vec<[f32; 3]> = (0..32).map(|i| [1.0, i as f32 / 8.0, 0.25]).collect();
    lightcuts::image::write_exr(&dir.path("map.exr"), &Image::full(8, 4, sky)).unwrap();
    dir.write(
        "scene.toml",
        "[film]\nwidth = 32\nheight = 24\n\n[camera]\nposition = [0.0, 800.0, 300.0]\n\
         look_at = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\nfov_y_deg = 60.0\n\n\
         [render]\nmethod = \"lightcuts\"\n\n[[mesh]]\nobj = \"floor.obj\"\n\n\
         [area_lights]\nsamples = 64\n\n[environment]\nexr = \"map.exr\"\nlights = 50\n\n\
         [sun]\ndirection = [0.3, 1.0, 0.2]\nturbidity = 3.0\nintensity_scale = 0.5\nsky_lights = 40\n",
    )
}

#[test]
fn every_part_of_a_scene_comes_back_from_its_prepared_file() {
    // The prepared file holds the scene as loaded (a render from it reads no mesh): each
    // bundled scene (area lights, VPLs, a thin lens, a medium, moving meshes) and one with
    // textures, an environment map and a sun renders the same file from it as from its
    // scene file.
    let dir = Dir::new();
    let textured = textured_sky_scene(&dir);
    let scenes = [
        repository("scenes/cornell-box/scene.toml"),
        repository("scenes/cornell-box/indirect.toml"),
        repository("scenes/depth-of-field/scene.toml"),
        repository("scenes/fog/scene.toml"),
        repository("scenes/motion-blur/scene.toml"),
        textured.clone(),
    ];
    let (fresh, read) = (dir.path("fresh.exr"), dir.path("read.exr"));
    let prep = dir.path("scene.prep");
    let p = prep.to_str().unwrap();
    for scene in &scenes {
        let s = scene.to_str().unwrap();
        ok(&["prepare", s, "-o", p, "--quiet"]);
        ok(&[
            &["render", s, "-o", fresh.to_str().unwrap(), "--quiet"],
            &SIZE[..],
        ]
        .concat());
        let r = read.to_str().unwrap();
        ok(&[
            &["render", s, "-o", r, "--prepared", p, "--quiet"],
            &SIZE[..],
        ]
        .concat());
        let image = read_exr(&read).unwrap();
        assert!(image.pixels.iter().any(|p| p[1] > 0.0), "{s}: lit");
        assert_eq!(bytes(&fresh), bytes(&read), "{s}: the same file");
    }

    // The scene file's own seed comes back, not the one `prepare` was told: the file was
    // prepared with seed 7; a render of it asks for the scene's seed 1 and is refused, and
    // one with --seed 7 renders the scene file's 32 x 24.
    let t = textured.to_str().unwrap();
    ok(&["prepare", t, "-o", p, "--quiet", "--seed", "7"]);
    let r = read.to_str().unwrap();
    let err = refused(&["render", t, "-o", r, "--prepared", p]);
    assert!(err.contains("seed 7") && err.contains("seed 1"), "{err}");
    ok(&[
        "render",
        t,
        "-o",
        r,
        "--prepared",
        p,
        "--seed",
        "7",
        "--quiet",
    ]);
    let image = read_exr(&read).unwrap();
    assert_eq!((image.width, image.height), (32, 24));

    // An edited texture or map makes the file stale, as an edited mesh does.
    for (name, other) in [("tex.exr", 0.75f32), ("map.exr", 2.0)] {
        ok(&["prepare", t, "-o", p, "--quiet"]);
        let path = dir.path(name);
        let image = read_exr(&path).unwrap();
        let edited = Image::full(
            image.width,
            image.height,
            vec![[other; 3]; image.pixels.len()],
        );
        lightcuts::image::write_exr(&path, &edited).unwrap();
        let err = refused(&["render", t, "-o", r, "--prepared", p]);
        assert!(err.contains(&format!("{name} has changed")), "{err}");
    }
}

#[test]
fn a_stale_foreign_damaged_or_mismatched_prepared_scene_is_refused() {
    let dir = Dir::new();
    let scene = cornell_copy(&dir);
    let s = scene.to_str().unwrap();
    let prep = dir.path("cb.prep");
    let p = prep.to_str().unwrap();
    ok(&["prepare", s, "-o", p, "--quiet"]);
    let out = dir.path("out.exr");
    let o = out.to_str().unwrap();
    let render = |extra: &[&'static str]| -> Vec<String> {
        [&["render", s, "-o", o, "--prepared", p], &SIZE[..], extra]
            .concat()
            .into_iter()
            .map(String::from)
            .collect()
    };
    ok(&render(&["--quiet"]));

    // Another seed or eye-ray count than it was prepared with.
    let err = refused(&render(&["--seed", "2"]));
    assert!(err.contains("seed 1") && err.contains("--seed 2"), "{err}");
    let err = refused(&render(&["--spp", "3"]));
    assert!(err.contains("representative sets"), "{err}");
    // Another scene file beside it (the same mesh: a foreign scene).
    let other = dir.path("scene.toml");
    let err = refused(&["render", other.to_str().unwrap(), "-o", o, "--prepared", p]);
    assert!(
        err.contains("cb.prep") && err.contains("stale or foreign"),
        "{err}"
    );
    // Not a prepared scene at all, and one cut short.
    let err = refused(&["render", s, "-o", o, "--prepared", s]);
    assert!(err.contains("not a prepared scene"), "{err}");
    let whole = bytes(&prep);
    let cut = dir.write("cut.prep", &whole[..whole.len() - 1000]);
    let err = refused(&["render", s, "-o", o, "--prepared", cut.to_str().unwrap()]);
    assert!(err.contains("truncated"), "{err}");
    let mut flipped = whole.clone();
    let last = flipped.len() - 1;
    flipped[last] ^= 1;
    let damaged = dir.write("damaged.prep", &flipped);
    let err = refused(&[
        "render",
        s,
        "-o",
        o,
        "--prepared",
        damaged.to_str().unwrap(),
    ]);
    assert!(err.contains("checksum"), "{err}");

    // The OBJ edited after preparing: one vertex moved.
    let obj = dir.path("cornell-box.obj");
    let text = std::fs::read_to_string(&obj).unwrap();
    let edited = text.replacen("\nv 552.8 0.0 0.0", "\nv 552.9 0.0 0.0", 1);
    assert_ne!(edited, text);
    std::fs::write(&obj, edited).unwrap();
    let err = refused(&render(&[]));
    assert!(err.contains("cornell-box.obj has changed"), "{err}");
    assert!(err.contains("lightcuts prepare"), "says what to do: {err}");
}

/// Renders `selection` of `prepared` with `method` (2 threads, seed 1).
fn pixels(prepared: &Prepared, method: Method, selection: Selection) -> Image {
    let options = RenderOptions {
        threads: 2,
        ..RenderOptions::new(MethodSettings::defaults(method), selection)
    };
    match render(prepared, &options).expect("render").pixels {
        Pixels::Image(image) => image,
        Pixels::Samples(_) => unreachable!("a crop is an image"),
    }
}

/// Every method's whole frame against its tiles merged, at 1 to 16 tiles: 16 rows for the
/// methods that render pixel by pixel, 16 of their blocks for those that share work over
/// image regions (whose tiles are whole regions).
fn tiles_merge_bit_exactly(load: impl Fn() -> Scene, name: &str) {
    // Few lights and a narrow frame: every method and 136 tiles each stay quick.
    let scene = |height: u32| {
        let mut scene = load();
        scene.film.width = 10;
        scene.film.height = height;
        scene.film.spp = 2;
        scene.area_light_samples = scene.area_light_samples.min(300);
        scene.indirect.vpls = scene.indirect.vpls.min(300);
        scene
    };
    let tag = RenderTag::new("scene".into(), "settings".into(), None);
    let mut prepared: Option<Prepared> = None;
    for method in METHODS {
        let block = tile_block(&MethodSettings::defaults(method));
        let height = 16 * block;
        if prepared
            .as_ref()
            .is_none_or(|p| p.scene.film.height != height)
        {
            prepared = Some(Prepared::new(scene(height), 2).unwrap());
        }
        let prepared = prepared.as_ref().expect("made above");
        let whole = pixels(prepared, method, Selection::Full);
        assert!(
            whole.pixels.iter().any(|p| p.iter().any(|&c| c > 0.0)),
            "{name}, {method:?}: something is lit"
        );
        for count in 1..=16 {
            let tiling = Tiling::new(count, block, height).unwrap();
            let tiles: Vec<(PathBuf, Image, RenderTag)> = (1..=count)
                .rev()
                .map(|index| {
                    let tile = Tile { index, count };
                    let image = pixels(prepared, method, Selection::Tile { tiling, tile });
                    let tag = RenderTag {
                        tile: Some((tile, block)),
                        ..tag.clone()
                    };
                    (PathBuf::from(format!("{index}.exr")), image, tag)
                })
                .collect();
            let paths: Vec<PathBuf> = tiles.iter().map(|t| t.0.clone()).collect();
            let (merged, _) = merge_tiles(&paths, |path| {
                let (_, image, tag) = tiles.iter().find(|t| t.0 == path).expect("a tile");
                Ok((image.clone(), tag.clone()))
            })
            .unwrap();
            let same = merged
                .pixels
                .iter()
                .zip(&whole.pixels)
                .all(|(a, b)| a.map(f32::to_bits) == b.map(f32::to_bits));
            assert!(same, "{name}, {method:?}, {count} tiles");
        }
    }
}

#[test]
fn tiles_of_the_bundled_scenes_merge_bit_exactly_for_every_method() {
    for path in [
        "scenes/cornell-box/indirect.toml",
        "scenes/depth-of-field/scene.toml",
    ] {
        tiles_merge_bit_exactly(|| Scene::load(&repository(path)).unwrap(), path);
    }
}

#[test]
fn tiles_of_the_generated_scenes_merge_bit_exactly_for_every_method() {
    for name in ["kitchen", "tableau", "grand-central"] {
        let dir = Dir::new();
        lightcuts::generate::generate(name, &dir.path(name), 0.002).unwrap();
        let path = dir.path(name).join("scene.toml");
        tiles_merge_bit_exactly(|| Scene::load(&path).unwrap(), name);
    }
}

/// Renders tile `i` of `n` of the Cornell box with indirect light into `dir`.
fn render_tile(scene: &str, prep: &str, out: &Path, tile: &str, extra: &[&str]) -> String {
    ok(&[
        &[
            "render",
            scene,
            "-o",
            out.to_str().unwrap(),
            "--prepared",
            prep,
            "--tile",
            tile,
        ],
        &SIZE[..],
        extra,
    ]
    .concat())
}

#[test]
fn the_command_line_merges_tiles_into_the_whole_render_and_refuses_incomplete_or_overlapping_sets()
{
    let dir = Dir::new();
    let scene = cornell_copy(&dir);
    let s = scene.to_str().unwrap();
    let prep = dir.path("cb.prep");
    let p = prep.to_str().unwrap();
    ok(&["prepare", s, "-o", p, "--quiet"]);
    let whole = dir.path("whole.exr");
    ok(&[
        &["render", s, "-o", whole.to_str().unwrap(), "--quiet"],
        &SIZE[..],
    ]
    .concat());
    let tiles: Vec<PathBuf> = (1..=5)
        .map(|i| dir.path(&format!("tile-{i}.exr")))
        .collect();
    for (i, t) in tiles.iter().enumerate() {
        // The cut-size picture too: over the tile's window, as its image is.
        let aov = format!("cut-size={}", dir.path(&format!("cut-{i}.png")).display());
        render_tile(
            s,
            p,
            t,
            &format!("{}/5", i + 1),
            &["--quiet", "--aov", &aov],
        );
        // Rows i, i + 5, i + 10 (and 15 for the first): the window from the first to the
        // last, the other tiles' rows in it zero.
        let image = read_exr(t).unwrap();
        assert!(dir.path(&format!("cut-{i}.png")).exists());
        let last = i + (15 - i) / 5 * 5;
        assert_eq!(
            (
                image.x0,
                image.y0,
                image.width,
                image.height,
                image.frame_height
            ),
            (0, i, 24, last + 1 - i, 16),
            "tile {i}'s data window spans its rows"
        );
        for y in 0..image.height {
            let row = &image.pixels[y * 24..(y + 1) * 24];
            let lit = row.iter().any(|p| p.iter().any(|&c| c > 0.0));
            assert_eq!(lit, y % 5 == 0, "tile {i}, row {}", i + y);
        }
    }
    let names: Vec<&str> = tiles.iter().map(|t| t.to_str().unwrap()).collect();
    let merged = dir.path("merged.exr");
    let m = merged.to_str().unwrap();
    ok(&[&["merge", "-o", m][..], &names].concat());
    assert_eq!(
        bytes(&merged),
        bytes(&whole),
        "the same file as the whole render"
    );

    // A tile missing: named, with its rows.
    let err = refused(
        &[
            &["merge", "-o", m][..],
            &[names[0], names[1], names[3], names[4]],
        ]
        .concat(),
    );
    assert!(
        err.contains("incomplete: 1 of 5 tiles missing: 3/5"),
        "{err}"
    );
    // A tile rendered twice under two names: the second named with the first.
    let copy = dir.path("copy.exr");
    std::fs::copy(&tiles[1], &copy).unwrap();
    let err = refused(&[&["merge", "-o", m][..], &names, &[copy.to_str().unwrap()]].concat());
    assert!(
        err.contains("copy.exr: overlaps") && err.contains("tile-2.exr: both are tile 2/5"),
        "{err}"
    );
    // A tile of other settings, of another frame size, of another tiling.
    let other = dir.path("other.exr");
    let o = other.to_str().unwrap();
    render_tile(s, p, &other, "3/5", &["--quiet", "--method", "brute"]);
    let err = refused(
        &[
            &["merge", "-o", m][..],
            &[names[0], names[1], o, names[3], names[4]],
        ]
        .concat(),
    );
    assert!(
        err.contains("other.exr: other settings") && err.contains("method=brute"),
        "{err}"
    );
    ok(&[
        "render",
        s,
        "-o",
        o,
        "--prepared",
        p,
        "--tile",
        "3/5",
        "--width",
        "12",
        "--height",
        "16",
        "--quiet",
    ]);
    let err = refused(
        &[
            &["merge", "-o", m][..],
            &[names[0], names[1], o, names[3], names[4]],
        ]
        .concat(),
    );
    assert!(err.contains("other.exr: other frame size"), "{err}");
    render_tile(s, p, &other, "3/4", &["--quiet"]);
    let err = refused(&[&["merge", "-o", m][..], &[names[0], o]].concat());
    assert!(err.contains("other.exr: other tile count"), "{err}");
    // A tile of another scene: the direct-light Cornell box.
    let direct = dir.path("scene.toml");
    ok(&[
        "render",
        direct.to_str().unwrap(),
        "-o",
        o,
        "--tile",
        "3/5",
        "--width",
        "24",
        "--height",
        "16",
        "--quiet",
    ]);
    let err = refused(
        &[
            &["merge", "-o", m][..],
            &[names[0], names[1], o, names[3], names[4]],
        ]
        .concat(),
    );
    assert!(err.contains("other.exr: other scene"), "{err}");
    // An image no render recorded.
    common::write_constant_exr(&other, 24, 16, 1.0);
    let err = refused(&["merge", "-o", m, o]);
    assert!(err.contains("no lightcuts record"), "{err}");
    // More tiles than rows.
    let err = refused(&[&["render", s, "-o", o, "--tile", "3/17"][..], &SIZE[..]].concat());
    assert!(err.contains("at most 16 tiles"), "{err}");
}

#[test]
fn tiles_of_a_region_method_hold_whole_regions_and_merge_into_the_whole() {
    // Reconstruction cuts share image samples over blocks of `spacing` rows (4 here): a tile
    // is every third block of 4 rows, so that no block's samples are made by two tiles.
    let dir = Dir::new();
    let scene = cornell_copy(&dir);
    let s = scene.to_str().unwrap();
    let p = dir.path("cb.prep");
    let p = p.to_str().unwrap();
    let method = ["--method", "reconstruction", "--spacing", "4", "--quiet"];
    ok(&["prepare", s, "-o", p, "--quiet"]);
    let whole = dir.path("whole.exr");
    ok(&[
        &["render", s, "-o", whole.to_str().unwrap()][..],
        &SIZE,
        &method,
    ]
    .concat());
    let mut names = Vec::new();
    for i in 1..=3 {
        let out = dir.path(&format!("tile-{i}.exr"));
        render_tile(s, p, &out, &format!("{i}/3"), &method);
        let (image, entries) = lightcuts::image::read_exr_tagged(&out).unwrap();
        let tag = RenderTag::parse(&entries.expect("a record")).unwrap();
        assert_eq!(tag.tile, Some((Tile { index: i, count: 3 }, 4)));
        // Block i - 1 of the four (rows 4 (i - 1) to 4 i - 1), and for the first block 3
        // too: its window is the whole frame.
        let (y0, y1) = Tiling::new(3, 4, 16)
            .unwrap()
            .window(Tile { index: i, count: 3 });
        assert_eq!(
            (y0, y1),
            if i == 1 {
                (0, 16)
            } else {
                (4 * (i - 1), 4 * i)
            }
        );
        assert_eq!((image.y0, image.height), (y0 as usize, (y1 - y0) as usize));
        names.push(out);
    }
    let merged = dir.path("merged.exr");
    let names: Vec<&str> = names.iter().map(|n| n.to_str().unwrap()).collect();
    ok(&[&["merge", "-o", merged.to_str().unwrap()][..], &names].concat());
    assert_eq!(
        bytes(&merged),
        bytes(&whole),
        "the same file as the whole render"
    );
    // Five blocks of 4 rows would be more than the frame has.
    let err = refused(
        &[
            &["render", s, "-o", names[0], "--tile", "1/5"][..],
            &SIZE,
            &method,
        ]
        .concat(),
    );
    assert!(
        err.contains("4 blocks of 4 rows") && err.contains("at most 4 tiles"),
        "{err}"
    );
}

#[test]
fn skip_existing_leaves_complete_tiles_and_renders_the_rest() {
    let dir = Dir::new();
    let scene = cornell_copy(&dir);
    let s = scene.to_str().unwrap();
    let prep = dir.path("cb.prep");
    let p = prep.to_str().unwrap();
    ok(&["prepare", s, "-o", p, "--quiet"]);
    let tile = dir.path("tile.exr");
    render_tile(s, p, &tile, "2/3", &["--quiet"]);
    let rendered = bytes(&tile);
    let modified = std::fs::metadata(&tile).unwrap().modified().unwrap();

    // Complete: left as it is, not even rewritten.
    let err = render_tile(s, p, &tile, "2/3", &["--skip-existing"]);
    assert!(err.contains("complete; left as it is"), "{err}");
    assert_eq!(
        std::fs::metadata(&tile).unwrap().modified().unwrap(),
        modified
    );
    // Cut short (a job killed while writing, with a writer that does not rename): rendered
    // again, to the same bits.
    std::fs::write(&tile, &rendered[..rendered.len() / 2]).unwrap();
    let err = render_tile(s, p, &tile, "2/3", &["--skip-existing"]);
    assert!(err.contains("unreadable"), "{err}");
    assert_eq!(bytes(&tile), rendered);
    // Of other settings or another tile: rendered again.
    render_tile(s, p, &tile, "2/3", &["--quiet", "--method", "brute"]);
    let err = render_tile(s, p, &tile, "2/3", &["--skip-existing"]);
    assert!(err.contains("made by another render"), "{err}");
    assert_eq!(bytes(&tile), rendered);
    let err = render_tile(s, p, &tile, "1/3", &["--skip-existing"]);
    assert!(err.contains("made by another render"), "{err}");
    assert_ne!(bytes(&tile), rendered);
    // No file there: rendered, and no temporary file left beside it.
    let fresh = dir.path("fresh.exr");
    render_tile(s, p, &fresh, "2/3", &["--skip-existing", "--quiet"]);
    assert_eq!(bytes(&fresh), rendered);
    let names: Vec<String> = std::fs::read_dir(dir.path("."))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(!names.iter().any(|n| n.ends_with(".partial")), "{names:?}");
}
