//! The exact reference integrator: the sum over every point light of M * G * V * I, one
//! shadow ray for each light whose unoccluded contribution is not exactly zero. The shadow
//! rays of a shading point go to Embree in batches, which share their origin.

use std::cell::RefCell;

use glam::Vec3;

use super::Counters;
use super::integrator::Integrator;
use super::shading::{LightTerm, ShadingPoint};
use crate::embree::{self, ShadowRay};
use crate::lights::LightSet;

/// Brute force over all lights.
pub struct Brute<'a> {
    /// The lights.
    pub lights: &'a LightSet,
    /// Answers the shadow rays.
    pub rays: &'a embree::Scene,
}

/// Shadow rays per batch: large enough to amortise the call, small enough to stay in cache.
const BATCH: usize = 1024;

/// A thread's pending contributions and their shadow rays.
#[derive(Default)]
struct Batch {
    values: Vec<Vec3>,
    rays: Vec<ShadowRay>,
    blocked: Vec<bool>,
}

thread_local! {
    static PENDING: RefCell<Batch> = RefCell::new(Batch::default());
}

impl Batch {
    /// Traces the pending rays and adds the visible contributions to `sum`, in light order.
    fn flush(&mut self, scene: &embree::Scene, sum: &mut Vec3) {
        self.blocked.resize(self.rays.len(), false);
        scene.occluded_batch(&self.rays, &mut self.blocked);
        for (value, &blocked) in self.values.iter().zip(&self.blocked) {
            if !blocked {
                *sum += *value;
            }
        }
        self.values.clear();
        self.rays.clear();
    }
}

impl Integrator for Brute<'_> {
    fn radiance(&self, sp: &ShadingPoint, counters: &mut Counters) -> Vec3 {
        let n = self.lights.len() as u64;
        counters.record_cut(n, n);
        PENDING.with_borrow_mut(|batch| {
            let mut sum = Vec3::ZERO;
            let mut add = |term: LightTerm, intensity: Vec3, batch: &mut Batch| {
                if let Some((mg, ray)) = term {
                    counters.shadow_rays += 1;
                    batch.values.push(mg * intensity);
                    batch.rays.push(ray);
                    if batch.rays.len() == BATCH {
                        batch.flush(self.rays, &mut sum);
                    }
                }
            };
            for l in &self.lights.omni {
                add(sp.omni(l), l.intensity, batch);
            }
            for l in &self.lights.oriented {
                add(sp.oriented(l), l.intensity, batch);
            }
            for l in &self.lights.directional {
                add(sp.directional(l), l.intensity, batch);
            }
            batch.flush(self.rays, &mut sum);
            sum
        })
    }
}
