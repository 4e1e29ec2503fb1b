//! Whether a trial's measured error is at its noise floor: the error's rms against the
//! standard deviation of white measurement noise estimated from the error itself.
//!
//! A tracking error that learning can still reduce is smooth over the grid (its second
//! difference e_{k+1} − 2e_k + e_{k−1} ≈ h² ë is tiny), while white noise n of deviation σ
//! has second differences of deviation √6 σ. So σ̂ = median |Δ²e| / (0.6745 √6) (the median
//! of |N(0, s²)| is 0.6745 s; the median ignores the few kinks of stick-slip friction)
//! estimates the noise, and rms(e) / σ̂ ≈ 1 when the error is noise alone. Measured on
//! TwoLinkArm (docs/learning.md): 1.0–1.5 at the floor with σ = 1e-5 and 1e-4 rad, above 1000
//! in every noise-free trial.

use crate::record::TrialRecord;

/// rms(e) / σ̂ over the joints and the samples 1..N of `record` (see the
/// [module docs](self)); infinite when σ̂ is 0.
pub fn noise_floor_ratio(record: &TrialRecord) -> f64 {
    let (mut second, mut sum_sq, mut count) = (Vec::new(), 0.0, 0usize);
    for j in 0..record.n_joints() {
        let e = record.error(j);
        second.extend(e.windows(3).map(|w| (w[2] - 2.0 * w[1] + w[0]).abs()));
        sum_sq += e.iter().skip(1).map(|x| x * x).sum::<f64>();
        count += e.len().saturating_sub(1);
    }
    if second.is_empty() || count == 0 {
        return f64::INFINITY;
    }
    let middle = second.len() / 2;
    let (_, median, _) = second.select_nth_unstable_by(middle, f64::total_cmp);
    let sigma = *median / (0.6745 * 6f64.sqrt());
    let rms = (sum_sq / count as f64).sqrt();
    if sigma > 0.0 {
        rms / sigma
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A record of 2 joints over 2001 samples (h = 1 ms) with e_j(t) = smooth(t) + noise.
    fn record(smooth: f64, sigma: f64) -> TrialRecord {
        let mut record = TrialRecord::new(2, 1e-3, 2001).unwrap();
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut uniform = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        for k in 0..2001 {
            let t = k as f64 * 1e-3;
            let mut e = [0.0; 2];
            for (j, v) in e.iter_mut().enumerate() {
                // Box–Muller from two uniforms of the xorshift above.
                let z = (-2.0 * uniform().ln()).sqrt() * (std::f64::consts::TAU * uniform()).cos();
                *v = smooth * (std::f64::consts::TAU * (1.0 + j as f64) * t).sin() + sigma * z;
            }
            record.push(t, &e, &[0.0; 2], &[0.0; 2]).unwrap();
        }
        record
    }

    #[test]
    fn noise_alone_gives_about_one_and_a_smooth_error_far_more() {
        // Pure noise: rms ≈ σ and σ̂ ≈ σ; the median of 3998 draws has a relative standard
        // error of about 1.25 / √3998 = 2 %, so 1 ± 0.1 is five of them.
        let ratio = noise_floor_ratio(&record(0.0, 1e-5));
        assert!((ratio - 1.0).abs() < 0.1, "{ratio}");
        // An error of 0.1 σ on top is still at the floor.
        assert!(noise_floor_ratio(&record(1e-6, 1e-5)) < 1.2);
        // A smooth error of 1e-6 rad at 1-2 Hz with rounding-level noise: far above it
        // (second differences of (2π · 2 Hz · 1 ms)² · 1e-6 ≈ 1.6e-10 against an rms of 7e-7).
        let smooth = noise_floor_ratio(&record(1e-6, 1e-13));
        assert!(smooth > 1e3, "{smooth}");
        assert_eq!(noise_floor_ratio(&record(0.0, 0.0)), f64::INFINITY);
    }
}
