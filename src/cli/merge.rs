//! `lightcuts merge -o OUT.exr TILE.exr...`: the tiles of one render (`render --tile I/N`)
//! back into the whole frame.

use std::path::PathBuf;

use clap::Args;

use crate::error::{Error, Result};
use crate::image::{RenderTag, check_writable, merge_tiles, read_exr_tagged, write_exr_tagged};

/// Arguments of `lightcuts merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The tiles, in any order.
    #[arg(required = true, value_name = "TILE.exr")]
    pub tiles: Vec<PathBuf>,
    /// The whole frame, an EXR.
    #[arg(short, long)]
    pub output: PathBuf,
    /// No summary line.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs `merge`.
pub fn run(args: &MergeArgs) -> Result<()> {
    let is_exr = args
        .output
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("exr"));
    if !is_exr {
        return Err(Error::Usage(format!(
            "{}: the merged frame is an EXR: name it .exr",
            args.output.display()
        )));
    }
    check_writable(&args.output)?;
    // Each tile is read when the merge comes to it and let go once its rows are copied.
    let (frame, tag) = merge_tiles(&args.tiles, |path| {
        let (image, entries) = read_exr_tagged(path)?;
        let entries = entries.ok_or_else(|| {
            Error::file(
                path,
                "not a lightcuts render: its header has no lightcuts record",
            )
        })?;
        let tag = RenderTag::parse(&entries).map_err(|why| Error::file(path, why))?;
        Ok((image, tag))
    })?;
    write_exr_tagged(&args.output, &frame, &tag.entries())?;
    if !args.quiet {
        eprintln!(
            "{}: {} tiles merged into {}x{}",
            args.output.display(),
            args.tiles.len(),
            frame.width,
            frame.height
        );
    }
    Ok(())
}
