//! Shadow rays in packets: `rtcOccluded4/8/16` with a valid mask, the form of batched
//! occlusion query that both Embree 3 and Embree 4 have (Embree 4 dropped the ray streams).
//! A packet's rays are traced together through the BVH, which pays when they go the same
//! way: the shadow rays of one shading point share their origin.

use super::clock;
use super::ray::ShadowRay;
use super::scene::{Scene, raw_ray};
use super::sys;

/// Scenes of at most this many triangles trace [`Tracing::Auto`] batches in packets of 8,
/// larger ones one ray at a time. Lightcuts' batches go from one point to clusters all over
/// the scene, and Embree traverses packets of such divergent rays slower than single rays
/// except in a tiny BVH: packets halve the Embree time of the 32-triangle Cornell box, are
/// even at 1,800 triangles and 10% to 70% slower from 13,000 triangles up (docs/benchmarks.md,
/// "Shadow-ray batches").
pub const AUTO_PACKET_TRIANGLES: usize = 4096;

/// How a batch of shadow rays goes to Embree.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Tracing {
    /// Packets of 8 in scenes of at most [`AUTO_PACKET_TRIANGLES`] triangles, single rays in
    /// larger ones: the faster of the two on every scene measured.
    #[default]
    Auto,
    /// One `rtcOccluded1` per ray (`--no-batch`).
    Single,
    /// Packets of 4 rays.
    Packet4,
    /// Packets of 8 rays.
    Packet8,
    /// Packets of 16 rays.
    Packet16,
}

impl Tracing {
    /// Every way but [`Tracing::Auto`], narrowest first.
    pub const ALL: [Tracing; 4] = [
        Tracing::Single,
        Tracing::Packet4,
        Tracing::Packet8,
        Tracing::Packet16,
    ];

    /// Rays per Embree call (`Auto`: at most).
    pub fn width(self) -> usize {
        match self {
            Tracing::Single => 1,
            Tracing::Auto => 8,
            Tracing::Packet4 => 4,
            Tracing::Packet8 => 8,
            Tracing::Packet16 => 16,
        }
    }

    /// The way that traces `width` rays per call, if there is one (never `Auto`).
    pub fn of_width(width: usize) -> Option<Tracing> {
        Tracing::ALL.into_iter().find(|t| t.width() == width)
    }
}

impl std::fmt::Display for Tracing {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        match self {
            Tracing::Single => write!(f, "single"),
            Tracing::Auto => write!(f, "auto"),
            t => write!(f, "packets of {}", t.width()),
        }
    }
}

/// Embree's valid mask: -1 for a lane to trace, 0 for one to skip, aligned as the packet.
#[repr(C, align(64))]
struct Valid<const N: usize>([i32; N]);

/// Fills a packet struct from up to its width of rays, traces it, and writes the answers.
macro_rules! packet {
    ($name:ident, $width:expr, $packet:ident, $call:ident) => {
        fn $name(scene: &Scene, rays: &[ShadowRay], blocked: &mut [bool]) {
            debug_assert!(rays.len() <= $width && rays.len() == blocked.len());
            let mut packet = sys::$packet::default();
            let mut valid = Valid([0i32; $width]);
            for (lane, ray) in rays.iter().enumerate() {
                let raw = raw_ray(ray.origin, ray.dir, ray.tfar, ray.time);
                packet.org_x[lane] = raw.org_x;
                packet.org_y[lane] = raw.org_y;
                packet.org_z[lane] = raw.org_z;
                packet.tnear[lane] = raw.tnear;
                packet.dir_x[lane] = raw.dir_x;
                packet.dir_y[lane] = raw.dir_y;
                packet.dir_z[lane] = raw.dir_z;
                packet.time[lane] = raw.time;
                packet.tfar[lane] = raw.tfar;
                packet.mask[lane] = raw.mask;
                packet.id[lane] = raw.id;
                packet.flags[lane] = raw.flags;
                // A ray of no length (a light at the surface point) is never occluded.
                valid.0[lane] = if ray.is_empty() { 0 } else { -1 };
            }
            #[cfg(not(embree4))]
            {
                let mut context = super::scene::intersect_context();
                context.flags = sys::RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
                // SAFETY: a committed scene; `valid` and `packet` are initialised and aligned
                // as Embree requires (bindgen carries the packet's alignment, `Valid` is
                // 64-byte aligned), alive for the call; lanes past `rays.len()` are invalid.
                unsafe { sys::$call(valid.0.as_ptr(), scene.raw, &mut context, &mut packet) };
            }
            #[cfg(embree4)]
            {
                // SAFETY: as above; null arguments mean Embree's defaults.
                unsafe {
                    sys::$call(
                        valid.0.as_ptr(),
                        scene.raw,
                        &mut packet,
                        std::ptr::null_mut(),
                    )
                };
            }
            for (lane, out) in blocked.iter_mut().enumerate() {
                // Embree marks an occluded ray by setting tfar to -inf.
                let tfar = packet.tfar[lane];
                *out = valid.0[lane] != 0 && (tfar.is_nan() || tfar < 0.0);
            }
        }
    };
}

