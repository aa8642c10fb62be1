//! Every light as point lights (notes section 1): the three types and the conversions that
//! produce them.

mod area;
mod environment;
mod indirect;
mod point;
mod sampler;
mod sky;

pub use area::area_lights;
pub use environment::{Environment, LatLong, Partition};
pub use indirect::{
    IndirectSettings, IndirectStats, Origins, Source, SourceCounts, instant_radiosity,
};
pub use point::{DirectionalLight, LightCounts, LightKind, LightSet, OmniLight, OrientedLight};
pub use sampler::{LightSampler, PowerDistribution, SampledLight};
pub use sky::{Sky, TURBIDITY_RANGE};
