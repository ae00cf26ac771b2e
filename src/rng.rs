//! A small, fully specified pseudo-random generator, so that the same seed
//! gives the same numbers on every machine, thread count and dependency version.
//!
//! SplitMix64 (Steele, Lea & Flood, "Fast splittable pseudorandom number
//! generators", OOPSLA 2014) for the bits, and the Box–Muller transform for
//! normal deviates. The streams are ours and pinned by tests; the generator
//! also implements `rand_core` 0.9's [`RngCore`] and [`SeedableRng`] so that
//! code written for the `rand` ecosystem can draw from it (the same bits:
//! `next_u64` is the stream, `next_u32` its upper half, `seed_from_u64(s)` is
//! [`SplitMix64::new`]`(s)`).

use rand_core::{RngCore, SeedableRng, impls};

/// SplitMix64 generator with a Box–Muller normal sampler.
#[derive(Debug, Clone)]
pub struct SplitMix64 {
    state: u64,
    spare_normal: Option<f64>,
}

impl SplitMix64 {
    /// A generator started from `seed`.
    pub fn new(seed: u64) -> Self {
        Self {
            state: seed,
            spare_normal: None,
        }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform deviate in the open interval (0, 1).
    pub fn uniform(&mut self) -> f64 {
        // 53 random bits, shifted by half a unit so that 0 is never returned.
        ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// A standard normal deviate (Box–Muller; the second deviate of each pair is kept).
    pub fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare_normal.take() {
            return z;
        }
        let u1 = self.uniform();
        let u2 = self.uniform();
        let r = (-2.0 * u1.ln()).sqrt();
        let a = std::f64::consts::TAU * u2;
        self.spare_normal = Some(r * a.sin());
        r * a.cos()
    }
}

impl RngCore for SplitMix64 {
    /// The upper 32 bits of the next 64 (SplitMix64's better half).
    fn next_u32(&mut self) -> u32 {
        (SplitMix64::next_u64(self) >> 32) as u32
    }

    fn next_u64(&mut self) -> u64 {
        SplitMix64::next_u64(self)
    }

    /// Little-endian bytes of successive `next_u64` values.
    fn fill_bytes(&mut self, dst: &mut [u8]) {
        impls::fill_bytes_via_next(self, dst)
    }
}

impl SeedableRng for SplitMix64 {
    /// The 64-bit state, little-endian.
    type Seed = [u8; 8];

    fn from_seed(seed: Self::Seed) -> Self {
        Self::new(u64::from_le_bytes(seed))
    }

    /// [`SplitMix64::new`]: the state is the seed (`rand_core`'s default
    /// would first scramble it, and give another stream).
    fn seed_from_u64(state: u64) -> Self {
        Self::new(state)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rand_core_traits_give_the_same_stream() {
        let mut a = SplitMix64::new(0);
        let mut b = <SplitMix64 as SeedableRng>::seed_from_u64(0);
        let mut c = SplitMix64::from_seed(0u64.to_le_bytes());
        // The published SplitMix64 outputs from seed 0, through the trait.
        assert_eq!(RngCore::next_u64(&mut b), 0xE220_A839_7B1D_CDAF);
        assert_eq!(RngCore::next_u32(&mut b), 0x6E78_9E6A);
        let mut bytes = [0u8; 12];
        c.fill_bytes(&mut bytes);
        assert_eq!(bytes[..8], 0xE220_A839_7B1D_CDAFu64.to_le_bytes());
        // Four bytes left: `next_u32`, the upper half of the second output.
        assert_eq!(bytes[8..], 0x6E78_9E6Au32.to_le_bytes());
        // The inherent methods are the same stream.
        assert_eq!(a.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(a.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(a.next_u64(), RngCore::next_u64(&mut b));
    }

    #[test]
    fn splitmix64_reference_outputs() {
        // Reference values of SplitMix64 from seed 0 (the published test vector
        // used by Vigna's xoshiro seeding code).
        let mut g = SplitMix64::new(0);
        assert_eq!(g.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(g.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(g.next_u64(), 0x06C4_5D18_8009_454F);
    }

    #[test]
    fn normal_deviates_have_unit_moments() {
        let mut g = SplitMix64::new(42);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| g.normal()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        // Standard errors: 1/sqrt(n) = 0.0022 for the mean, sqrt(2/n) = 0.0032 for the variance.
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.015, "variance {var}");
    }
}
