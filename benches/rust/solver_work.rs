//! Solver work of the plant's integrator with either Runge-Kutta pair (`solver.method` =
//! dop853 or dopri5, with stick-slip handling): right-hand-side evaluations per simulated
//! second needed for 1e-8 absolute accuracy in q, written to
//! `<ILCOSIM_BENCH_OUT>/solver_work.txt` for `cargo xtask bench`, which compares them with
//! scipy's implementation of the same pair (DOP853, and RK45 for dopri5) on the same
//! equations (`benches/python/fmpy_trial.py`). A count, not a
//! timing, so this is a plain program (`harness = false`), not a criterion benchmark.
//!
//! Two runs of 1 s, each read at 10 checkpoints (one `Plant::step` of 0.1 s each, the
//! integrator's largest step, so the checkpoints cost no extra steps):
//!
//! - `frictionless`: the paper's arm with gravity swinging freely (τ = 0) from rest at
//!   q = (−1, 1);
//! - `coulomb_viscous`: Coulomb + viscous friction (fc = 2, fv = 1), the arm horizontal
//!   (g = 0) under τ = (10, −10) from q = (−1, 1), q̇ = (2, −2): both joints speed up in the
//!   direction they move, so no velocity crosses zero and the friction is smooth (sgn q̇
//!   constant) — a smooth segment, with no event for either solver to locate (checked:
//!   the plant reports no event and |q̇| ≥ 1 rad/s at every checkpoint).
//!
//! The tolerance is scanned, rtol = 10^(−k/4), atol = rtol/100 (the plant's default
//! ratio), k = 12..=52; the result is the loosest rtol at which it and every tighter one
//! has max |q − q_ref| ≤ 1e-8 over the checkpoints, against a reference at rtol = 1e-13,
//! atol = 1e-15 (DOP853). The reference values are written too, so the Python side can check that
//! both solve the same equations. `rhs_per_s_no_output` is the same tolerance integrated in
//! one step of 1 s (no internal step shortened to end at a checkpoint).

#[allow(dead_code)] // each benchmark uses a part
mod common;

use common::Figures;
use plant_fmu::physics::{FrictionModel, Plant, PlantConfig, SolverMethod, SolverSettings};

/// Required accuracy in q \[rad\].
const ACCURACY: f64 = 1e-8;
/// Checkpoints and their spacing \[s\].
const CHECKPOINTS: usize = 10;
const DT: f64 = 0.1;

/// One benchmark run.
struct Case {
    name: &'static str,
    config: PlantConfig,
    tau: [f64; 2],
}

/// q at the checkpoints and the work, for solver tolerances `rtol`, `atol`.
struct Run {
    q: Vec<[f64; 2]>,
    min_speed: f64,
    rhs_evals: u64,
    events: u64,
}

impl Case {
    fn run(&self, method: SolverMethod, rtol: f64, atol: f64) -> Run {
        let mut config = self.config;
        config.solver = SolverSettings {
            rtol,
            atol,
            method,
            ..config.solver
        };
        let mut plant = Plant::new(config).expect("valid plant");
        let mut run = Run {
            q: Vec::new(),
            min_speed: f64::INFINITY,
            rhs_evals: 0,
            events: 0,
        };
        for _ in 0..CHECKPOINTS {
            let stats = plant.step(self.tau, DT).expect("step");
            run.rhs_evals += stats.rhs_evals;
            run.events += stats.events;
            let s = plant.state();
            run.q.push(s.q);
            run.min_speed = run.min_speed.min(s.dq[0].abs()).min(s.dq[1].abs());
        }
        run
    }
}

fn main() {
    let frictionless = PlantConfig {
        friction: FrictionModel::None,
        ..PlantConfig::default()
    };
    let mut coulomb = PlantConfig {
        friction: FrictionModel::CoulombViscous,
        dq0: [2.0, -2.0],
        ..PlantConfig::default()
    };
    coulomb.arm.g = 0.0;
    let cases = [
        Case {
            name: "frictionless",
            config: frictionless,
            tau: [0.0, 0.0],
        },
        Case {
            name: "coulomb_viscous",
            config: coulomb,
            tau: [10.0, -10.0],
        },
    ];
    let mut figures = Figures::default();
    for case in &cases {
        let reference = case.run(SolverMethod::Dop853, 1e-13, 1e-15);
        if case.config.friction == FrictionModel::CoulombViscous {
            assert_eq!(reference.events, 0, "the smooth segment has an event");
            assert!(
                reference.min_speed >= 1.0,
                "a joint slows to {}",
                reference.min_speed
            );
        }
        for (method, label) in [
            (SolverMethod::Dop853, "dop853"),
            (SolverMethod::Dopri5, "dopri5"),
        ] {
            let key = |figure: &str| format!("{}.{label}.{figure}", case.name);
            // From the tightest tolerance up, while the accuracy holds.
            let mut chosen = None;
            for k in (12..=52).rev() {
                let rtol = 10f64.powf(-f64::from(k) / 4.0);
                let run = case.run(method, rtol, rtol / 100.0);
                let error = run
                    .q
                    .iter()
                    .zip(&reference.q)
                    .flat_map(|(a, b)| [(a[0] - b[0]).abs(), (a[1] - b[1]).abs()])
                    .fold(0.0, f64::max);
                if error > ACCURACY {
                    break;
                }
                chosen = Some((rtol, error, run.rhs_evals));
            }
            let (rtol, error, evals) = chosen.expect("even the tightest tolerance misses 1e-8");
            // The same tolerance in one step of 1 s: no steps shortened to end at checkpoints.
            let mut config = case.config;
            config.solver.rtol = rtol;
            config.solver.atol = rtol / 100.0;
            config.solver.method = method;
            let mut plant = Plant::new(config).expect("valid plant");
            let unclipped = plant.step(case.tau, CHECKPOINTS as f64 * DT).expect("step");
            let simulated = CHECKPOINTS as f64 * DT;
            eprintln!(
                "{} {label}: rtol {rtol:.2e}: max |q - q_ref| = {error:.2e}, {evals} RHS \
                 evaluations",
                case.name
            );
            figures.put(&key("rtol"), &[rtol]);
            figures.put(&key("error"), &[error]);
            figures.put(&key("rhs_per_s"), &[evals as f64 / simulated]);
            figures.put(
                &key("rhs_per_s_no_output"),
                &[unclipped.rhs_evals as f64 / simulated],
            );
        }
        let flat: Vec<f64> = reference.q.iter().flat_map(|q| *q).collect();
        figures.put(&format!("{}.reference", case.name), &flat);
    }
    figures.write("solver_work");
}
