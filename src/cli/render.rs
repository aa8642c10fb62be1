//! `lightcuts render SCENE -o OUT`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;

use super::progress::Progress;
use super::values::{finite_f32, whole};
use crate::embree::Tracing;
use crate::error::{Error, Result};
use crate::image::{
    Marks, RenderTag, Scale, Tile, Tiling, check_writable, read_exr_tagged, write_exr_tagged,
    write_false_color_marked, write_png, write_sparse,
};
use crate::render::{
    IndirectReport, Pixels, Prepared, PreparedFile, RenderOptions, RenderOutput, RenderStats,
    Seconds, Selection, render_observed, tile_block,
};
use crate::scene::{Fingerprint, Method, MethodSettings, Scene, Settings};

/// Arguments of `lightcuts render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// The scene file (TOML).
    pub scene: PathBuf,
    /// Output: `.exr` (linear float) or `.png` (sRGB preview); with `--pixels`, a sparse pixel
    /// file (any name but .exr/.png).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Integrator, overriding `[render] method`: brute, lightcuts, mdlc, power, light-bvh,
    /// ward91, swz94, fernandez02, donikian06 or reconstruction.
    #[arg(long, value_parser = Method::from_name)]
    pub method: Option<Method>,
    /// Image width; alone, the height follows the scene's aspect ratio.
    #[arg(long, value_parser = whole::<u32>)]
    pub width: Option<u32>,
    /// Image height; alone, the width follows the scene's aspect ratio.
    #[arg(long, value_parser = whole::<u32>)]
    pub height: Option<u32>,
    /// Eye rays per pixel, overriding `[film] spp`.
    #[arg(long, value_parser = whole::<u32>)]
    pub spp: Option<u32>,
    /// Rendering threads (default: one per core).
    #[arg(long, value_parser = whole::<usize>)]
    pub threads: Option<usize>,
    /// Seed, overriding `[render] seed`.
    #[arg(long, value_parser = whole::<u64>)]
    pub seed: Option<u64>,
    /// Render only N pixels drawn by the seed, written as a sparse pixel file.
    #[arg(long, value_name = "N", conflicts_with = "crop", value_parser = whole::<usize>)]
    pub pixels: Option<usize>,
    /// Render only the region x0 <= x < x1, y0 <= y < y1 (an EXR data window of the frame).
    #[arg(long, value_name = "X0,Y0,X1,Y1", value_parser = parse_crop)]
    pub crop: Option<[u32; 4]>,
    /// Render only tile I of N (1 <= I <= N): every N-th row from row I - 1 (every N-th
    /// block of rows for the methods that share work over image regions: their regions'
    /// height), written as an EXR whose data window spans its rows, the others zero;
    /// `lightcuts merge` joins them.
    #[arg(long, value_name = "I/N", conflicts_with_all = ["crop", "pixels"])]
    pub tile: Option<Tile>,
    /// Read the lights and light trees from this file (made by `lightcuts prepare` from the
    /// same scene files, seed and eye rays per pixel) instead of making them.
    #[arg(long, value_name = "SCENE.prep")]
    pub prepared: Option<PathBuf>,
    /// If the output is already a complete EXR of this render (the same scene files,
    /// settings, frame and tile), leave it and do nothing: a failed job array can be
    /// resubmitted whole.
    #[arg(long)]
    pub skip_existing: bool,
    /// Write statistics as JSON here.
    #[arg(long, value_name = "STATS.json")]
    pub stats: Option<PathBuf>,
    /// Also write an sRGB PNG preview here.
    #[arg(long, value_name = "PREVIEW.png")]
    pub png: Option<PathBuf>,
    /// Exposure of PNG output, in stops.
    #[arg(long, default_value_t = 0.0, value_parser = finite_f32)]
    pub exposure: f32,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Lightcuts error threshold, overriding `[render] threshold`.
    #[arg(long, value_parser = finite_f32)]
    pub threshold: Option<f32>,
    /// Lightcuts maximum cut size, overriding `[render] max_cut`.
    #[arg(long, value_parser = whole::<u32>)]
    pub max_cut: Option<u32>,
    /// Lights sampled per shading point by power, light-bvh and swz94, sample points per
    /// region of fernandez02, light samples per pixel per pass of donikian06, overriding
    /// `[render] samples`.
    #[arg(long, value_name = "N", value_parser = whole::<u32>)]
    pub samples: Option<u32>,
    /// ward91: test visibility until the untested lights are at most this fraction of the
    /// unoccluded total, overriding `[render] ward_fraction`.
    #[arg(long, value_name = "F", value_parser = finite_f32)]
    pub ward_fraction: Option<f32>,
    /// reconstruction: pixels between the image samples that get full cuts, overriding
    /// `[render] spacing`.
    #[arg(long, value_name = "PIXELS", value_parser = whole::<u32>)]
    pub spacing: Option<u32>,
    /// Write an extra picture: `cut-size=FILE.png` (false colour of each pixel's mean cut
    /// size, with its scale).
    #[arg(long, value_name = "NAME=FILE.png", value_parser = parse_aov)]
    pub aov: Vec<(Aov, PathBuf)>,
    /// Trace lightcuts' and mdlc's shadow rays one per Embree call (the default in scenes of
    /// more than 4,096 triangles; packets of 8 below)
    #[arg(long, conflicts_with = "packet")]
    pub no_batch: bool,
    /// Trace lightcuts' and mdlc's shadow rays in Embree packets of N (4, 8 or 16): the same
    /// image; faster on tiny scenes like the Cornell box, slower on large ones
    #[arg(long, value_name = "N", value_parser = parse_packet)]
    pub packet: Option<Tracing>,
}

