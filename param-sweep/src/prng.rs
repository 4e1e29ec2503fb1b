//! [`SplitMix64`], the pseudo-random generator of Monte Carlo sweeps.

/// The increment of SplitMix64's state (2⁶⁴/φ, odd).
const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// SplitMix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number generators",
/// OOPSLA 2014; the reference C code is Vigna's `splitmix64.c`): the state advances by a
/// fixed odd constant and each output is a bijective mix of the state. Only wrapping integer
/// arithmetic, so the sequence is the same on every machine; the n-th output can be computed
/// directly ([`SplitMix64::nth`]), which lets every parameter set of a sweep be drawn on its
/// own.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SplitMix64 {
    seed: u64,
}

impl SplitMix64 {
    /// The generator seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        Self { seed }
    }

    /// The n-th output (0-based): the state after n + 1 increments, mixed.
    pub fn nth(&self, n: u64) -> u64 {
        let mut z = self
            .seed
            .wrapping_add(n.wrapping_add(1).wrapping_mul(GAMMA));
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// The n-th output as a double in [0, 1): its top 53 bits times 2⁻⁵³ (exact).
    pub fn nth_unit(&self, n: u64) -> f64 {
        (self.nth(n) >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_reference_sequence() {
        // The first outputs of Vigna's splitmix64.c for the seed 1234567 (also computed with
        // Python's arbitrary-precision integers, masking to 64 bits).
        let rng = SplitMix64::new(1_234_567);
        assert_eq!(rng.nth(0), 6_457_827_717_110_365_317);
        assert_eq!(rng.nth(1), 3_203_168_211_198_807_973);
        assert_eq!(rng.nth(2), 9_817_491_932_198_370_423);
    }

    #[test]
    fn unit_values_lie_in_the_half_open_interval_and_look_uniform() {
        let rng = SplitMix64::new(42);
        let n = 100_000;
        let mut sum = 0.0;
        let mut bins = [0usize; 10];
        for i in 0..n {
            let u = rng.nth_unit(i);
            assert!((0.0..1.0).contains(&u), "{u}");
            sum += u;
            bins[(u * 10.0) as usize] += 1;
        }
        // Mean of n uniforms: standard deviation sqrt(1/12/n) ≈ 9e-4; 5 sigma.
        assert!(
            (sum / n as f64 - 0.5).abs() < 5.0 * 9.2e-4,
            "{}",
            sum / n as f64
        );
        // Each bin: binomial(n, 0.1), sd = sqrt(n 0.1 0.9) ≈ 95; 5 sigma.
        for b in bins {
            assert!((b as f64 - 10_000.0).abs() < 475.0, "{bins:?}");
        }
    }
}
