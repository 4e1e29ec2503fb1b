//! The explicit Runge-Kutta pair DOPRI5 of Dormand and Prince (order 5 with a 4th-order
//! embedded error estimate, first same as last, and Shampine's 4th-order dense output), as
//! described in Hairer, Nørsett and Wanner, *Solving Ordinary Differential Equations I*, 2nd
//! ed., Sections II.4-II.6 (the method of Hairer's `dopri5.f` and of scipy's `RK45`).
//!
//! Six new stages per step against DOP853's eleven, and the seventh stage is f(y1), which the
//! next step starts from and the dense output reuses: the cheaper pair when the communication
//! interval, not the tolerance, limits the step (see [`super::SolverMethod`]).

use super::rk::{combine, explicit_stages, step_factor, DenseOutput, PairStep, Tolerance};

/// One step: the seven stages (the last is f(y1)), the new state and the error estimate.
pub(crate) struct Step<const N: usize> {
    y0: [f64; N],
    h: f64,
    k: [[f64; N]; 7],
    y1: [f64; N],
    err: f64,
}

/// The 4th-order continuous extension of an accepted step.
pub(crate) struct Dense<const N: usize> {
    y0: [f64; N],
    r: [[f64; N]; 4],
}

impl<const N: usize> PairStep<N> for Step<N> {
    const ORDER: i32 = 5;
    /// Stages 2 to 7.
    const STEP_EVALS: u64 = 6;
    const DENSE_EVALS: u64 = 0;
    type Dense = Dense<N>;

    fn step(
        f: &mut impl FnMut(&[f64; N]) -> [f64; N],
        y0: &[f64; N],
        k1: &[f64; N],
        h: f64,
        tol: Tolerance,
    ) -> Self {
        let mut k = [[0.0; N]; 7];
        k[0] = *k1;
        explicit_stages(f, y0, h, &A, &mut k, 1..6);
        let y1 = combine(y0, h, &B, &k[..6]);
        k[6] = f(&y1);
        let mut sum = 0.0;
        for n in 0..N {
            let mut d = 0.0;
            for (e, ki) in E.iter().zip(&k) {
                d += e * ki[n];
            }
            let r = h * d / tol.scale(y0[n], y1[n]);
            sum += r * r;
        }
        Step {
            y0: *y0,
            h,
            k,
            y1,
            err: (sum / N as f64).sqrt(),
        }
    }

    fn y1(&self) -> &[f64; N] {
        &self.y1
    }

    fn err(&self) -> f64 {
        self.err
    }

    fn f1(&self) -> Option<[f64; N]> {
        Some(self.k[6])
    }

    /// Needs no evaluation: `f1` is the step's own seventh stage.
    fn dense(&mut self, _f: &mut impl FnMut(&[f64; N]) -> [f64; N], f1: &[f64; N]) -> Dense<N> {
        let (h, k) = (self.h, &self.k);
        let mut r = [[0.0; N]; 4];
        for n in 0..N {
            let dy = self.y1[n] - self.y0[n];
            let bspl = h * k[0][n] - dy;
            r[0][n] = dy;
            r[1][n] = bspl;
            r[2][n] = dy - h * f1[n] - bspl;
            let mut s = 0.0;
            for (dj, kj) in D.iter().zip(k) {
                s += dj * kj[n];
            }
            r[3][n] = h * s;
        }
        Dense { y0: self.y0, r }
    }

    /// Hairer's rule with exponent 1/5, at most 10 times larger.
    fn factor(err: f64) -> f64 {
        step_factor(err, 5.0, 10.0)
    }
}

impl<const N: usize> DenseOutput<N> for Dense<N> {
    /// y0 + θ (r1 + (1 − θ) (r2 + θ (r3 + (1 − θ) r4))).
    fn eval(&self, theta: f64) -> [f64; N] {
        let (s, s1, r) = (theta, 1.0 - theta, &self.r);
        let mut y = self.y0;
        for (n, yn) in y.iter_mut().enumerate() {
            let p = r[2][n] + s1 * r[3][n];
            let p = r[1][n] + s * p;
            let p = r[0][n] + s1 * p;
            *yn += s * p;
        }
        y
    }
}

/// Runge-Kutta matrix a_ij (row i = stage i + 1; row 0 is the first stage).
const A: [[f64; 5]; 6] = [
    [0.0; 5],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
    ],
];

/// The 5th-order weights b_j (also the seventh row of the matrix: stage 7 is at y1).
const B: [f64; 6] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
];

/// Error weights: b_j minus the 4th-order weights, over all seven stages.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// Shampine's dense-output weights d_j over the seven stages.
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

#[cfg(test)]
mod tests {
    use super::*;

    /// y' = (y2, -y1), y(0) = (0, 1): y = (sin t, cos t).
    fn oscillator(y: &[f64; 2]) -> [f64; 2] {
        [y[1], -y[0]]
    }

    const TOL: Tolerance = Tolerance {
        rtol: 1.0,
        atol: 1.0,
    };

    fn one_step(h: f64) -> Step<2> {
        let y0 = [0.0, 1.0];
        Step::step(&mut oscillator, &y0, &oscillator(&y0), h, TOL)
    }

    /// The local error of a method of order 5 falls as h⁶: halving h divides it by 64.
    #[test]
    fn local_error_is_of_order_six() {
        let error = |h: f64| {
            let y1 = *one_step(h).y1();
            (y1[0] - h.sin()).abs().max((y1[1] - h.cos()).abs())
        };
        for h in [0.2, 0.1] {
            let ratio = error(h) / error(h / 2.0);
            assert!((ratio / 64.0 - 1.0).abs() < 0.1, "h = {h}: ratio {ratio}");
        }
    }

    /// The error estimate (of the 4th-order solution) falls as h⁵.
    #[test]
    fn error_estimate_is_of_order_five() {
        for h in [0.2, 0.1] {
            let ratio = one_step(h).err() / one_step(h / 2.0).err();
            assert!((ratio / 32.0 - 1.0).abs() < 0.1, "h = {h}: ratio {ratio}");
        }
    }

    /// The dense output meets the step's ends exactly and is accurate to O(h⁵) inside.
    #[test]
    fn dense_output_is_of_order_four() {
        let error = |h: f64| {
            let mut step = one_step(h);
            let f1 = step.f1().expect("first same as last");
            assert_eq!(f1, oscillator(step.y1()));
            let dense = step.dense(&mut oscillator, &f1);
            assert_eq!(dense.eval(0.0), [0.0, 1.0]);
            let end = dense.eval(1.0);
            assert!((0..2).all(|n| (end[n] - step.y1()[n]).abs() <= 1e-16));
            let t = 0.37 * h;
            let y = dense.eval(0.37);
            (y[0] - t.sin()).abs().max((y[1] - t.cos()).abs())
        };
        for h in [0.2, 0.1] {
            let ratio = error(h) / error(h / 2.0);
            assert!(ratio > 28.0 && ratio < 36.0, "h = {h}: ratio {ratio}");
        }
    }
}