fn parse_packet(s: &str) -> std::result::Result<Tracing, String> {
    s.parse::<usize>()
        .ok()
        .filter(|&w| w > 1)
        .and_then(Tracing::of_width)
        .ok_or_else(|| format!("packets hold 4, 8 or 16 rays, not {s:?}"))
}

/// The extra pictures `--aov` can write.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Aov {
    /// Mean cut size per pixel.
    CutSize,
}

fn parse_aov(s: &str) -> std::result::Result<(Aov, PathBuf), String> {
    match s.split_once('=') {
        Some(("cut-size", path)) if !path.is_empty() => Ok((Aov::CutSize, PathBuf::from(path))),
        _ => Err("expected cut-size=FILE.png".to_string()),
    }
}

fn parse_crop(s: &str) -> std::result::Result<[u32; 4], String> {
    let v: Vec<u32> = s
        .split(',')
        .map(|p| p.trim().parse::<u32>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| "expected four whole numbers X0,Y0,X1,Y1".to_string())?;
    <[u32; 4]>::try_from(v).map_err(|_| "expected four whole numbers X0,Y0,X1,Y1".to_string())
}

fn extension(p: &Path) -> String {
    p.extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase()
}

/// Runs `render`.
pub fn run(args: &RenderArgs) -> Result<()> {
    let start = Instant::now();
    // Every output is checked before the scene is even read, so that no render is lost to a
    // typo in a path.
    let out_ext = check_outputs(args)?;
    if args.threads == Some(0) {
        return Err(Error::Usage("--threads must be at least 1".into()));
    }
    // A prepared scene holds the scene as loaded: its meshes are not parsed again.
    let (mut scene, prepared_file) = match &args.prepared {
        Some(path) => {
            let (scene, file) = PreparedFile::open(path, &args.scene)?;
            (scene, Some((path, file)))
        }
        None => (Scene::load(&args.scene)?, None),
    };
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    apply_size(&mut scene, args.width, args.height, args.spp)?;
    scene.check_resources()?;
    let load_seconds = start.elapsed().as_secs_f64();
    let (settings, integrator) = settings(&scene, args)?;
    let method = integrator.method();
    let seed = args.seed.unwrap_or(scene.seed);
    scene.seed = seed;

    // The scene's files are hashed for the EXR's record of what made it (a prepared scene's
    // were, when it was opened); a PNG or a sparse file records nothing.
    let fingerprint = match &prepared_file {
        Some((_, file)) => Some(file.header().fingerprint.clone()),
        None if out_ext == "exr" => Some(Fingerprint::of(&scene)?),
        None => None,
    };
    // A tile: its rows dealt in blocks that hold whole regions of the method's shared work.
    let block = tile_block(&integrator);
    let tile = args
        .tile
        .map(|tile| Tiling::new(tile.count, block, scene.film.height).map(|t| (t, tile)))
        .transpose()?;
    let selection = selection(args, tile);
    // Validate the selection before the (possibly long) light conversion.
    let pixel_count = selection
        .pixels(scene.film.width, scene.film.height, seed)?
        .len();

    let tag = fingerprint.as_ref().map(|f| {
        RenderTag::new(
            f.hex(),
            settings_words(&integrator, seed, scene.film.spp),
            args.tile.map(|t| (t, block)),
        )
    });
    if args.skip_existing
        && let Some(tag) = &tag
        && let Some(why) = complete(&args.output, tag, selection, &scene)
    {
        if !args.quiet {
            eprintln!("{}: {why}; left as it is", args.output.display());
        }
        return Ok(());
    }

    let threads = args.threads.unwrap_or(0);
    let prepared = match prepared_file {
        Some((path, file)) => file.into_prepared(path, scene, threads)?,
        None => Prepared::new(scene, threads)?,
    };
    // Built here so that their time is not counted as render time.
    if method.uses_trees() {
        prepared.trees();
    }
    if matches!(method, Method::Power | Method::Swz94 | Method::Donikian06) {
        prepared.power();
    }
    let options = RenderOptions {
        integrator,
        seed,
        threads,
        selection,
        tracing: if args.no_batch {
            Tracing::Single
        } else {
            args.packet.unwrap_or_default()
        },
    };
    let progress = Progress::new(!args.quiet, &args.output, pixel_count);
    let output = render_observed(&prepared, &options, &|n| progress.advance(n))?;
    progress.finish();
    prepared.rays.check_queries()?;

    write_outputs(args, &out_ext, tag.as_ref(), tile, &output)?;

    let stats = stats(&prepared, &output, &settings, &options, load_seconds, start);
    if let Some(path) = &args.stats {
        let json =
            serde_json::to_string_pretty(&stats).map_err(|e| Error::Internal(e.to_string()))?;
        std::fs::write(path, json + "\n")
            .map_err(|e| Error::Internal(format!("{}: cannot write: {e}", path.display())))?;
    }
    if !args.quiet {
        eprintln!(
            "{}: {} px, {} lights, {:.1} shadow rays per eye ray, render {:.2} s, total {:.2} s",
            args.output.display(),
            stats.pixels,
            prepared.lights.len(),
            stats.shadow_rays_per_eye_ray,
            stats.seconds.render,
            stats.seconds.total
        );
    }
    Ok(())
}

