//! Random numbers keyed by (seed, stream, key) and the warps that turn them into samples.

mod rng;
mod warp;

pub use rng::{Rng, Stream};
pub use warp::{
    radical_inverse, radical_inverse_base2, square_to_cosine_hemisphere, square_to_disk,
    square_to_sphere, square_to_triangle, to_frame,
};
