//! `lightcuts generate NAME -o DIR [--scale F]`.

use std::path::PathBuf;

use clap::Args;

use crate::error::Result;
use crate::generate::generate;

/// Arguments of `lightcuts generate`.
#[derive(Debug, Args)]
pub struct GenerateArgs {
    /// The scene: kitchen, tableau or grand-central.
    pub name: String,
    /// The folder to write NAME.obj, NAME.mtl, scene.toml (and environment.exr) into;
    /// created if missing.
    #[arg(short, long, value_name = "DIR")]
    pub output: PathBuf,
    /// Multiplies the triangle and light counts (0 < F <= 10): 0.001 for a tiny test scene.
    #[arg(
        long,
        value_name = "F",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    pub scale: f64,
}

/// Runs `generate`, printing its one-line summary to stderr.
pub fn run(args: &GenerateArgs) -> Result<()> {
    let summary = generate(&args.name, &args.output, args.scale)?;
    eprintln!("{summary}");
    Ok(())
}
