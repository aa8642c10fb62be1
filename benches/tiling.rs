//! How evenly `render --tile I/N` shares a frame's work among its tiles: the whole frame is
//! rendered twice, each row's time summed from its pixels' clocks, and each way of dealing the
//! rows is weighed by those rows. A tile's share is its rows' time against 1/N of the frame's:
//! the slowest tile of a job array is the largest share.
//!
//!     cargo bench --bench tiling -- SCENE.toml SCENE.prep [--tiles N]
//!
//! `SCENE.prep` is `lightcuts prepare SCENE.toml -o SCENE.prep` (its eye rays per pixel are
//! the renders'). The ways: `render --tile`'s interleaved blocks of 1 row (what the methods
//! that render pixel by pixel get) and of 2 to 16 rows (the region methods' blocks), against
//! bands of whole rows, even and cut at equal work by the second render's own rows (the best
//! an estimate of each row's work could do). Each is weighed by both renders: the spread
//! between the two is the clock's.

use std::path::PathBuf;
use std::time::Instant;

use lightcuts::image::{Tile, Tiling};
use lightcuts::render::{Prepared, PreparedFile, RenderOptions, Selection, render};
use lightcuts::scene::MethodSettings;

fn main() {
    let mut args = std::env::args().skip(1).filter(|a| a != "--bench");
    let (mut scene, mut prep, mut tiles) = (None, None, 8u32);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--tiles" => tiles = args.next().and_then(|v| v.parse().ok()).expect("--tiles N"),
            _ if scene.is_none() => scene = Some(PathBuf::from(a)),
            _ => prep = Some(PathBuf::from(a)),
        }
    }
    let (Some(scene_path), Some(prep_path)) = (scene, prep) else {
        eprintln!("usage: cargo bench --bench tiling -- SCENE.toml SCENE.prep [--tiles N]");
        std::process::exit(2);
    };
    let (scene, file) = PreparedFile::open(&prep_path, &scene_path).expect("a prepared scene");
    let prepared = file
        .into_prepared(&prep_path, scene, 0)
        .expect("the prepared scene");
    let integrator = prepared
        .scene
        .settings
        .resolve()
        .expect("the scene's method");
    let h = prepared.scene.film.height;

    // Each row's time in whole-frame renders.
    let truths: Vec<Vec<f64>> = (0..2)
        .map(|k| {
            let start = Instant::now();
            let rows = row_seconds(&prepared, integrator);
            eprintln!(
                "whole frame {}: {:.1} s",
                k + 1,
                start.elapsed().as_secs_f64()
            );
            rows
        })
        .collect();

    println!(
        "| rows of a tile | tiles' shares of 1/{tiles} (render 1) | largest (render 1 / render 2) |"
    );
    println!("|---|---|---:|");
    let report = |name: &str, owner: &dyn Fn(u32) -> u32| {
        let shares: Vec<Vec<f64>> = truths.iter().map(|t| shares(tiles, owner, t)).collect();
        let largest = |s: &[f64]| s.iter().copied().fold(0.0, f64::max);
        println!(
            "| {name} | {} | {:.3} / {:.3} |",
            shares[0]
                .iter()
                .map(|s| format!("{s:.3}"))
                .collect::<Vec<_>>()
                .join(", "),
            largest(&shares[0]),
            largest(&shares[1]),
        );
    };
    for block in [1, 2, 4, 8, 16] {
        let Ok(tiling) = Tiling::new(tiles, block, h) else {
            continue;
        };
        let owner = |y: u32| {
            (1..=tiles)
                .find(|&index| {
                    tiling.owns(
                        Tile {
                            index,
                            count: tiles,
                        },
                        y,
                    )
                })
                .expect("every row has a tile")
        };
        report(&format!("interleaved blocks of {block}"), &owner);
    }
    let even = |y: u32| (y as u64 * tiles as u64 / h as u64) as u32 + 1;
    report("even bands", &even);
    let cuts = equal_work_cuts(tiles, &truths[1]);
    let by_work = |y: u32| cuts.partition_point(|&c| c <= y) as u32;
    report("bands at equal work by render 2", &by_work);
}

/// Each row's seconds (its pixels' clocks summed) in a render of the whole frame.
fn row_seconds(prepared: &Prepared, integrator: MethodSettings) -> Vec<f64> {
    let (w, h) = (prepared.scene.film.width, prepared.scene.film.height);
    let options = RenderOptions {
        seed: prepared.scene.seed,
        ..RenderOptions::new(integrator, Selection::Full)
    };
    let out = render(prepared, &options).expect("the render");
    let mut rows = vec![0.0f64; h as usize];
    // The frame's pixels are in row-major order.
    for (i, &s) in out.pixel_seconds.iter().enumerate() {
        rows[i / w as usize] += s as f64;
    }
    rows
}

/// The first row of each of `n` bands of about equal work by `rows` (the row boundary
/// nearest each k / n of the whole), starting with 0.
fn equal_work_cuts(n: u32, rows: &[f64]) -> Vec<u32> {
    let total: f64 = rows.iter().sum();
    let mut above = 0.0;
    let mut cuts = vec![0];
    for (y, &r) in rows.iter().enumerate() {
        let goal = total * cuts.len() as f64 / n as f64;
        if cuts.len() < n as usize && above + r / 2.0 >= goal && y > 0 {
            cuts.push(y as u32);
        }
        above += r;
    }
    cuts
}

/// Each tile's seconds in `truth` (row y is tile `owner(y)`'s), against 1/N of the whole.
fn shares(n: u32, owner: &dyn Fn(u32) -> u32, truth: &[f64]) -> Vec<f64> {
    let total: f64 = truth.iter().sum();
    let mut sums = vec![0.0; n as usize];
    for (y, &t) in truth.iter().enumerate() {
        sums[owner(y as u32) as usize - 1] += t;
    }
    sums.iter().map(|s| s / (total / n as f64)).collect()
}
