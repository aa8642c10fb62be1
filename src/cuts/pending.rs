//! What the lightcut and the product cut share of their batches: the representatives'
//! shadow rays, traced in batches, each deciding the estimate of at most one member of the
//! cut (its owner: a refined member's representative passes to at most one child, since
//! the children split the parent's lights or gather points), and the heap key that orders
//! members by bound.

use glam::Vec3;

use crate::embree::ShadowRay;

/// A member's ray when its representative's M * G is exactly zero: no shadow ray.
pub const NO_RAY: u32 = u32::MAX;
/// A member's ray when its representative is known to be visible without one (a
/// reconstruction cut's interpolated visibility).
pub const KNOWN_VISIBLE: u32 = u32::MAX - 1;
/// A member's ray when its representative is known to be blocked without one: its shadow
/// ray would pass through none of the scene's portals.
pub const KNOWN_BLOCKED: u32 = u32::MAX - 2;

/// Whether `ray` names a shadow ray (not [`NO_RAY`], [`KNOWN_VISIBLE`] or [`KNOWN_BLOCKED`]).
fn is_ray(ray: u32) -> bool {
    ray < KNOWN_BLOCKED
}

/// The shadow rays of a cut's representatives, in the order they were asked for.
#[derive(Default)]
pub struct PendingRays {
    rays: Vec<ShadowRay>,
    /// Whether each traced ray is blocked: `rays[..blocked.len()]` are traced, the rest
    /// pending.
    blocked: Vec<bool>,
    /// The member whose estimate each ray decides, or [`NO_RAY`].
    owners: Vec<u32>,
    /// A batch's rays that still have an owner, when some do not.
    batch: Vec<ShadowRay>,
    /// Their answers.
    batch_blocked: Vec<bool>,
}

impl PendingRays {
    /// Empties it for a new cut.
    pub fn clear(&mut self) {
        self.rays.clear();
        self.blocked.clear();
        self.owners.clear();
    }

    /// Adds the ray of member `owner`'s new representative; returns its index.
    pub fn push(&mut self, ray: ShadowRay, owner: u32) -> u32 {
        self.rays.push(ray);
        self.owners.push(owner);
        self.rays.len() as u32 - 1
    }

    /// Member `owner` (a refined member's child) keeps ray `ray` (or [`NO_RAY`],
    /// [`KNOWN_VISIBLE`] or [`KNOWN_BLOCKED`]).
    pub fn hand_over(&mut self, ray: u32, owner: u32) {
        if is_ray(ray) {
            self.owners[ray as usize] = owner;
        }
    }

    /// The member owning `ray` was refined: no member owns it until a child takes it over.
    pub fn release(&mut self, ray: u32) {
        self.hand_over(ray, NO_RAY);
    }

    /// A member's estimate given `estimate`, its estimate if visible: 0 when its ray is
    /// known to be blocked or it has none, and as if visible while its ray is pending (an
    /// upper estimate) or when it is known visible.
    pub fn value(&self, ray: u32, estimate: Vec3) -> Vec3 {
        match self.blocked.get(ray as usize) {
            _ if ray == NO_RAY || ray == KNOWN_BLOCKED => Vec3::ZERO,
            _ if ray == KNOWN_VISIBLE => estimate,
            Some(true) => Vec3::ZERO,
            _ => estimate,
        }
    }

    /// Whether `ray` is a shadow ray not yet traced.
    pub fn pending(&self, ray: u32) -> bool {
        is_ray(ray) && ray as usize >= self.blocked.len()
    }

    /// Whether `ray` was traced and found unblocked, or is known visible.
    pub fn visible(&self, ray: u32) -> bool {
        ray == KNOWN_VISIBLE || (is_ray(ray) && !self.blocked[ray as usize])
    }

    /// Traces the pending rays that still decide a member's estimate as one batch with
    /// `trace`, calling `blocked(owner)` for the owner of each ray found blocked (whose
    /// estimate was counted as visible); `false` if nothing was pending.
    ///
    /// A pending ray whose member was refined before the batch, its representative kept by
    /// neither child, decides nothing and is not traced (the sequential algorithm would have
    /// traced it, for an estimate that the refinement then took away); its answer stays
    /// "unblocked", which nothing reads.
    pub fn trace(
        &mut self,
        trace: &mut impl FnMut(&[ShadowRay], &mut [bool]),
        mut blocked: impl FnMut(u32),
    ) -> bool {
        let traced = self.blocked.len();
        if traced == self.rays.len() {
            return false;
        }
        self.blocked.resize(self.rays.len(), false);
        if self.owners[traced..].contains(&NO_RAY) {
            self.batch.clear();
            for (ray, &owner) in self.rays[traced..].iter().zip(&self.owners[traced..]) {
                if owner != NO_RAY {
                    self.batch.push(*ray);
                }
            }
            self.batch_blocked.clear();
            self.batch_blocked.resize(self.batch.len(), false);
            if !self.batch.is_empty() {
                trace(&self.batch, &mut self.batch_blocked);
            }
            let mut answers = self.batch_blocked.iter();
            for ray in traced..self.rays.len() {
                if self.owners[ray] != NO_RAY {
                    self.blocked[ray] = *answers.next().expect("one answer per owned ray");
                }
            }
        } else {
            trace(&self.rays[traced..], &mut self.blocked[traced..]);
        }
        for ray in traced..self.rays.len() {
            if self.blocked[ray] && self.owners[ray] != NO_RAY {
                blocked(self.owners[ray]);
            }
        }
        true
    }
}

/// A heap key ordering members by bound (largest first; a bound is positive, so its bits
/// order as it does), ties broken by the order members were made in (earliest first), so
/// that a cut never depends on the heap's internals. The low 32 bits name the member.
pub fn heap_key(bound: f32, slot: u32) -> u64 {
    ((bound.to_bits() as u64) << 32) | (u32::MAX - slot) as u64
}

/// The bound of a [`heap_key`].
pub fn heap_bound(key: u64) -> f32 {
    f32::from_bits((key >> 32) as u32)
}

/// The member a [`heap_key`] names.
pub fn heap_slot(key: u64) -> u32 {
    u32::MAX - key as u32
}