packet!(occluded4, 4, RTCRay4, rtcOccluded4);
packet!(occluded8, 8, RTCRay8, rtcOccluded8);
packet!(occluded16, 16, RTCRay16, rtcOccluded16);

impl Scene {
    /// What `tracing` means in this scene: [`Tracing::Auto`] resolved by its size.
    pub fn resolve(&self, tracing: Tracing) -> Tracing {
        match tracing {
            Tracing::Auto if self.triangles <= AUTO_PACKET_TRIANGLES => Tracing::Packet8,
            Tracing::Auto => Tracing::Single,
            t => t,
        }
    }

    /// Tests a batch of shadow rays the way `tracing` says; `blocked[i]` is set to whether
    /// `rays[i]` is occluded. Every way gives the same answers (the same watertight
    /// ray-triangle test in every kernel; tested below and in `tests/batches.rs`).
    ///
    /// # Panics
    /// If the two slices differ in length (a bug in the caller, never input).
    pub fn occluded_by(&self, tracing: Tracing, rays: &[ShadowRay], blocked: &mut [bool]) {
        assert_eq!(rays.len(), blocked.len(), "one answer per shadow ray");
        clock::timed(|| self.occluded_untimed_by(tracing, rays, blocked));
    }

    /// [`Scene::occluded_by`], its time not counted.
    fn occluded_untimed_by(&self, tracing: Tracing, rays: &[ShadowRay], blocked: &mut [bool]) {
        let tracing = self.resolve(tracing);
        let packet: fn(&Scene, &[ShadowRay], &mut [bool]) = match tracing {
            Tracing::Auto => unreachable!("resolved above"),
            Tracing::Single => {
                for (ray, out) in rays.iter().zip(blocked.iter_mut()) {
                    *out = self.occluded_untimed(ray);
                }
                return;
            }
            Tracing::Packet4 => occluded4,
            Tracing::Packet8 => occluded8,
            Tracing::Packet16 => occluded16,
        };
        let width = tracing.width();
        for (rays, blocked) in rays.chunks(width).zip(blocked.chunks_mut(width)) {
            packet(self, rays, blocked);
        }
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use glam::Vec3;

    use super::*;
    use crate::embree::Device;
    use crate::sampling::{Rng, Stream};

    /// Every way of tracing answers as single rays do, on rays that graze triangle edges
    /// and vertices, rays of no length and batches that do not fill their last packet.
    #[test]
    fn packets_answer_as_single_rays() {
        let device = Arc::new(Device::new(1).unwrap());
        // A 4 x 4 grid of unit squares in z = 0, two triangles each: shared edges and
        // vertices at integer coordinates.
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        for j in 0..5 {
            for i in 0..5 {
                positions.push(Vec3::new(i as f32, j as f32, 0.0));
            }
        }
        for j in 0..4u32 {
            for i in 0..4u32 {
                let v = j * 5 + i;
                if (i + j) % 3 != 2 {
                    triangles.push([v, v + 1, v + 6]);
                    triangles.push([v, v + 6, v + 5]);
                }
            }
        }
        let scene = Scene::new(device, &positions, &triangles, &[]).unwrap();
        let mut rng = Rng::new(3, Stream::Camera, &[0x9a]);
        let mut rays = Vec::new();
        for k in 0..1001 {
            // Half the rays aim at grid lines (edges and vertices), the rest anywhere.
            let mut f = |snap: bool| {
                let x = rng.next_f32() * 5.0 - 0.5;
                if snap { x.round() } else { x }
            };
            let target = Vec3::new(f(k % 2 == 0), f(k % 4 == 0), -1.0);
            let from = Vec3::new(f(false), f(false), 2.0);
            rays.push(if k % 97 == 0 {
                ShadowRay::to_point(from, Vec3::Z, from)
            } else {
                ShadowRay::to_point(from, Vec3::Z, target)
            });
        }
        let mut single = vec![false; rays.len()];
        scene.occluded_by(Tracing::Single, &rays, &mut single);
        assert!(single.iter().any(|&b| b) && single.iter().any(|&b| !b));
        for tracing in Tracing::ALL {
            let mut answers = vec![true; rays.len()];
            scene.occluded_by(tracing, &rays, &mut answers);
            assert_eq!(answers, single, "{tracing:?}");
        }
    }
}
