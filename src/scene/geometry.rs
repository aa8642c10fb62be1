//! All triangles of a scene in one set of arrays (the same order Embree sees them in).

use glam::{Vec2, Vec3};

use crate::math::Aabb;

/// The scene's triangles.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Geometry {
    /// Vertex positions.
    #[serde(with = "crate::flat")]
    pub positions: Vec<Vec3>,
    /// Texture coordinates, one per vertex.
    #[serde(with = "crate::flat")]
    pub uvs: Vec<Vec2>,
    /// Counter-clockwise triangles (front side by the right-hand rule).
    #[serde(with = "crate::flat::compact")]
    pub triangles: Vec<[u32; 3]>,
    /// Each triangle's index into `Scene::materials`.
    #[serde(with = "crate::flat::compact")]
    pub triangle_materials: Vec<u32>,
    /// Empty in a static scene; else each vertex's displacement over the shutter, scene
    /// units: vertex i is at `positions[i]` at shutter open and moves linearly to
    /// `positions[i] + motion[i]` at close (zero for the vertices of static meshes).
    #[serde(with = "crate::flat")]
    pub motion: Vec<Vec3>,
}

impl Geometry {
    /// The box around every vertex over the whole shutter (`Aabb::EMPTY` without
    /// vertices).
    pub fn bounds(&self) -> Aabb {
        let closing = self
            .motion
            .iter()
            .zip(&self.positions)
            .map(|(d, p)| *p + *d);
        self.positions
            .iter()
            .copied()
            .chain(closing)
            .fold(Aabb::EMPTY, |b, p| b.union(Aabb::point(p)))
    }

    /// Whether any triangle moves during the shutter.
    pub fn moves(&self) -> bool {
        self.motion.iter().any(|d| *d != Vec3::ZERO)
    }

    /// Radius of the sphere around the vertices' box (half its diagonal; 0 without
    /// vertices), scene units: where a directional light's flux is counted.
    pub fn bounding_radius(&self) -> f32 {
        0.5 * self.bounds().diagonal_squared().sqrt()
    }

    fn corners(&self, tri: usize) -> [Vec3; 3] {
        self.triangles[tri].map(|i| self.positions[i as usize])
    }

    /// `(v1 - v0) x (v2 - v0)`: twice the area, along the front normal.
    pub fn scaled_normal(&self, tri: usize) -> Vec3 {
        let [a, b, c] = self.corners(tri);
        (b - a).cross(c - a)
    }

    /// Area, scene units squared.
    pub fn area(&self, tri: usize) -> f32 {
        0.5 * self.scaled_normal(tri).length()
    }

    /// The point with barycentric weights `b1`, `b2` of the second and third vertex.
    pub fn point(&self, tri: usize, b1: f32, b2: f32) -> Vec3 {
        self.interpolate(&self.positions, tri, b1, b2)
    }

    /// `per_vertex` (one value per vertex) interpolated over triangle `tri` at barycentrics
    /// `b1`, `b2`.
    fn interpolate<T>(&self, per_vertex: &[T], tri: usize, b1: f32, b2: f32) -> T
    where
        T: Copy + std::ops::Mul<f32, Output = T> + std::ops::Add<Output = T>,
    {
        let [a, b, c] = self.triangles[tri].map(|i| per_vertex[i as usize]);
        a * (1.0 - b1 - b2) + b * b1 + c * b2
    }

    /// The displacement over the shutter of the point at barycentrics `b1`, `b2` of
    /// triangle `tri` (zero in a static scene): vertices moving linearly carry every point
    /// of their triangle linearly, by the interpolated displacement.
    pub fn motion_at(&self, tri: usize, b1: f32, b2: f32) -> Vec3 {
        if self.motion.is_empty() {
            return Vec3::ZERO;
        }
        self.interpolate(&self.motion, tri, b1, b2)
    }

    /// The interpolated texture coordinate at barycentrics `b1`, `b2`.
    pub fn uv(&self, tri: usize, b1: f32, b2: f32) -> Vec2 {
        self.interpolate(&self.uvs, tri, b1, b2)
    }
}
