//! A grid of RGB texels as a prepared scene stores it, for the types that hold one
//! ([`Texture`](super::Texture), [`LatLong`](super::LatLong)): decoded through it, so that a
//! grid whose texels do not fill it is refused as it is read, never indexed.

use glam::Vec3;

/// `width` x `height` texels, rows top first: the fields of a texture or map, checked.
#[derive(serde::Deserialize)]
pub(crate) struct Texels {
    pub(crate) width: usize,
    pub(crate) height: usize,
    pub(crate) texels: Vec<Vec3>,
}

impl Texels {
    /// Itself if it is not empty and its texels fill it; else what is wrong, naming the grid
    /// as `what`.
    pub(crate) fn checked(self, what: &str) -> Result<Texels, String> {
        if self.width == 0
            || self.height == 0
            || self.width.checked_mul(self.height) != Some(self.texels.len())
        {
            return Err(format!(
                "a {} x {} {what} of {} texels",
                self.width,
                self.height,
                self.texels.len()
            ));
        }
        Ok(self)
    }
}
