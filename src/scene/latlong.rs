//! Lat-long maps: the texels, their loading from EXR, and the geometry of the conventions
//! of [`crate::scene::Environment`]'s module (directions, solid angles, the integral).

use std::f64::consts::{PI, TAU};
use std::path::Path;

use glam::{DVec3, Vec3};
use rayon::prelude::*;

use super::texels::Texels;
use crate::color::luminance;
use crate::error::{Error, Result};

/// A lat-long radiance map (linear RGB, W/(m^2 sr) per channel), in the conventions of the
/// module doc.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "Texels")]
pub struct LatLong {
    pub(crate) width: usize,
    pub(crate) height: usize,
    /// Row-major, rows top (+Y) first.
    pub(crate) texels: Vec<Vec3>,
}

/// The solid angle of one pixel of row `row` of a `width` x `height` map, steradians.
fn row_solid_angle(width: usize, height: usize, row: usize) -> f64 {
    // cos a - cos b = 2 sin((a + b) / 2) sin((b - a) / 2): the same value as the difference
    // of cosines, without its cancellation in the rows near the poles.
    let h = height as f64;
    TAU / width as f64 * 2.0 * (PI * (row as f64 + 0.5) / h).sin() * (PI / (2.0 * h)).sin()
}

impl TryFrom<Texels> for LatLong {
    type Error = String;

    fn try_from(t: Texels) -> std::result::Result<LatLong, String> {
        let t = t.checked("lat-long map")?;
        Ok(LatLong {
            width: t.width,
            height: t.height,
            texels: t.texels,
        })
    }
}

impl LatLong {
    /// A map of `width` x `height` texels, rows top first. Texels must be finite and
    /// non-negative ([`LatLong::load`] checks this for files).
    ///
    /// Panics if the map is empty or `texels` does not hold `width * height` texels: a
    /// programming error.
    pub fn new(width: usize, height: usize, texels: Vec<Vec3>) -> LatLong {
        assert!(
            width > 0 && height > 0 && texels.len() == width * height,
            "a {width} x {height} lat-long map needs {} texels, not {}",
            width * height,
            texels.len()
        );
        LatLong {
            width,
            height,
            texels,
        }
    }

    /// Reads an OpenEXR lat-long map: scanline or tiled, half or float, RGB or RGBA (alpha
    /// dropped), with or without mip levels (the top level is used).
    ///
    /// Errors, each naming the file: unreadable, truncated or not EXR; no pixels; not twice
    /// as wide as high; a negative, NaN or infinite texel (named by column and row).
    pub fn load(path: &Path) -> Result<LatLong> {
        let image = crate::image::read_exr(path)?;
        let (width, height) = (image.width, image.height);
        if width == 0 || height == 0 {
            return Err(Error::file(path, "environment map has no pixels"));
        }
        if width != 2 * height {
            return Err(Error::file(
                path,
                format!(
                    "not a lat-long map: {width} x {height}, a lat-long map is twice as wide as \
                     it is high"
                ),
            ));
        }
        if let Some(i) = image
            .pixels
            .iter()
            .position(|p| p.iter().any(|c| !(c.is_finite() && *c >= 0.0)))
        {
            let [r, g, b] = image.pixels[i];
            return Err(Error::file(
                path,
                format!(
                    "texel ({}, {}) is ({r}, {g}, {b}): radiance must be finite and not negative",
                    i % width,
                    i / width
                ),
            ));
        }
        Ok(LatLong::new(
            width,
            height,
            image.pixels.into_iter().map(Vec3::from_array).collect(),
        ))
    }

    /// Rasterises the radiance function `f` (of a unit map-space direction): each texel is
    /// the average of `f` over the pixel's solid angle, estimated with `samples_per_axis`^2
    /// points at the centres of a grid uniform in phi and in cos theta (so uniform in solid
    /// angle). Rows are computed in parallel; the result does not depend on the thread count.
    ///
    /// Panics if a size or `samples_per_axis` is zero.
    pub fn from_fn(
        width: usize,
        height: usize,
        samples_per_axis: u32,
        f: impl Fn(Vec3) -> Vec3 + Sync,
    ) -> LatLong {
        assert!(
            width > 0 && height > 0 && samples_per_axis > 0,
            "from_fn needs a non-empty map and at least one sample per axis"
        );
        let n = samples_per_axis as usize;
        // (sin phi, cos phi) of every sample column, all rows alike.
        let phis: Vec<(f64, f64)> = (0..width * n)
            .map(|s| (TAU * (s as f64 + 0.5) / (width * n) as f64).sin_cos())
            .collect();
        let mut texels = vec![Vec3::ZERO; width * height];
        texels
            .par_chunks_mut(width)
            .enumerate()
            .for_each(|(j, row)| {
                let top = (PI * j as f64 / height as f64).cos();
                let bottom = (PI * (j + 1) as f64 / height as f64).cos();
                for (i, texel) in row.iter_mut().enumerate() {
                    let mut sum = DVec3::ZERO;
                    for a in 0..n {
                        let cos_theta = top + (bottom - top) * (a as f64 + 0.5) / n as f64;
                        let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
                        for &(sin_phi, cos_phi) in &phis[i * n..(i + 1) * n] {
                            let dir =
                                DVec3::new(sin_theta * sin_phi, cos_theta, sin_theta * cos_phi);
                            sum += f(dir.as_vec3()).as_dvec3();
                        }
                    }
                    *texel = (sum / (n * n) as f64).as_vec3();
                }
            });
        LatLong::new(width, height, texels)
    }