/// Checks every output path before the scene is even read, so that no render is lost to a
/// typo in a path, and the flags that need an image or an EXR; returns the output's extension.
fn check_outputs(args: &RenderArgs) -> Result<String> {
    let out_ext = extension(&args.output);
    if args.pixels.is_some() {
        if out_ext == "exr" || out_ext == "png" {
            return Err(Error::Usage(format!(
                "--pixels writes a sparse pixel file, not an image: name it something like {}",
                args.output.with_extension("sparse").display()
            )));
        }
        if args.png.is_some() {
            return Err(Error::Usage(
                "--png needs an image; --pixels renders scattered pixels".into(),
            ));
        }
    } else if out_ext != "exr" && out_ext != "png" {
        return Err(Error::Usage(format!(
            "{}: output must end in .exr or .png",
            args.output.display()
        )));
    }
    if (args.tile.is_some() || args.skip_existing) && out_ext != "exr" {
        return Err(Error::Usage(format!(
            "{}: --tile and --skip-existing write an EXR: name the output .exr",
            args.output.display()
        )));
    }
    if args.pixels.is_some() && !args.aov.is_empty() {
        return Err(Error::Usage(
            "--aov needs an image; --pixels renders scattered pixels".into(),
        ));
    }
    let aov_paths = args.aov.iter().map(|(_, p)| p);
    for path in std::iter::once(&args.output)
        .chain(&args.png)
        .chain(&args.stats)
        .chain(aov_paths)
    {
        check_writable(path)?;
    }
    Ok(out_ext)
}

/// The scene's settings with the flags over them, checked once, here; and the integrator
/// they name.
fn settings(scene: &Scene, args: &RenderArgs) -> Result<(Settings, MethodSettings)> {
    let mut settings = scene.settings.clone();
    settings.method = args.method.unwrap_or(settings.method);
    settings.threshold.flag(args.threshold);
    settings.max_cut.flag(args.max_cut.map(i64::from));
    settings.samples.flag(args.samples.map(i64::from));
    settings.ward_fraction.flag(args.ward_fraction);
    settings.spacing.flag(args.spacing.map(i64::from));
    let integrator = settings.resolve()?;
    Ok((settings, integrator))
}

/// The pixels `--pixels`, `--crop` or `tile` (`--tile`, of its tiling) select (the whole
/// frame without them).
fn selection(args: &RenderArgs, tile: Option<(Tiling, Tile)>) -> Selection {
    match (args.pixels, args.crop, tile) {
        (Some(n), _, _) => Selection::Subset(n),
        (None, Some([x0, y0, x1, y1]), _) => Selection::Crop { x0, y0, x1, y1 },
        (None, None, Some((tiling, tile))) => Selection::Tile { tiling, tile },
        (None, None, None) => Selection::Full,
    }
}

