//! Every light as point lights (notes section 1): the conversions that produce the three types
//! (the types themselves, which the scene file's `[[light]]` uses too, are in `scene`).

mod area;
mod environment;
mod indirect;
mod sampler;

/// The point-light types and the maps lights are converted from, where the scene defines
/// them, under the names the conversions' users know.
pub use crate::scene::{
    DirectionalLight, Environment, IndirectSettings, LatLong, LightCounts, LightKind, LightSet,
    OmniLight, OrientedLight, PerType, Sky, TURBIDITY_RANGE,
};
pub use area::{area_lights, area_lights_moving};
pub use environment::Partition;
pub use indirect::{IndirectStats, Origins, Source, SourceCounts, instant_radiosity};
pub use sampler::{LightSampler, PowerDistribution, SampledLight};
