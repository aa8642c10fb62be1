//! A keyed random number generator: every random number in lightcuts comes from a seed and a
//! stable key (a pixel, a sample index, a light), never from the thread or the clock, so that
//! any pixel can be rendered alone and one thread gives the same bits as many.

/// Independent purposes random numbers serve; each is its own family of sequences.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    /// Sub-pixel positions of eye rays.
    Camera = 1,
    /// Placement of area-light samples.
    AreaLights = 2,
    /// The pixel subset of `--pixels`.
    PixelSubset = 3,
    /// Representatives of light-tree clusters.
    LightTree = 4,
    /// Importance sampling of environment-map pixels.
    Environment = 5,
    /// Light paths of instant radiosity.
    Indirect = 6,
    /// Lights drawn in proportion to power (the `power` integrator).
    PowerSampling = 7,
    /// Stochastic descents of the light trees (the `light-bvh` integrator).
    LightBvh = 8,
    /// Draws among the unimportant lights of a region (the `swz94` integrator).
    Unimportant = 9,
    /// The sample points that estimate each light's contribution over a region (`swz94`).
    Regions = 10,
    /// Variation (object placement, sizes, colours) in the scenes `lightcuts generate` writes.
    Generate = 11,
    /// Lens positions of eye rays (depth of field).
    Lens = 12,
    /// Representatives of a pixel's gather clusters (multidimensional lightcuts).
    GatherTree = 13,
    /// The sample points that classify each light's visibility over a region (`fernandez02`).
    Environments = 14,
    /// Light draws of the adaptive passes (`donikian06`).
    Adaptive = 15,
    /// Shutter times of eye rays (motion blur).
    Time = 16,
    /// Positions of scattering points along eye rays in a participating medium.
    Medium = 17,
}

/// SplitMix64 (Steele, Lea, Flood 2014): a fast generator whose output mixer also serves to
/// hash the key into the starting state.
#[derive(Clone, Debug)]
pub struct Rng {
    state: u64,
}

const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;

fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl Rng {
    /// The sequence for `key` (for example a pixel index and a sample index) of `stream`.
    pub fn new(seed: u64, stream: Stream, key: &[u64]) -> Rng {
        let mut state = mix(seed.wrapping_add(GOLDEN).wrapping_mul(GOLDEN) ^ stream as u64);
        for &k in key {
            state = mix(state ^ mix(k.wrapping_add(GOLDEN)));
        }
        Rng { state }
    }

    /// The next 64 uniformly distributed bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(GOLDEN);
        mix(self.state)
    }

    /// A uniform number in [0, 1) with 24 random bits (every f32 step of [0.5, 1)).
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 * (1.0 / (1u64 << 24) as f32)
    }

    /// A uniform number in [0, 1) with 53 random bits: for a number that is rescaled and
    /// reused over many decisions (a light-tree descent) without running out of bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A uniform integer in [0, n), n > 0 (Lemire's multiply-shift; bias below 2^-32 for
    /// the n this crate uses).
    pub fn below(&mut self, n: u64) -> u64 {
        ((self.next_u64() as u128 * n as u128) >> 64) as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_key_same_sequence_other_key_other_sequence() {
        let a: Vec<u64> = (0..4)
            .map(|_| 0)
            .scan(Rng::new(7, Stream::Camera, &[3, 1]), |r, _| {
                Some(r.next_u64())
            })
            .collect();
        let b: Vec<u64> = (0..4)
            .map(|_| 0)
            .scan(Rng::new(7, Stream::Camera, &[3, 1]), |r, _| {
                Some(r.next_u64())
            })
            .collect();
        let c: Vec<u64> = (0..4)
            .map(|_| 0)
            .scan(Rng::new(7, Stream::Camera, &[1, 3]), |r, _| {
                Some(r.next_u64())
            })
            .collect();
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_ne!(
            Rng::new(7, Stream::Camera, &[0]).next_u64(),
            Rng::new(7, Stream::AreaLights, &[0]).next_u64()
        );
    }

    #[test]
    fn floats_are_uniform_in_unit_interval() {
        let mut rng = Rng::new(1, Stream::Camera, &[]);
        let n = 100_000;
        let mut bins = [0u32; 10];
        for _ in 0..n {
            let x = rng.next_f32();
            assert!((0.0..1.0).contains(&x));
            bins[(x * 10.0) as usize] += 1;
        }
        // Each bin expects 10,000 with standard deviation ~95; 5 sigma.
        for b in bins {
            assert!((b as i64 - 10_000).abs() < 475, "bins {bins:?}");
        }
    }
}