/// Writes the rendered pixels (EXR with its tag, PNG, or a sparse file), the `--png` preview
/// and the `--aov` pictures (of a tile, over its image's window: its rows in place, the
/// others' 0).
fn write_outputs(
    args: &RenderArgs,
    out_ext: &str,
    tag: Option<&RenderTag>,
    tile: Option<(Tiling, Tile)>,
    output: &RenderOutput,
) -> Result<()> {
    match &output.pixels {
        Pixels::Image(image) => {
            if out_ext == "png" {
                write_png(&args.output, image, args.exposure)?;
            } else {
                let entries = tag.map(RenderTag::entries).unwrap_or_default();
                write_exr_tagged(&args.output, image, &entries)?;
            }
            if let Some(png) = &args.png {
                write_png(png, image, args.exposure)?;
            }
        }
        Pixels::Samples(samples) => write_sparse(&args.output, samples)?,
    }

    for (aov, path) in &args.aov {
        match (aov, &output.pixels) {
            (Aov::CutSize, Pixels::Image(image)) => {
                let cut_sizes = in_window(&output.cut_sizes, image.width, tile);
                let at_max_cut = in_window(&output.at_max_cut, image.width, tile);
                let top = cut_sizes.iter().copied().fold(10.0f32, f32::max);
                // Pixels whose cut stopped at max_cut are red: there the threshold was not met.
                let marks = Marks {
                    pixels: &at_max_cut,
                    label: "at max cut",
                };
                write_false_color_marked(
                    path,
                    image.width,
                    image.height,
                    &cut_sizes,
                    Some(marks),
                    Scale::Log { min: 1.0, max: top },
                    "cut size",
                )?;
            }
            (_, Pixels::Samples(_)) => {
                unreachable!("--aov with --pixels is refused before rendering")
            }
        }
    }

    Ok(())
}

/// Per-pixel values of a render (in the order of its pixels) over its image: for a tile,
/// spread over its window ([`Tiling::spread`]); else as they are.
fn in_window<T: Copy + Default>(
    values: &[T],
    width: usize,
    tile: Option<(Tiling, Tile)>,
) -> Vec<T> {
    match tile {
        Some((tiling, tile)) => tiling.spread(tile, values, width),
        None => values.to_vec(),
    }
}

/// What the render did, as `--stats` writes it.
fn stats(
    prepared: &Prepared,
    output: &RenderOutput,
    settings: &Settings,
    options: &RenderOptions,
    load_seconds: f64,
    start: Instant,
) -> RenderStats {
    let (method, seed) = (options.integrator.method(), options.seed);
    let film = prepared.scene.film;
    let c = output.counters;
    RenderStats {
        method: method.name().into(),
        width: film.width,
        height: film.height,
        spp: film.spp,
        pixels: match &output.pixels {
            Pixels::Image(i) => i.pixels.len(),
            Pixels::Samples(s) => s.pixels.len(),
        },
        threads: output.threads,
        seed,
        // Checked by `resolve` above.
        threshold: settings.threshold.value,
        max_cut: settings.max_cut.value as u32,
        samples: settings.samples.value as u32,
        ward_fraction: settings.ward_fraction.value,
        spacing: settings.spacing.value as u32,
        embree: crate::embree::EMBREE_MAJOR,
        triangles: prepared.scene.geometry.triangles.len(),
        lights: prepared.lights.counts(),
        light_sources: prepared.origins.counts(),
        indirect: IndirectReport {
            made: prepared.indirect,
            clamped_fraction: c.clamped_luminance
                / (c.clamped_luminance + c.reflected_luminance).max(f64::MIN_POSITIVE),
        },
        trees: prepared.tree_sizes(),
        eye_rays: c.eye_rays,
        shadow_rays: c.shadow_rays,
        shadow_rays_per_eye_ray: c.shadow_rays as f64 / c.eye_rays.max(1) as f64,
        shadow_rays_per_second: c.shadow_rays as f64 / output.seconds.max(1e-9),
        tracing: prepared.rays.resolve(options.tracing).to_string(),
        shadow_rays_per_call: c.shadow_rays as f64 / output.occlusion_calls.max(1) as f64,
        avg_cut_size: c.cut_nodes as f64 / c.cuts.max(1) as f64,
        max_cut_size: c.max_cut,
        fraction_at_max_cut: c.at_max_cut as f64 / c.cuts.max(1) as f64,
        nodes_visited_per_eye_ray: c.nodes_visited as f64 / c.eye_rays.max(1) as f64,
        gather_points_per_pixel: c.shading_points as f64 / c.pixels.max(1) as f64,
        shadow_rays_per_pixel: c.shadow_rays as f64 / c.pixels.max(1) as f64,
        nodes_visited_per_pixel: c.nodes_visited as f64 / c.pixels.max(1) as f64,
        image_samples: c.image_samples,
        interpolated_fraction: c.interpolated as f64 / c.shading_points.max(1) as f64,
        seconds: Seconds {
            load: load_seconds,
            lights: prepared.lights_seconds,
            tree: prepared.tree_seconds(),
            bvh: prepared.bvh_seconds,
            render: output.seconds,
            shadow_rays: output.shadow_ray_seconds,
            total: start.elapsed().as_secs_f64(),
        },
    }
}

