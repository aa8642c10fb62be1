//! `lightcuts compare REFERENCE TEST`.

use std::path::PathBuf;

use clap::Args;

use super::values::finite_f64;
use crate::error::{Error, Result};
use crate::image::{
    Scale, check_writable, compare, read_exr, read_samples, relative_errors, write_false_color,
};

/// Arguments of `lightcuts compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// The reference: an EXR image or a sparse pixel file (`render --pixels`).
    pub reference: PathBuf,
    /// The image to judge, covering every pixel of the reference.
    pub test: PathBuf,
    /// Relative error above which a pixel counts as over.
    #[arg(long, default_value_t = 0.02, value_parser = finite_f64)]
    pub threshold: f64,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write the per-pixel relative error in false colour (log scale, 1e-4 to 1) here; the
    /// reference must be an image (not a sparse pixel file).
    #[arg(long, value_name = "FILE.png")]
    pub heatmap: Option<PathBuf>,
}

/// Runs `compare`.
pub fn run(args: &CompareArgs) -> Result<()> {
    if !(args.threshold >= 0.0 && args.threshold.is_finite()) {
        return Err(Error::Usage(format!(
            "--threshold {} must be a finite non-negative number",
            args.threshold
        )));
    }
    let reference = read_samples(&args.reference)?;
    let test = read_samples(&args.test)?;
    if let Some(path) = &args.heatmap {
        check_writable(path)?;
    }
    let c = compare(&reference, &test, args.threshold).map_err(|m| Error::file(&args.test, m))?;
    if let Some(path) = &args.heatmap {
        let image = read_exr(&args.reference)
            .map_err(|_| Error::Usage("--heatmap needs an EXR reference image".into()))?;
        let errors = relative_errors(&reference, &test).map_err(|m| Error::file(&args.test, m))?;
        let values: Vec<f32> = errors.iter().map(|&e| e as f32).collect();
        write_false_color(
            path,
            image.width,
            image.height,
            &values,
            Scale::Log {
                min: 1e-4,
                max: 1.0,
            },
            "relative error",
        )?;
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&c).map_err(|e| Error::Internal(e.to_string()))?
        );
    } else {
        println!("pixels compared:        {}", c.pixels);
        println!("relative RMSE:          {:.6}", c.relative_rmse);
        println!("mean relative error:    {:.6}", c.mean_relative_error);
        println!("max relative error:     {:.6}", c.max_relative_error);
        println!(
            "over {:<5}:             {:.4}%",
            c.threshold,
            100.0 * c.fraction_over_threshold
        );
        println!("luminance floor:        {:.3e}", c.luminance_floor);
    }
    Ok(())
}
