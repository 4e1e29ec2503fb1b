//! [`MeasurementNoise`]: seeded zero-mean Gaussian noise on the measured q and q̇ that the
//! feedback and the learning law of an ILC experiment see, as a real robot's encoders and
//! velocity estimates give them. The plant's own outputs stay the truth the error measures
//! are computed from.
//!
//! Sample k of trial i, channel c (q_1..q_n, then q̇_1..q̇_n) draws its value from the outputs
//! 2m and 2m + 1 of a [`SplitMix64`] with m = (i · samples + k) · 2n + c, by the Box–Muller
//! transform: the noise of a trial depends only on the seed and the trial's number, so a
//! resumed run sees the same noise as an uninterrupted one.

use super::error::MasterError;
use param_sweep::SplitMix64;

/// Gaussian measurement noise with standard deviations σ_q (rad) and σ_q̇ (rad/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasurementNoise {
    sigma_q: f64,
    sigma_dq: f64,
    rng: SplitMix64,
    seed: u64,
}

impl MeasurementNoise {
    /// Noise σ_q on positions and σ_q̇ on velocities (each finite and ≥ 0), from `seed`.
    pub fn new(sigma_q: f64, sigma_dq: f64, seed: u64) -> Result<Self, MasterError> {
        for (name, value) in [("sigma_q", sigma_q), ("sigma_dq", sigma_dq)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(MasterError::Setting {
                    name,
                    value,
                    reason: "a noise level must be finite and >= 0",
                });
            }
        }
        Ok(Self {
            sigma_q,
            sigma_dq,
            rng: SplitMix64::new(seed),
            seed,
        })
    }

    /// σ_q (rad).
    pub fn sigma_q(&self) -> f64 {
        self.sigma_q
    }

    /// σ_q̇ (rad/s).
    pub fn sigma_dq(&self) -> f64 {
        self.sigma_dq
    }

    /// The seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Adds the noise of sample `k` of `trial` (grids of `samples` points) to the outputs
    /// `y` = (q_1..q_n, q̇_1..q̇_n).
    pub fn apply(&self, trial: u64, k: usize, samples: usize, y: &mut [f64]) {
        let n = y.len() / 2;
        let base = (trial * samples as u64 + k as u64) * y.len() as u64;
        for (c, value) in y.iter_mut().enumerate() {
            let sigma = if c < n { self.sigma_q } else { self.sigma_dq };
            if sigma == 0.0 {
                continue;
            }
            *value += sigma * standard_normal(&self.rng, base + c as u64);
        }
    }
}

/// The standard normal number of index `m` of `rng`: the Box–Muller transform of its outputs
/// 2m and 2m + 1.
pub(crate) fn standard_normal(rng: &SplitMix64, m: u64) -> f64 {
    // 1 − u lies in (0, 1], so the logarithm is finite.
    let u1 = 1.0 - rng.nth_unit(2 * m);
    let u2 = rng.nth_unit(2 * m + 1);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_noise_has_the_given_deviation_and_depends_only_on_seed_trial_and_sample() {
        let noise = MeasurementNoise::new(1e-4, 0.0, 7).unwrap();
        let (mut sum, mut sq) = (0.0, 0.0);
        let count = 20_000;
        for k in 0..count {
            let mut y = [0.0; 4];
            noise.apply(3, k, count, &mut y);
            assert_eq!(&y[2..], &[0.0, 0.0], "σ_q̇ = 0 leaves q̇ alone");
            sum += y[0] + y[1];
            sq += y[0] * y[0] + y[1] * y[1];
        }
        let n = 2.0 * count as f64;
        let (mean, sd) = (sum / n, (sq / n).sqrt());
        // Standard errors of 40000 draws: 1e-4 / 200 for the mean, 1e-4 / 283 for the sd.
        assert!(mean.abs() < 4.0 * 5e-7, "mean {mean:e}");
        assert!((sd - 1e-4).abs() < 4.0 * 3.6e-7, "sd {sd:e}");
        let draw = |seed, trial| {
            let mut y = [1.0; 4];
            MeasurementNoise::new(1e-4, 1e-3, seed)
                .unwrap()
                .apply(trial, 17, 1001, &mut y);
            y
        };
        assert_eq!(draw(7, 2), draw(7, 2));
        assert_ne!(draw(7, 2), draw(8, 2));
        assert_ne!(draw(7, 2), draw(7, 3));
    }

    #[test]
    fn negative_or_nan_levels_are_refused() {
        assert!(MeasurementNoise::new(-1e-5, 0.0, 1).is_err());
        assert!(MeasurementNoise::new(0.0, f64::NAN, 1).is_err());
    }
}
