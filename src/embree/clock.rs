//! A cheap clock for the time spent inside Embree's occlusion calls (`seconds.shadow_rays`):
//! read around every call, it must cost far less than a shadow ray. On x86-64 it is the
//! time-stamp counter (a few nanoseconds; constant-rate on every CPU this project targets),
//! converted to seconds by the caller against the wall clock over the same span; elsewhere,
//! nanoseconds of the monotonic clock.

/// The clock's current reading, in ticks of an unspecified constant rate.
#[cfg(target_arch = "x86_64")]
pub fn ticks() -> u64 {
    // SAFETY: RDTSC has no preconditions and touches no memory; every x86-64 CPU has it.
    unsafe { core::arch::x86_64::_rdtsc() }
}

/// The clock's current reading, in nanoseconds since the first reading.
#[cfg(not(target_arch = "x86_64"))]
pub fn ticks() -> u64 {
    use std::sync::OnceLock;
    use std::time::Instant;
    static START: OnceLock<Instant> = OnceLock::new();
    START.get_or_init(Instant::now).elapsed().as_nanos() as u64
}

use std::cell::Cell;

thread_local! {
    /// This thread's ticks inside occlusion calls, and the number of calls (batches).
    static SPENT: Cell<OcclusionTime> = const { Cell::new(OcclusionTime { ticks: 0, calls: 0 }) };
}

/// Time spent inside Embree's occlusion calls by one thread since it started.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OcclusionTime {
    /// Clock ticks (see [`ticks`]).
    pub ticks: u64,
    /// Occlusion calls: one per shadow ray traced alone, one per batch.
    pub calls: u64,
}

impl OcclusionTime {
    /// This thread's totals so far.
    pub fn now() -> OcclusionTime {
        SPENT.get()
    }

    /// What was spent since `earlier` (a reading of the same thread).
    pub fn since(self, earlier: OcclusionTime) -> OcclusionTime {
        OcclusionTime {
            ticks: self.ticks.wrapping_sub(earlier.ticks),
            calls: self.calls - earlier.calls,
        }
    }
}

/// Runs the occlusion call `f`, adding its time to this thread's total.
pub(super) fn timed<R>(f: impl FnOnce() -> R) -> R {
    let start = ticks();
    let r = f();
    let spent = ticks().wrapping_sub(start);
    SPENT.with(|s| {
        let t = s.get();
        s.set(OcclusionTime {
            ticks: t.ticks.wrapping_add(spent),
            calls: t.calls + 1,
        })
    });
    r
}
