//! The `lightcuts` command line: argument definitions and the commands, each in its own file.
//! `main.rs` only parses and maps errors to exit codes.

mod bench;
mod compare;
mod generate;
mod merge;
mod prepare;
mod progress;
mod render;
mod values;

use clap::{Parser, Subcommand};

pub use bench::BenchArgs;
pub use compare::CompareArgs;
pub use generate::GenerateArgs;
pub use merge::MergeArgs;
pub use prepare::PrepareArgs;
pub use render::RenderArgs;

use crate::error::Result;

/// lightcuts: a scalable many-light renderer (Walter et al., SIGGRAPH 2005).
#[derive(Debug, Parser)]
#[command(name = "lightcuts", version, about)]
pub struct Cli {
    /// The command.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Render a scene to EXR (or PNG), or a pixel subset to a sparse pixel file.
    #[command(allow_negative_numbers = true)]
    Render(RenderArgs),
    /// Make a scene's lights and light trees once, into a file that `render --prepared`
    /// reads instead of making them (the tiles of a render farm).
    Prepare(PrepareArgs),
    /// Join the tiles of one render (`render --tile I/N`) into the whole frame.
    Merge(MergeArgs),
    /// Compare an image with a reference: relative RMSE, mean and max relative error, and the
    /// fraction of pixels over a threshold.
    #[command(allow_negative_numbers = true)]
    Compare(CompareArgs),
    /// Time against error: each method and setting on each scene against brute force on
    /// seeded pixels; writes report.md, report.json and a plot per scene.
    #[command(allow_negative_numbers = true)]
    Bench(BenchArgs),
    /// Write a benchmark scene (OBJ + MTL + scene.toml) after the Lightcuts paper's: kitchen,
    /// tableau or grand-central, at a scale of its triangle and light counts.
    #[command(allow_negative_numbers = true)]
    Generate(GenerateArgs),
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Render(args) => render::run(&args),
        Command::Prepare(args) => prepare::run(&args),
        Command::Merge(args) => merge::run(&args),
        Command::Compare(args) => compare::run(&args),
        Command::Bench(args) => bench::run(&args),
        Command::Generate(args) => generate::run(&args),
    }
}
