//! The explicit Runge-Kutta pair DOP853 of Dormand and Prince (order 8 with a combined 5th/3rd
//! order error estimate and a 7th-order dense output), following the description in Hairer,
//! Nørsett and Wanner, *Solving Ordinary Differential Equations I*, 2nd ed., Section II.10.
//!
//! Only the single step, its error norm and the dense output live here (behind
//! [`super::rk::PairStep`]); the driver that chains steps, locates events and switches
//! stick/slip modes is [`super::integrator`]. The stepper is our own rather than a crate's because the driver has to
//! stop a step at a located zero crossing, change the right-hand side there (stick/slip switch)
//! and restart, and has to keep the step-size proposal in the plant state so that a restored
//! state reproduces the run bit for bit; the ODE crates drive their own loop and keep that state
//! private. The tableau is the published one (the same numbers as in Hairer's `dop853.f`).

use super::rk::{combine, explicit_stages, step_factor, DenseOutput, PairStep, Tolerance};

/// One step of the method: the stages, the new state and the error estimate.
pub(crate) struct Step<const N: usize> {
    y0: [f64; N],
    h: f64,
    /// Stage derivatives k1..k12, then f(y1) and the three dense-output stages.
    k: [[f64; N]; 16],
    /// State at the end of the step.
    y1: [f64; N],
    /// Scaled error norm.
    err: f64,
}

/// The 7th-order continuous extension of an accepted step.
pub(crate) struct Dense<const N: usize> {
    y0: [f64; N],
    r: [[f64; N]; 7],
}

impl<const N: usize> PairStep<N> for Step<N> {
    const ORDER: i32 = 8;
    /// Stages 2 to 12.
    const STEP_EVALS: u64 = 11;
    const DENSE_EVALS: u64 = 3;
    type Dense = Dense<N>;

    fn step(
        f: &mut impl FnMut(&[f64; N]) -> [f64; N],
        y0: &[f64; N],
        k1: &[f64; N],
        h: f64,
        tol: Tolerance,
    ) -> Self {
        let mut k = [[0.0; N]; 16];
        k[0] = *k1;
        explicit_stages(f, y0, h, &A, &mut k, 1..12);
        let y1 = combine(y0, h, &A[12][..12], &k[..12]);
        let (mut e5, mut e3) = (0.0, 0.0);
        for n in 0..N {
            let sk = tol.scale(y0[n], y1[n]);
            let (mut d5, mut d3) = (0.0, 0.0);
            for i in 0..12 {
                d5 += E5[i] * k[i][n];
                d3 += E3[i] * k[i][n];
            }
            e5 += (d5 / sk) * (d5 / sk);
            e3 += (d3 / sk) * (d3 / sk);
        }
        let deno = e5 + 0.01 * e3;
        let err = if deno > 0.0 {
            h.abs() * e5 / (N as f64 * deno).sqrt()
        } else {
            0.0
        };
        Step {
            y0: *y0,
            h,
            k,
            y1,
            err,
        }
    }

    fn y1(&self) -> &[f64; N] {
        &self.y1
    }

    fn err(&self) -> f64 {
        self.err
    }

    /// DOP853 does not evaluate f(y1) in a step.
    fn f1(&self) -> Option<[f64; N]> {
        None
    }

    fn dense(&mut self, f: &mut impl FnMut(&[f64; N]) -> [f64; N], f1: &[f64; N]) -> Dense<N> {
        let h = self.h;
        self.k[12] = *f1;
        explicit_stages(f, &self.y0, h, &A, &mut self.k, 13..16);
        let mut r = [[0.0; N]; 7];
        for n in 0..N {
            let dy = self.y1[n] - self.y0[n];
            let bspl = h * self.k[0][n] - dy;
            r[0][n] = dy;
            r[1][n] = bspl;
            r[2][n] = dy - h * self.k[12][n] - bspl;
            for (row, d) in D.iter().enumerate() {
                let mut s = 0.0;
                for (dj, kj) in d.iter().zip(&self.k) {
                    s += dj * kj[n];
                }
                r[3 + row][n] = h * s;
            }
        }
        Dense { y0: self.y0, r }
    }

    /// Hairer's rule with exponent 1/8, at most 6 times larger.
    fn factor(err: f64) -> f64 {
        step_factor(err, 8.0, 6.0)
    }
}

impl<const N: usize> DenseOutput<N> for Dense<N> {
    fn eval(&self, theta: f64) -> [f64; N] {
        let s = theta;
        let s1 = 1.0 - theta;
        let r = &self.r;
        let mut y = self.y0;
        for (n, yn) in y.iter_mut().enumerate() {
            let p = r[5][n] + s * r[6][n];
            let p = r[4][n] + s1 * p;
            let p = r[3][n] + s * p;
            let p = r[2][n] + s1 * p;
            let p = r[1][n] + s * p;
            let p = r[0][n] + s1 * p;
            *yn += s * p;
        }
        y
    }
}

