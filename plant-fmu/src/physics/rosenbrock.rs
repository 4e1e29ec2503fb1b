//! A linearly implicit (Rosenbrock) stepper for the stiff LuGre bristle dynamics.
//!
//! The bristle mode of LuGre friction has the eigenvalue ≈ -σ0 |v| / g(v), about -10⁴ to -10⁵ s⁻¹
//! at the default σ0 = 10⁴ N·m/rad and joint speeds of 1-10 rad/s. An explicit method would need
//! steps of 10-100 µs for stability alone, so the LuGre plant uses RODAS4 of Hairer and Wanner
//! (*Solving Ordinary Differential Equations II*, 2nd ed., Section VI.4): six stages, order 4
//! with an embedded order-3 estimate, L-stable and stiffly accurate, in the formulation
//! G kᵢ = f(y0 + Σ aᵢⱼ kⱼ) + Σ (cᵢⱼ / h) kⱼ with G = I / (γ h) - J and the published
//! coefficients. Being a Rosenbrock (not a W-) method it needs an accurate Jacobian, which the
//! caller forms at the start of every step. Written here (not taken from a
//! crate) for the same reason as [`super::dop853`]: the step-size proposal has to live in the
//! plant state, and the step has to fit the plant's communication-step loop.

use super::rk::{self, Tolerance};

/// Dimension of the LuGre plant state (q1, q2, q̇1, q̇2, z1, z2).
const N: usize = 6;

/// Diagonal coefficient γ.
pub(crate) const GAMMA: f64 = 0.25;

/// Stage coefficients aᵢⱼ (i > j), row by row.
const A: [[f64; 5]; 6] = [
    [0.0, 0.0, 0.0, 0.0, 0.0],
    [1.544, 0.0, 0.0, 0.0, 0.0],
    [0.9466785280815826, 0.2557011698983284, 0.0, 0.0, 0.0],
    [
        3.314825187068521,
        2.896124015972201,
        0.9986419139977817,
        0.0,
        0.0,
    ],
    [
        1.221224509226641,
        6.019134481288629,
        12.53708332932087,
        -0.687886036105895,
        0.0,
    ],
    [
        1.221224509226641,
        6.019134481288629,
        12.53708332932087,
        -0.687886036105895,
        1.0,
    ],
];

/// Coupling coefficients cᵢⱼ (i > j), row by row.
const C: [[f64; 5]; 6] = [
    [0.0, 0.0, 0.0, 0.0, 0.0],
    [-5.6688, 0.0, 0.0, 0.0, 0.0],
    [-2.430093356833875, -0.2063599157091915, 0.0, 0.0, 0.0],
    [
        -0.1073529058151375,
        -9.594562251023355,
        -20.47028614809616,
        0.0,
        0.0,
    ],
    [
        7.496443313967647,
        -10.24680431464352,
        -33.99990352819905,
        11.7089089320616,
        0.0,
    ],
    [
        8.083246795921522,
        -7.981132988064893,
        -31.52159432874371,
        16.31930543123136,
        -6.058818238834054,
    ],
];

/// Weights of the solution (stiffly accurate: the last stage row of A plus the last stage).
const M: [f64; 6] = [
    1.221224509226641,
    6.019134481288629,
    12.53708332932087,
    -0.687886036105895,
    1.0,
    1.0,
];

/// One step: the new state, its derivative (first stage of the next step) and the error norm.
pub(crate) struct Step {
    /// State at the end of the step.
    pub y1: [f64; N],
    /// f(y1).
    pub f1: [f64; N],
    /// Scaled RMS error norm; acceptable when at most 1.
    pub err: f64,
}

/// Right-hand-side evaluations of one step (the Jacobian not included).
pub(crate) const STEP_EVALS: u64 = 6;

/// Takes one step of size `h` from `y0` with `f0 = f(y0)`. `solve(b)` must return
/// (c I - J)⁻¹ b for the Jacobian J at `y0` and c = 1 / ([`GAMMA`] h).
pub(crate) fn step(
    f: &mut impl FnMut(&[f64; N]) -> [f64; N],
    y0: &[f64; N],
    f0: &[f64; N],
    solve: impl Fn(&[f64; N]) -> [f64; N],
    h: f64,
    tol: Tolerance,
) -> Step {
    let mut k = [[0.0; N]; 6];
    for i in 0..6 {
        let fi = if i == 0 {
            *f0
        } else {
            let mut yi = *y0;
            for (j, kj) in k[..i].iter().enumerate() {
                for n in 0..N {
                    yi[n] += A[i][j] * kj[n];
                }
            }
            f(&yi)
        };
        let mut rhs = fi;
        for (j, kj) in k[..i].iter().enumerate() {
            for n in 0..N {
                rhs[n] += C[i][j] / h * kj[n];
            }
        }
        k[i] = solve(&rhs);
    }
    let y1: [f64; N] = std::array::from_fn(|n| y0[n] + (0..6).map(|i| M[i] * k[i][n]).sum::<f64>());
    let f1 = f(&y1);
    // The embedded solution differs from y1 by the last stage increment.
    let mut sum = 0.0;
    for n in 0..N {
        let sk = tol.scale(y0[n], y1[n]);
        sum += (k[5][n] / sk) * (k[5][n] / sk);
    }
    Step {
        y1,
        f1,
        err: (sum / N as f64).sqrt(),
    }
}

/// Step-size factor after a step with error norm `err` (local order 4, safety 0.9, between
/// 0.2 and 6).
pub(crate) fn step_factor(err: f64) -> f64 {
    rk::step_factor(err, 4.0, 6.0)
}
