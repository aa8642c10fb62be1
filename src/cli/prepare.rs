//! `lightcuts prepare SCENE -o SCENE.prep`: the scene, its lights and light trees made once,
//! for the tiles of a render farm to read (`lightcuts render --prepared`).

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;

use super::values::whole;
use crate::error::{Error, Result};
use crate::image::check_writable;
use crate::render::{AsWritten, Prepared, write_prepared};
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
    super::render::apply_size(&mut scene, None, None, args.spp)?;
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
    prepared.rays.check_queries()?;
    write_prepared(&args.output, &prepared, &fingerprint, written)?;
    if !args.quiet {
        let bytes = std::fs::metadata(&args.output).map_or(0, |m| m.len());
        eprintln!(
            "{}: {} lights ({} VPLs), trees of {} nodes, {} sets; lights {:.2} s, trees {:.2} s, \
             {:.1} MB, total {:.2} s; scene {}",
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
            bytes as f64 / 1e6,
            start.elapsed().as_secs_f64(),
            &fingerprint.hex()[..16],
        );
    }
    Ok(())
}