/// Runge-Kutta matrix a_ij (row i = stage i + 1); row 12 holds the 8th-order weights b_j.
const A: [[f64; 15]; 16] = [
    [
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    ],
    [
        0.05260015195876773,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.0197250569845379,
        0.0591751709536137,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.02958758547680685,
        0.0,
        0.08876275643042054,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.2413651341592667,
        0.0,
        -0.8845494793282861,
        0.924834003261792,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.037037037037037035,
        0.0,
        0.0,
        0.17082860872947386,
        0.12546768756682242,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.037109375,
        0.0,
        0.0,
        0.17025221101954405,
        0.06021653898045596,
        -0.017578125,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.03709200011850479,
        0.0,
        0.0,
        0.17038392571223998,
        0.10726203044637328,
        -0.015319437748624402,
        0.008273789163814023,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.6241109587160757,
        0.0,
        0.0,
        -3.3608926294469414,
        -0.868219346841726,
        27.59209969944671,
        20.154067550477894,
        -43.48988418106996,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.47766253643826434,
        0.0,
        0.0,
        -2.4881146199716677,
        -0.590290826836843,
        21.230051448181193,
        15.279233632882423,
        -33.28821096898486,
        -0.020331201708508627,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        -0.9371424300859873,
        0.0,
        0.0,
        5.186372428844064,
        1.0914373489967295,
        -8.149787010746927,
        -18.52006565999696,
        22.739487099350505,
        2.4936055526796523,
        -3.0467644718982196,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        2.273310147516538,
        0.0,
        0.0,
        -10.53449546673725,
        -2.0008720582248625,
        -17.9589318631188,
        27.94888452941996,
        -2.8589982771350235,
        -8.87285693353063,
        12.360567175794303,
        0.6433927460157636,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.054293734116568765,
        0.0,
        0.0,
        0.0,
        0.0,
        4.450312892752409,
        1.8915178993145003,
        -5.801203960010585,
        0.3111643669578199,
        -0.1521609496625161,
        0.20136540080403034,
        0.04471061572777259,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.056167502283047954,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.25350021021662483,
        -0.2462390374708025,
        -0.12419142326381637,
        0.15329179827876568,
        0.00820105229563469,
        0.007567897660545699,
        -0.008298,
        0.0,
        0.0,
    ],
    [
        0.03183464816350214,
        0.0,
        0.0,
        0.0,
        0.0,
        0.028300909672366776,
        0.053541988307438566,
        -0.05492374857139099,
        0.0,
        0.0,
        -0.00010834732869724932,
        0.0003825710908356584,
        -0.00034046500868740456,
        0.1413124436746325,
        0.0,
    ],
    [
        -0.42889630158379194,
        0.0,
        0.0,
        0.0,
        0.0,
        -4.697621415361164,
        7.683421196062599,
        4.06898981839711,
        0.3567271874552811,
        0.0,
        0.0,
        0.0,
        -0.0013990241651590145,
        2.9475147891527724,
        -9.15095847217987,
    ],
];
/// Weights of the 3rd-order error estimate (b_j minus the 3rd-order weights).
const E3: [f64; 12] = [
    -0.18980075407240762,
    0.0,
    0.0,
    0.0,
    0.0,
    4.450312892752409,
    1.8915178993145003,
    -5.801203960010585,
    -0.4226823213237919,
    -0.1521609496625161,
    0.20136540080403034,
    0.02265179219836082,
];
/// Weights of the 5th-order error estimate.
const E5: [f64; 12] = [
    0.01312004499419488,
    0.0,
    0.0,
    0.0,
    0.0,
    -1.2251564463762044,
    -0.4957589496572502,
    1.6643771824549864,
    -0.35032884874997366,
    0.3341791187130175,
    0.08192320648511571,
    -0.022355307863886294,
];
/// Coefficients of the 7th-order dense output (the 4 highest interpolation terms).
const D: [[f64; 16]; 4] = [
    [
        -8.428938276109013,
        0.0,
        0.0,
        0.0,
        0.0,
        0.5667149535193777,
        -3.0689499459498917,
        2.38466765651207,
        2.117034582445028,
        -0.871391583777973,
        2.2404374302607883,
        0.6315787787694688,
        -0.08899033645133331,
        18.148505520854727,
        -9.194632392478356,
        -4.436036387594894,
    ],
    [
        10.427508642579134,
        0.0,
        0.0,
        0.0,
        0.0,
        242.28349177525817,
        165.20045171727028,
        -374.5467547226902,
        -22.113666853125306,
        7.733432668472264,
        -30.674084731089398,
        -9.332130526430229,
        15.697238121770845,
        -31.139403219565178,
        -9.35292435884448,
        35.81684148639408,
    ],
    [
        19.985053242002433,
        0.0,
        0.0,
        0.0,
        0.0,
        -387.0373087493518,
        -189.17813819516758,
        527.8081592054236,
        -11.57390253995963,
        6.8812326946963,
        -1.0006050966910838,
        0.7777137798053443,
        -2.778205752353508,
        -60.19669523126412,
        84.32040550667716,
        11.99229113618279,
    ],
    [
        -25.69393346270375,
        0.0,
        0.0,
        0.0,
        0.0,
        -154.18974869023643,
        -231.5293791760455,
        357.6391179106141,
        93.40532418362432,
        -37.45832313645163,
        104.0996495089623,
        29.8402934266605,
        -43.53345659001114,
        96.32455395918828,
        -39.17726167561544,
        -149.72683625798564,
    ],
];
