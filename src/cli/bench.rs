//! `lightcuts bench SCENE... [--pixels N] [--out DIR]`: the time-against-error report.

use std::path::PathBuf;

use clap::Args;

use super::values::{finite_f64, whole};
use crate::error::{Error, Result};
use crate::image::check_writable;
use crate::report::{BenchConfig, Setting, run_scene, write_json, write_markdown, write_plot};

/// Arguments of `lightcuts bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Scene files (TOML).
    #[arg(required = true)]
    pub scenes: Vec<PathBuf>,
    /// Seeded pixels brute force renders as the reference.
    #[arg(long, default_value_t = 1000, value_parser = whole::<usize>)]
    pub pixels: usize,
    /// Where report.md, report.json and one plot per scene go (created if missing).
    #[arg(long, default_value = "bench-out")]
    pub out: PathBuf,
    /// Full-frame runs per setting; the median is reported.
    #[arg(long, default_value_t = 3, value_parser = whole::<usize>)]
    pub runs: usize,
    /// Rendering threads (default: one per core).
    #[arg(long, value_parser = whole::<usize>)]
    pub threads: Option<usize>,
    /// Frame width, overriding the scenes' (with --height).
    #[arg(long, requires = "height", value_parser = whole::<u32>)]
    pub width: Option<u32>,
    /// Frame height, overriding the scenes' (with --width).
    #[arg(long, requires = "width", value_parser = whole::<u32>)]
    pub height: Option<u32>,
    /// Eye rays per pixel, overriding the scenes' `[film] spp` (the gather points of mdlc).
    #[arg(long, value_parser = whole::<u32>)]
    pub spp: Option<u32>,
    /// A setting whose full frame would take longer than this many seconds is timed on the
    /// reference pixels and scaled instead (marked in the report).
    #[arg(long, default_value_t = 120.0, value_parser = finite_f64)]
    pub max_seconds: f64,
}

/// Runs `lightcuts bench`.
pub fn run(args: &BenchArgs) -> Result<()> {
    if args.pixels == 0 || args.runs == 0 || args.threads == Some(0) {
        return Err(Error::Usage(
            "--pixels, --runs and --threads must be at least 1".into(),
        ));
    }
    if args.width == Some(0) || args.height == Some(0) || args.spp == Some(0) {
        return Err(Error::Usage(
            "--width, --height and --spp must be at least 1".into(),
        ));
    }
    if args.max_seconds.is_nan() || args.max_seconds <= 0.0 {
        return Err(Error::Usage("--max-seconds must be positive".into()));
    }
    std::fs::create_dir_all(&args.out)
        .map_err(|e| Error::file(&args.out, format!("cannot create the output folder: {e}")))?;
    let md = args.out.join("report.md");
    let json = args.out.join("report.json");
    check_writable(&md)?;
    check_writable(&json)?;
    let config = BenchConfig {
        pixels: args.pixels,
        runs: args.runs,
        threads: args.threads.unwrap_or(0),
        size: args.width.zip(args.height),
        spp: args.spp,
        max_seconds: args.max_seconds,
        settings: Setting::defaults(),
    };
    let mut reports = Vec::with_capacity(args.scenes.len());
    for scene in &args.scenes {
        let report = run_scene(scene, &config, |step| eprintln!("bench: {step}"))?;
        write_plot(&args.out.join(format!("{}.png", report.name)), &report)?;
        reports.push(report);
        // Written after every scene, so that a long run leaves what it has measured.
        write_markdown(&md, &reports)?;
        write_json(&json, &reports)?;
    }
    eprintln!("bench: wrote {} and {}", md.display(), json.display());
    Ok(())
}
