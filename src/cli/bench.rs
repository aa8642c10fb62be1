//! `lightcuts bench SCENE... [--pixels N] [--out DIR] [--methods M,...] [--update]`: the
//! time-against-error report, whole or in part; `lightcuts bench --rewrite` rewrites its
//! Markdown and plots from its JSON.

use std::path::{Path, PathBuf};

use clap::Args;

use super::values::{finite_f64, whole};
use crate::error::{Error, Result};
use crate::image::check_writable;
use crate::report::{
    BenchConfig, SceneReport, Setting, merge, read_json, run_scene, scene_name, today, write_json,
    write_markdown, write_plot,
};
use crate::scene::Method;

/// Arguments of `lightcuts bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Scene files (TOML).
    #[arg(required_unless_present = "rewrite")]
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
    /// reference pixels and scaled instead (marked * in the report); a first full-frame run
    /// longer than this is not repeated (marked "(1 run)").
    #[arg(long, default_value_t = 120.0, value_parser = finite_f64)]
    pub max_seconds: f64,
    /// A setting of swz94, fernandez02, donikian06 or reconstruction whose frame, predicted
    /// from a crop at its centre, would take longer than this many seconds is not run
    /// (marked "not run" in the report).
    #[arg(long, default_value_t = 1800.0, value_parser = finite_f64)]
    pub skip_seconds: f64,
    /// Only the settings of these methods (comma-separated or repeated); brute force's
    /// reference is always rendered.
    #[arg(long, value_delimiter = ',')]
    pub methods: Vec<String>,
    /// Update OUT/report.json instead of replacing it: the rows measured now replace theirs,
    /// the other rows and scenes stay.
    #[arg(long)]
    pub update: bool,
    /// Only rewrite OUT/report.md and the plots from OUT/report.json, rendering nothing.
    #[arg(long, conflicts_with_all = ["scenes", "update", "methods"])]
    pub rewrite: bool,
}

/// The settings of `names` (all of them when empty), in the defaults' order.
fn settings(names: &[String]) -> Result<Vec<Setting>> {
    let all = Setting::defaults();
    let mut methods = Vec::new();
    for name in names {
        let method = Method::from_name(name.trim()).map_err(Error::Usage)?;
        if !all.iter().any(|s| s.method == method) {
            return Err(Error::Usage(format!(
                "--methods {name}: brute force is the reference, rendered on every scene; the \
                 report's methods are {}",
                report_methods(&all).join(", ")
            )));
        }
        methods.push(method);
    }
    Ok(all
        .into_iter()
        .filter(|s| methods.is_empty() || methods.contains(&s.method))
        .collect())
}

/// The methods of `settings`, by name, in order.
fn report_methods(settings: &[Setting]) -> Vec<&'static str> {
    let mut names = Vec::new();
    for s in settings {
        if !names.contains(&s.method.name()) {
            names.push(s.method.name());
        }
    }
    names
}

/// Writes report.md and a plot per scene from `json`'s reports into `out`.
fn rewrite(out: &Path, json: &Path) -> Result<()> {
    let reports = read_json(json)?;
    for report in &reports {
        write_plot(&out.join(format!("{}.png", report.name)), report)?;
    }
    let md = out.join("report.md");
    write_markdown(&md, &reports)?;
    eprintln!("bench: wrote {} and the plots", md.display());
    Ok(())
}

/// Refuses an update whose reference pixels or frame size (when given) differ from those of a
/// scene in the report, before anything renders: their rows would not compare.
fn check_update(args: &BenchArgs, old: &[SceneReport]) -> Result<()> {
    for path in &args.scenes {
        let name = scene_name(path);
        let Some(o) = old.iter().find(|r| r.name == name) else {
            continue;
        };
        let size = args.width.zip(args.height).unwrap_or((o.width, o.height));
        if (o.pixels, o.width, o.height) != (args.pixels, size.0, size.1) {
            return Err(Error::Usage(format!(
                "cannot update {name}: the report has it at {} x {} with {} reference pixels \
                 (pass --pixels {} and --width/--height to match)",
                o.width, o.height, o.pixels, o.pixels
            )));
        }
    }
    Ok(())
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
    if args.skip_seconds.is_nan() || args.skip_seconds <= 0.0 {
        return Err(Error::Usage("--skip-seconds must be positive".into()));
    }
    let settings = settings(&args.methods)?;
    let json = args.out.join("report.json");
    if args.rewrite {
        return rewrite(&args.out, &json);
    }
    // Read before anything renders: a missing report is found in a second, not in an hour.
    let mut reports = if args.update {
        let old = read_json(&json)?;
        check_update(args, &old)?;
        old
    } else {
        Vec::new()
    };
    std::fs::create_dir_all(&args.out)
        .map_err(|e| Error::file(&args.out, format!("cannot create the output folder: {e}")))?;
    let md = args.out.join("report.md");
    check_writable(&md)?;
    check_writable(&json)?;
    let config = BenchConfig {
        pixels: args.pixels,
        runs: args.runs,
        threads: args.threads.unwrap_or(0),
        size: args.width.zip(args.height),
        spp: args.spp,
        max_seconds: args.max_seconds,
        skip_seconds: args.skip_seconds,
        measured: today(),
        settings,
    };
    for scene in &args.scenes {
        let report = run_scene(scene, &config, |step| eprintln!("bench: {step}"))?;
        let merged = merge(&mut reports, report, &Setting::defaults())?;
        write_plot(&args.out.join(format!("{}.png", merged.name)), merged)?;
        // Written after every scene, so that a long run leaves what it has measured.
        write_markdown(&md, &reports)?;
        write_json(&json, &reports)?;
    }
    eprintln!("bench: wrote {} and {}", md.display(), json.display());
    Ok(())
}
