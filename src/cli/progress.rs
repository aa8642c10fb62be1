//! Progress of a render on stderr.

use std::io::IsTerminal;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// Progress on stderr: a bar on a terminal; elsewhere (a batch job's log) a line at every
/// tenth of the pixels after the first second, with the time so far and the time left at
/// that rate.
pub enum Progress {
    /// Nothing shown (`--quiet`).
    Hidden,
    /// A bar, on a terminal.
    Bar(indicatif::ProgressBar),
    /// Lines in a log.
    Lines {
        /// The output's path, naming the render in the log.
        name: String,
        /// Pixels in the render.
        total: u64,
        /// Pixels done.
        done: AtomicU64,
        /// Tenths of the pixels done, printed.
        tenths: AtomicU64,
        /// When the render started.
        start: Instant,
    },
}

impl Progress {
    /// The progress of rendering `total` pixels into `output`, shown if `wanted`.
    pub fn new(wanted: bool, output: &Path, total: usize) -> Progress {
        if !wanted {
            return Progress::Hidden;
        }
        if !std::io::stderr().is_terminal() {
            return Progress::Lines {
                name: output.display().to_string(),
                total: total as u64,
                done: AtomicU64::new(0),
                tenths: AtomicU64::new(0),
                start: Instant::now(),
            };
        }
        let bar = indicatif::ProgressBar::new(total as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{bar:40} {percent:>3}% {pos}/{len} px, {elapsed} elapsed, ETA {eta}",
        ) {
            bar.set_style(style);
        }
        Progress::Bar(bar)
    }

    /// `n` more pixels done (called from the rendering threads).
    pub fn advance(&self, n: u64) {
        match self {
            Progress::Hidden => {}
            Progress::Bar(bar) => bar.inc(n),
            Progress::Lines {
                name,
                total,
                done,
                tenths,
                start,
            } => {
                let done = done.fetch_add(n, Ordering::Relaxed) + n;
                let reached = done * 10 / (*total).max(1);
                // Only the thread that moves the count past a tenth prints it, and not in
                // the first second: a quick render's log stays one line.
                let elapsed = start.elapsed().as_secs_f64();
                if tenths.fetch_max(reached, Ordering::Relaxed) < reached && elapsed >= 1.0 {
                    let left = elapsed * (*total - done.min(*total)) as f64 / done as f64;
                    eprintln!(
                        "{name}: {:>3}% {done}/{total} px, {elapsed:.1} s elapsed, {left:.1} s left",
                        reached * 10
                    );
                }
            }
        }
    }

    /// The render is done: the bar goes.
    pub fn finish(&self) {
        if let Progress::Bar(bar) = self {
            bar.finish_and_clear();
        }
    }
}
