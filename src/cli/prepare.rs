//! `lightcuts prepare SCENE -o SCENE.prep`: the scene, its lights and light trees made once,
//! for the tiles of a render farm to read (`lightcuts render --prepared`), with a pilot of
//! each row's work for their bands.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;

use super::values::whole;
use crate::error::{Error, Result};
use crate::image::check_writable;
use crate::render::{AsWritten, Pilot, Prepared, write_prepared};
use crate::scene::{Fingerprint, Scene};

/// Arguments of `lightcuts prepare`.
#[derive(Debug, Args)]
pub struct PrepareArgs {
    /// The scene file (TOML).
    pub scene: PathBuf,
    /// The prepared scene to write (by convention SCENE.prep).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Eye rays per pixel of the renders that will read it, overriding `[film] spp`: the
    /// trees hold one representative set per eye ray (at most 64).
    #[arg(long, value_parser = whole::<u32>)]
    pub spp: Option<u32>,
    /// Width of the frame the tiles will render, overriding `[film] width`: the pilot that
    /// cuts their bands at equal work times this frame (a render of another size gets even
    /// bands); alone, the height follows the scene's aspect ratio.
    #[arg(long, value_parser = whole::<u32>)]
    pub width: Option<u32>,
    /// Height of the frame the tiles will render, overriding `[film] height` (see `--width`).
    #[arg(long, value_parser = whole::<u32>)]
    pub height: Option<u32>,
    /// Seed, overriding `[render] seed`: the renders must use the same.
    #[arg(long, value_parser = whole::<u64>)]
    pub seed: Option<u64>,
    /// Threads (default: one per core).
    #[arg(long, value_parser = whole::<usize>)]
    pub threads: Option<usize>,
    /// No summary line.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs `prepare`.
pub fn run(args: &PrepareArgs) -> Result<()> {
    let start = Instant::now();
    check_writable(&args.output)?;
    if args.threads == Some(0) {
        return Err(Error::Usage("--threads must be at least 1".into()));
    }
    let mut scene = Scene::load(&args.scene)?;
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    let written = AsWritten {
        film: scene.film,
        seed: scene.seed,
    };
    super::render::apply_size(&mut scene, args.width, args.height, args.spp)?;
    if let Some(seed) = args.seed {
        scene.seed = seed;
    }
    scene.check_resources()?;
    let fingerprint = Fingerprint::of(&scene)?;
    let threads = args.threads.unwrap_or(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Internal(format!("cannot start threads: {e}")))?;
    // The trees are built on rayon: in the pool, so that --threads bounds them too.
    let prepared = pool.install(|| -> Result<Prepared> {
        let prepared = Prepared::new(scene, threads)?;
        prepared.trees();
        Ok(prepared)
    })?;
    // The pilot of the method the scene names (a render that overrides it still gets bands,
    // cut for this one's work), where its pixels can be timed one by one: the region and
    // block methods render whole regions for any pixel of them.
    let pilot_start = Instant::now();
    let integrator = prepared.scene.settings.resolve()?;
    let method = integrator.method();
    let pilot = if !method.per_tile() && prepared.scene.unsupported(method).is_none() {
        Some(pool.install(|| Pilot::measure(&prepared, integrator, threads))?)
    } else {
        None
    };
    let pilot_seconds = pilot_start.elapsed().as_secs_f64();
    prepared.rays.check_queries()?;
    let has_pilot = pilot.is_some();
    write_prepared(&args.output, &prepared, &fingerprint, written, pilot)?;
    if !args.quiet {
        let bytes = std::fs::metadata(&args.output).map_or(0, |m| m.len());
        eprintln!(
            "{}: {} lights ({} VPLs), trees of {} nodes, {} sets; lights {:.2} s, trees {:.2} s, \
             {}, {:.1} MB, total {:.2} s; scene {}",
            args.output.display(),
            prepared.lights.len(),
            prepared.indirect.vpls,
            {
                let s = prepared.tree_sizes();
                s.omni + s.oriented + s.directional
            },
            prepared.tree_sizes().representative_sets,
            prepared.lights_seconds,
            prepared.tree_seconds(),
            if has_pilot {
                format!("pilot of each row's work {pilot_seconds:.2} s")
            } else {
                format!("no pilot ({}: tiles are even bands)", method.name())
            },
            bytes as f64 / 1e6,
            start.elapsed().as_secs_f64(),
            &fingerprint.hex()[..16],
        );
    }
    Ok(())
}