/// The record's `settings`: everything but the scene's files and the frame that the pixels
/// depend on (the method's own settings only, so that a flag the method ignores does not
/// keep tiles apart). The Embree version is in it: its intersections may differ in the
/// last bits.
fn settings_words(integrator: &MethodSettings, seed: u64, spp: u32) -> String {
    let method = match *integrator {
        MethodSettings::Brute => "method=brute".to_string(),
        MethodSettings::Lightcuts(c) => format!(
            "method=lightcuts threshold={} max_cut={}",
            c.threshold, c.max_cut
        ),
        MethodSettings::Mdlc(c) => {
            format!(
                "method=mdlc threshold={} max_cut={}",
                c.threshold, c.max_cut
            )
        }
        MethodSettings::Power { samples } => format!("method=power samples={samples}"),
        MethodSettings::LightBvh { samples } => format!("method=light-bvh samples={samples}"),
        MethodSettings::Ward91 { fraction } => format!("method=ward91 ward_fraction={fraction}"),
        MethodSettings::Swz94 { samples } => format!("method=swz94 samples={samples}"),
        MethodSettings::Fernandez02 { samples } => format!("method=fernandez02 samples={samples}"),
        MethodSettings::Donikian06 { samples } => format!("method=donikian06 samples={samples}"),
        MethodSettings::Reconstruction { cut, spacing } => format!(
            "method=reconstruction threshold={} max_cut={} spacing={spacing}",
            cut.threshold, cut.max_cut
        ),
    };
    format!(
        "{method} seed={seed} spp={spp} embree={}",
        crate::embree::EMBREE_MAJOR
    )
}

/// Why the EXR at `path` is already this render's output (`tag` over `selection` of
/// `scene`'s frame), or `None` if it is not there, unreadable, or of another render.
fn complete(path: &Path, tag: &RenderTag, selection: Selection, scene: &Scene) -> Option<String> {
    if !path.exists() {
        return None;
    }
    let why_not = |why: String| {
        eprintln!("{}: {why}; rendering it again", path.display());
        None
    };
    let (image, entries) = match read_exr_tagged(path) {
        Ok(read) => read,
        Err(e) => return why_not(format!("unreadable ({e})")),
    };
    let Some(found) = entries.and_then(|e| RenderTag::parse(&e).ok()) else {
        return why_not("not a lightcuts render's EXR".into());
    };
    if &found != tag {
        return why_not("made by another render (other scene, settings or tile)".into());
    }
    let (w, h) = (scene.film.width as usize, scene.film.height as usize);
    let window = match selection {
        Selection::Crop { x0, y0, x1, y1 } => (
            x0 as usize,
            y0 as usize,
            (x1 - x0) as usize,
            (y1 - y0) as usize,
        ),
        Selection::Tile { tiling, tile } => {
            let (y0, y1) = tiling.window(tile);
            (0, y0 as usize, w, (y1 - y0) as usize)
        }
        _ => (0, 0, w, h),
    };
    if (image.frame_width, image.frame_height) != (w, h)
        || (image.x0, image.y0, image.width, image.height) != window
    {
        return why_not("of another frame size or region".into());
    }
    Some("complete".into())
}

/// `--width`, `--height` and `--spp` over the scene's `[film]`.
pub(super) fn apply_size(
    scene: &mut Scene,
    width: Option<u32>,
    height: Option<u32>,
    spp: Option<u32>,
) -> Result<()> {
    let film = &mut scene.film;
    let aspect = film.width as f64 / film.height as f64;
    match (width, height) {
        (Some(w), Some(h)) => (film.width, film.height) = (w, h),
        (Some(w), None) => {
            (film.width, film.height) = (w, (w as f64 / aspect).round().max(1.0) as u32)
        }
        (None, Some(h)) => {
            (film.width, film.height) = ((h as f64 * aspect).round().max(1.0) as u32, h)
        }
        (None, None) => {}
    }
    if let Some(spp) = spp {
        film.spp = spp;
    }
    if film.width == 0 || film.height == 0 || film.spp == 0 {
        return Err(Error::Usage(
            "--width, --height and --spp must be at least 1".into(),
        ));
    }
    Ok(())
}
