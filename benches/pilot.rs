//! How well the pilot of `lightcuts prepare` predicts the work of the bands it cuts: the
//! whole frame is rendered (twice), each row's time summed from its pixels' clocks, and each
//! pilot's bands of N tiles are weighed by those rows. A band's share is its rows' time
//! against 1/N of the frame's: the slowest tile of a job array is the largest share.
//!
//!     cargo bench --bench pilot -- SCENE.toml SCENE.prep [--tiles N] [--pilots K]
//!
//! `SCENE.prep` is `lightcuts prepare SCENE.toml -o SCENE.prep` (its eye rays per pixel are
//! the renders'). Each pilot is drawn `K` times (default 2): the spread between two draws
//! of one pilot is its noise, the spread between the whole frame's two renders the clock's.
//! Pilots: the one `prepare` records (one pixel in 16 drawn by the seed), and whole rows
//! (one row in 16, the rows between taken from their nearest rendered rows).

use std::path::PathBuf;
use std::time::Instant;

use lightcuts::image::Bands;
use lightcuts::render::{Pilot, Prepared, PreparedFile, RenderOptions, Selection, render};
use lightcuts::scene::MethodSettings;

fn main() {
    let mut args = std::env::args().skip(1).filter(|a| a != "--bench");
    let (mut scene, mut prep, mut tiles, mut pilots) = (None, None, 8u32, 2usize);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--tiles" => tiles = args.next().and_then(|v| v.parse().ok()).expect("--tiles N"),
            "--pilots" => {
                pilots = args
                    .next()
                    .and_then(|v| v.parse().ok())
                    .expect("--pilots K")
            }
            _ if scene.is_none() => scene = Some(PathBuf::from(a)),
            _ => prep = Some(PathBuf::from(a)),
        }
    }
    let (Some(scene_path), Some(prep_path)) = (scene, prep) else {
        eprintln!(
            "usage: cargo bench --bench pilot -- SCENE.toml SCENE.prep [--tiles N] [--pilots K]"
        );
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

    // The truth: each row's time in whole-frame renders, as a tile renders its rows.
    let truths: Vec<Vec<f64>> = (0..2)
        .map(|k| {
            let start = Instant::now();
            let rows = rows_of_crop(&prepared, integrator, 0, h);
            eprintln!(
                "whole frame {}: {:.1} s",
                k + 1,
                start.elapsed().as_secs_f64()
            );
            rows
        })
        .collect();

    println!(
        "| pilot | draw | seconds | bands' shares of 1/{tiles} (render 1) | largest (render 1 / render 2) |"
    );
    println!("|---|---|---:|---|---:|");
    let report = |name: &str, draw: usize, seconds: f64, rows: &[f32]| {
        let bands = Bands::by_work(tiles, rows).expect("bands");
        let shares: Vec<Vec<f64>> = truths.iter().map(|t| shares(&bands, t)).collect();
        let largest = |s: &[f64]| s.iter().copied().fold(0.0, f64::max);
        println!(
            "| {name} | {draw} | {seconds:.1} | {} | {:.3} / {:.3} |",
            shares[0]
                .iter()
                .map(|s| format!("{s:.3}"))
                .collect::<Vec<_>>()
                .join(", "),
            largest(&shares[0]),
            largest(&shares[1]),
        );
    };
    // The truth as its own pilot: how far the clock's noise alone moves the bands.
    report("render 2 as the pilot", 1, 0.0, &to_f32(&truths[1]));
    let even: Vec<f32> = vec![1.0; h as usize];
    report("even bands", 1, 0.0, &even);
    for draw in 1..=pilots {
        let start = Instant::now();
        let pilot = Pilot::measure(&prepared, integrator, 0).expect("the pilot");
        report(
            "one pixel in 16 (prepare's)",
            draw,
            start.elapsed().as_secs_f64(),
            &pilot.rows,
        );
    }
    for draw in 1..=pilots {
        let start = Instant::now();
        let rows = whole_rows_pilot(&prepared, integrator, h);
        report("one row in 16", draw, start.elapsed().as_secs_f64(), &rows);
    }
}

/// Each row's seconds (its pixels' clocks summed) in a render of rows `y0..y1`, indexed
/// from row 0 of the frame (rows outside: 0).
fn rows_of_crop(prepared: &Prepared, integrator: MethodSettings, y0: u32, y1: u32) -> Vec<f64> {
    let (w, h) = (prepared.scene.film.width, prepared.scene.film.height);
    let options = RenderOptions {
        seed: prepared.scene.seed,
        ..RenderOptions::new(
            integrator,
            Selection::Crop {
                x0: 0,
                y0,
                x1: w,
                y1,
            },
        )
    };
    let out = render(prepared, &options).expect("the render");
    let mut rows = vec![0.0f64; h as usize];
    // A crop's pixels are in row-major order.
    for (i, &s) in out.pixel_seconds.iter().enumerate() {
        rows[y0 as usize + i / w as usize] += s as f64;
    }
    rows
}

/// One row in 16 rendered whole, each row's work that of the nearest rendered row.
fn whole_rows_pilot(prepared: &Prepared, integrator: MethodSettings, h: u32) -> Vec<f32> {
    let rendered: Vec<u32> = (8.min(h - 1)..h).step_by(16).collect();
    let mut rows = vec![0.0f32; h as usize];
    let times: Vec<f64> = rendered
        .iter()
        .map(|&y| rows_of_crop(prepared, integrator, y, y + 1)[y as usize])
        .collect();
    for (y, row) in rows.iter_mut().enumerate() {
        let nearest = rendered
            .iter()
            .enumerate()
            .min_by_key(|(_, r)| (**r as i64 - y as i64).abs())
            .map_or(0, |(i, _)| i);
        *row = times[nearest].max(1e-9) as f32;
    }
    rows
}

/// Each band's seconds in `truth`, against 1/N of the whole.
fn shares(bands: &Bands, truth: &[f64]) -> Vec<f64> {
    let n = bands.count();
    let total: f64 = truth.iter().sum();
    (1..=n)
        .map(|i| {
            let (y0, y1) = bands.rows(lightcuts::image::Tile { index: i, count: n });
            truth[y0 as usize..y1 as usize].iter().sum::<f64>() / (total / n as f64)
        })
        .collect()
}

fn to_f32(v: &[f64]) -> Vec<f32> {
    v.iter().map(|&x| x.max(1e-9) as f32).collect()
}
