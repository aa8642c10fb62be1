//! lightcuts: a many-light renderer after Walter et al., "Lightcuts: a scalable approach to
//! illumination" (SIGGRAPH 2005), with Intel Embree answering the rays.
//!
//! The pipeline, one module each: [`scene`] (parse and load), [`lights`] (every light as point
//! lights), [`lighttree`] and [`gather`] (the trees over lights and over a pixel's gather
//! points), [`cuts`] (bounds and cut selection), [`render`] (integrators over image tiles), [`image`] (EXR, PNG, comparison), with
//! [`embree`] the only place that touches the ray tracer, [`generate`] the benchmark scenes,
//! and [`cli`] the command line.

#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod cli;
pub mod color;
pub mod cuts;
pub mod embree;
pub mod error;
pub mod flat;
pub mod gather;
pub mod generate;
pub mod image;
pub mod lights;
pub mod lighttree;
pub mod limits;
pub mod math;
pub mod render;
pub mod report;
pub mod sampling;
pub mod scene;

pub use error::{Error, Result};