    /// Columns.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Rows.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The radiance of pixel (`column`, `row`), W/(m^2 sr) per channel.
    pub fn texel(&self, column: usize, row: usize) -> Vec3 {
        self.texels[row * self.width + column]
    }

    /// The unit map-space direction at map coordinates (`u`, `v`).
    pub fn direction(u: f32, v: f32) -> Vec3 {
        let (sin_theta, cos_theta) = (std::f32::consts::PI * v).sin_cos();
        let (sin_phi, cos_phi) = (std::f32::consts::TAU * u).sin_cos();
        Vec3::new(sin_theta * sin_phi, cos_theta, sin_theta * cos_phi)
    }

    /// The map coordinates (u in [0, 1), v in [0, 1]) of a unit map-space direction; u = 0 at
    /// the poles.
    pub fn uv(dir: Vec3) -> (f32, f32) {
        let v = dir.y.clamp(-1.0, 1.0).acos() / std::f32::consts::PI;
        let mut u = dir.x.atan2(dir.z) / std::f32::consts::TAU;
        if u < 0.0 {
            u += 1.0;
        }
        // -tiny + 1 rounds to 1: that is the seam, u = 0.
        if u >= 1.0 {
            u = 0.0;
        }
        (u, v)
    }

    /// The solid angle of one pixel of `row`, steradians.
    pub fn solid_angle(&self, row: usize) -> f64 {
        row_solid_angle(self.width, self.height, row)
    }

    /// The sum over pixels of L dOmega per channel, W/m^2.
    pub fn integral(&self) -> [f64; 3] {
        let mut total = DVec3::ZERO;
        for (j, row) in self.texels.chunks_exact(self.width).enumerate() {
            let row_sum: DVec3 = row.iter().map(|l| l.as_dvec3()).sum();
            total += row_sum * self.solid_angle(j);
        }
        total.to_array()
    }

    /// The radiance toward unit map-space direction `dir`, bilinear between pixel centres,
    /// wrapping in u and clamped in v.
    pub fn radiance(&self, dir: Vec3) -> Vec3 {
        let (u, v) = LatLong::uv(dir);
        let x = u * self.width as f32 - 0.5;
        let y = v * self.height as f32 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let column = |c: f32| (c as i64).rem_euclid(self.width as i64) as usize;
        // Casting a negative float to usize gives 0: the top row's clamp.
        let row = |r: f32| (r as usize).min(self.height - 1);
        let (c0, c1) = (column(x0), column(x0 + 1.0));
        let (r0, r1) = (row(y0), row(y0 + 1.0));
        let top = self.texel(c0, r0).lerp(self.texel(c1, r0), fx);
        let bottom = self.texel(c0, r1).lerp(self.texel(c1, r1), fx);
        top.lerp(bottom, fy)
    }

    /// The luminance energy of every pixel, luminance(L) dOmega, row-major.
    pub(crate) fn luminance_energy(&self) -> Vec<f64> {
        let mut energy = Vec::with_capacity(self.texels.len());
        for (j, row) in self.texels.chunks_exact(self.width).enumerate() {
            let d_omega = self.solid_angle(j);
            energy.extend(row.iter().map(|&l| luminance(l) as f64 * d_omega));
        }
        energy
    }

    /// The unit direction toward the centre of pixel (`column`, `row`), f64.
    pub(crate) fn pixel_direction(&self, column: usize, row: usize) -> DVec3 {
        let u = (column as f64 + 0.5) / self.width as f64;
        let v = (row as f64 + 0.5) / self.height as f64;
        direction_f64(u, v)
    }
}

/// The unit direction at map coordinates (u, v), f64.
pub(crate) fn direction_f64(u: f64, v: f64) -> DVec3 {
    let (sin_theta, cos_theta) = (PI * v).sin_cos();
    let (sin_phi, cos_phi) = (TAU * u).sin_cos();
    DVec3::new(sin_theta * sin_phi, cos_theta, sin_theta * cos_phi)
}
