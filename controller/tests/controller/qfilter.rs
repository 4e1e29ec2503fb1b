//! The zero-phase Q-filter against the analytic response of a forward-backward 2nd-order
//! Butterworth filter: |H(e^{jωh})|² = 1 / (1 + (tan(ωh/2) / tan(π f_c h))⁴), phase 0.

use controller::QFilter;
use std::f64::consts::PI;

const H: f64 = 1e-3;
const N: usize = 4001; // 4 s

/// Forward-backward magnitude response, computed from the Butterworth design formula.
fn expected_gain(f: f64, fc: f64) -> f64 {
    let ratio = (PI * f * H).tan() / (PI * fc * H).tan();
    1.0 / (1.0 + ratio.powi(4))
}

/// Least-squares fit y ≈ a sin(2πft) + b cos(2πft) over the middle of the signal (away from
/// the edges); returns (amplitude, phase) relative to sin.
fn fit(y: &[f64], f: f64) -> (f64, f64) {
    let (mut ss, mut sc, mut cc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (k, &v) in y.iter().enumerate().take(3 * N / 4).skip(N / 4) {
        let (s, c) = (2.0 * PI * f * k as f64 * H).sin_cos();
        ss += s * s;
        sc += s * c;
        cc += c * c;
        ys += v * s;
        yc += v * c;
    }
    let det = ss * cc - sc * sc;
    let a = (ys * cc - yc * sc) / det;
    let b = (yc * ss - ys * sc) / det;
    (a.hypot(b), b.atan2(a))
}

fn filtered_sine(f: f64, fc: f64) -> Vec<f64> {
    let mut x: Vec<f64> = (0..N)
        .map(|k| (2.0 * PI * f * k as f64 * H).sin())
        .collect();
    QFilter::new(fc, H).unwrap().apply(&mut x);
    x
}

#[test]
fn sine_below_cutoff_passes_without_shift() {
    let (f, fc) = (1.0, 10.0);
    let y = filtered_sine(f, fc);
    let (amp, phase) = fit(&y, f);
    assert!((amp - 1.0).abs() < 0.01, "amplitude {amp}");
    assert!((amp - expected_gain(f, fc)).abs() < 1e-6, "amplitude {amp}");
    // One sample of delay would be a phase of 2π f h = 6.3e-3 rad.
    assert!(phase.abs() < 1e-6, "phase {phase} rad");
    // Pointwise, away from the edges.
    for (k, &v) in y.iter().enumerate().take(7 * N / 8).skip(N / 8) {
        let x = (2.0 * PI * f * k as f64 * H).sin();
        assert!((v - expected_gain(f, fc) * x).abs() < 1e-6, "k {k}");
    }
}

#[test]
fn sines_at_and_above_cutoff_are_attenuated_per_butterworth() {
    let fc = 10.0;
    for f in [10.0, 20.0, 40.0, 100.0] {
        let y = filtered_sine(f, fc);
        let (amp, phase) = fit(&y, f);
        let want = expected_gain(f, fc);
        eprintln!("f = {f} Hz: gain {amp:.6e}, expected {want:.6e}, phase {phase:.1e}");
        assert!(
            (amp - want).abs() <= 1e-3 * want,
            "f {f}: gain {amp} vs {want}"
        );
        assert!(phase.abs() < 1e-4, "f {f}: phase {phase}");
    }
    // −6 dB at the cutoff.
    assert!((expected_gain(fc, fc) - 0.5).abs() < 1e-15);
}

#[test]
fn dc_and_ramps_pass_unchanged_up_to_the_edges() {
    let q = QFilter::new(5.0, H).unwrap();
    let mut dc = vec![3.7; 1001];
    q.apply(&mut dc);
    assert!(
        dc.iter().all(|&v| (v - 3.7).abs() < 1e-12),
        "{:?}",
        &dc[..5]
    );
    // A ramp is reflected into itself at the edges. The only deviation is the start-up of
    // each pass: the steady state for a constant misses the ramp's lag, slope·√2/ω_c, which
    // decays as exp(−ω_c t/√2) over the documented padding of 3/f_c.
    let (slope, fc) = (0.8, 5.0);
    let wc = 2.0 * PI * fc;
    let tol = slope * 2f64.sqrt() / wc * (-wc / 2f64.sqrt() * 3.0 / fc).exp();
    let ramp = |k: usize| -2.0 + slope * k as f64 * H;
    let mut x: Vec<f64> = (0..1001).map(ramp).collect();
    q.apply(&mut x);
    for (k, &v) in x.iter().enumerate() {
        assert!(
            (v - ramp(k)).abs() < tol,
            "ramp at k {k}: {v} vs {}, tol {tol:e}",
            ramp(k)
        );
    }
}

#[test]
fn short_signals_and_invalid_cutoffs() {
    let q = QFilter::new(20.0, H).unwrap();
    let mut one = [5.0];
    q.apply(&mut one);
    assert_eq!(one, [5.0]);
    let mut few = [1.0, 1.0, 1.0];
    q.apply(&mut few);
    assert!(few.iter().all(|v| (v - 1.0).abs() < 1e-12));
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY, 500.0, 800.0] {
        let msg = QFilter::new(bad, H).unwrap_err().to_string();
        assert!(msg.contains("q_filter_hz") && msg.contains("500"), "{msg}");
    }
    assert_eq!(q.cutoff_hz(), 20.0);
    assert_eq!(q.step(), H);
}
