//! What the stick-slip integrator ([`super::integrator`]) needs of an explicit embedded
//! Runge-Kutta pair: one step with its error norm, the derivative at the step's end when the
//! pair computes it anyway (first same as last), a dense output for locating events, and the
//! step-size rule. [`super::dopri5`] and [`super::dop853`] implement it.

/// Relative and absolute tolerance of the local error.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tolerance {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
}

impl Tolerance {
    /// The error scale of component values `a` (start of the step) and `b` (end).
    pub(crate) fn scale(&self, a: f64, b: f64) -> f64 {
        self.atol + self.rtol * a.abs().max(b.abs())
    }
}

/// One step of an embedded pair on a state of `N` components.
pub(crate) trait PairStep<const N: usize>: Sized {
    /// Order of the propagated solution (for the initial step guess).
    const ORDER: i32;
    /// Right-hand-side evaluations of one step beyond the given derivative at its start.
    const STEP_EVALS: u64;
    /// Right-hand-side evaluations that [`PairStep::dense`] adds.
    const DENSE_EVALS: u64;
    /// The continuous extension of an accepted step.
    type Dense: DenseOutput<N>;

    /// Takes one step of size `h` from `y0`, whose derivative `k1 = f(y0)` is given.
    fn step(
        f: &mut impl FnMut(&[f64; N]) -> [f64; N],
        y0: &[f64; N],
        k1: &[f64; N],
        h: f64,
        tol: Tolerance,
    ) -> Self;

    /// The state at the end of the step.
    fn y1(&self) -> &[f64; N];

    /// The scaled error norm; the step is acceptable when it is at most 1.
    fn err(&self) -> f64;

    /// f(y1), if the step evaluated it (then the next step starts without an evaluation).
    fn f1(&self) -> Option<[f64; N]>;

    /// The dense output of this (accepted) step, given `f1 = f(y1)`.
    fn dense(&mut self, f: &mut impl FnMut(&[f64; N]) -> [f64; N], f1: &[f64; N]) -> Self::Dense;

    /// Factor by which to multiply the step size after a step with error norm `err`.
    fn factor(err: f64) -> f64;
}

/// A continuous extension: the state at a fraction of a step.
pub(crate) trait DenseOutput<const N: usize> {
    /// The interpolated state at the fraction `theta` ∈ \[0, 1\] of the step.
    fn eval(&self, theta: f64) -> [f64; N];
}

/// y0 + h Σ_j a_j k_j over the first `a.len()` stages.
pub(crate) fn combine<const N: usize>(
    y0: &[f64; N],
    h: f64,
    a: &[f64],
    k: &[[f64; N]],
) -> [f64; N] {
    let mut y = *y0;
    for (n, yn) in y.iter_mut().enumerate() {
        let mut s = 0.0;
        for (aj, kj) in a.iter().zip(k) {
            s += aj * kj[n];
        }
        *yn += h * s;
    }
    y
}

/// Evaluates stages `stages` of an explicit Runge-Kutta method into `k`:
/// k_i = f(y0 + h Σ_{j<i} a_ij k_j), with row i of `a` holding a_ij for j < i and the stages
/// before `stages.start` already in `k`.
pub(crate) fn explicit_stages<const N: usize, const C: usize>(
    f: &mut impl FnMut(&[f64; N]) -> [f64; N],
    y0: &[f64; N],
    h: f64,
    a: &[[f64; C]],
    k: &mut [[f64; N]],
    stages: std::ops::Range<usize>,
) {
    for i in stages {
        let yi = combine(y0, h, &a[i][..i], &k[..i]);
        k[i] = f(&yi);
    }
}

/// Hairer's step-size factor for error norm `err` of a method whose error estimate is of
/// order `q` (safety factor 0.9, at least 5 times smaller, at most `max` times larger).
pub(crate) fn step_factor(err: f64, q: f64, max: f64) -> f64 {
    if err <= 0.0 {
        return max;
    }
    (0.9 * err.powf(-1.0 / q)).clamp(0.2, max)
}

/// Hairer's initial step-size guess for a method of order `order` starting at `y0` with
/// derivative `f0`, at most `h_max`. Costs one right-hand-side evaluation.
pub(crate) fn initial_step<const N: usize>(
    f: &mut impl FnMut(&[f64; N]) -> [f64; N],
    y0: &[f64; N],
    f0: &[f64; N],
    h_max: f64,
    order: i32,
    tol: Tolerance,
) -> f64 {
    let sk: [f64; N] = std::array::from_fn(|n| tol.scale(y0[n], 0.0));
    let norm = |v: &[f64; N]| -> f64 { (0..N).map(|n| (v[n] / sk[n]).powi(2)).sum::<f64>().sqrt() };
    let (dnf, dny) = (norm(f0), norm(y0));
    let h = if dnf <= 1e-5 || dny <= 1e-5 {
        1e-6
    } else {
        0.01 * dny / dnf
    }
    .min(h_max);
    let y1: [f64; N] = std::array::from_fn(|n| y0[n] + h * f0[n]);
    let f1 = f(&y1);
    let df: [f64; N] = std::array::from_fn(|n| f1[n] - f0[n]);
    let der12 = (norm(&df) / h).max(dnf);
    let h1 = if der12 <= 1e-15 {
        (h * 1e-3).max(1e-6)
    } else {
        (0.01 / der12).powf(1.0 / f64::from(order))
    };
    (100.0 * h).min(h1).min(h_max)
}
