//! Rigid-body dynamics and integrator accuracy of the plant, checked against independent
//! computations: energy from the tip kinematics, the Euler-Lagrange equations by finite
//! differences of the Lagrangian, and a fine classical Runge-Kutta reference solution.

use plant_fmu::physics::{
    ArmParams, FrictionModel, JointFriction, Plant, PlantConfig, SolverMethod, SolverSettings,
    Stiction,
};

const M1: f64 = 6.0;
const M2: f64 = 4.0;
const L1: f64 = 0.4;
const L2: f64 = 0.4;
const G: f64 = 9.8;

/// Tip positions and velocities of the two point masses, from the geometry alone
/// (angles from the horizontal, q2 relative to link 1).
fn tips(q: [f64; 2], v: [f64; 2]) -> [([f64; 2], [f64; 2]); 2] {
    let (s1, c1) = q[0].sin_cos();
    let (s12, c12) = (q[0] + q[1]).sin_cos();
    let w12 = v[0] + v[1];
    let p1 = [L1 * c1, L1 * s1];
    let v1 = [-L1 * s1 * v[0], L1 * c1 * v[0]];
    let p2 = [p1[0] + L2 * c12, p1[1] + L2 * s12];
    let v2 = [v1[0] - L2 * s12 * w12, v1[1] + L2 * c12 * w12];
    [(p1, v1), (p2, v2)]
}

/// Kinetic and potential energy ½ Σ m |ṗ|² and Σ m g y of the point masses.
fn energies(q: [f64; 2], v: [f64; 2]) -> (f64, f64) {
    let [(p1, v1), (p2, v2)] = tips(q, v);
    let kinetic =
        0.5 * M1 * (v1[0] * v1[0] + v1[1] * v1[1]) + 0.5 * M2 * (v2[0] * v2[0] + v2[1] * v2[1]);
    (kinetic, M1 * G * p1[1] + M2 * G * p2[1])
}

fn energy(q: [f64; 2], v: [f64; 2]) -> f64 {
    let (t, v) = energies(q, v);
    t + v
}

fn lagrangian(q: [f64; 2], v: [f64; 2]) -> f64 {
    let (t, v) = energies(q, v);
    t - v
}

/// Accelerations from the Euler-Lagrange equations d/dt ∂L/∂q̇ - ∂L/∂q = τ - τ_f with every
/// derivative of L taken by central finite differences.
fn euler_lagrange_accel(q: [f64; 2], v: [f64; 2], generalized_force: [f64; 2]) -> [f64; 2] {
    let unit = |i: usize, h: f64| if i == 0 { [h, 0.0] } else { [0.0, h] };
    let add = |a: [f64; 2], b: [f64; 2]| [a[0] + b[0], a[1] + b[1]];
    let sub = |a: [f64; 2], b: [f64; 2]| [a[0] - b[0], a[1] - b[1]];
    // ∂L/∂q̇_i as a function of (q, v).
    let hv = 1e-3;
    let dl_dv = |q: [f64; 2], v: [f64; 2], i: usize| {
        (lagrangian(q, add(v, unit(i, hv))) - lagrangian(q, sub(v, unit(i, hv)))) / (2.0 * hv)
    };
    let mut mass = [[0.0; 2]; 2];
    let mut mixed = [[0.0; 2]; 2]; // ∂²L/∂q̇_i∂q_j
    let mut dl_dq = [0.0; 2];
    let hq = 1e-5;
    for i in 0..2 {
        for j in 0..2 {
            mass[i][j] =
                (dl_dv(q, add(v, unit(j, hv)), i) - dl_dv(q, sub(v, unit(j, hv)), i)) / (2.0 * hv);
            mixed[i][j] =
                (dl_dv(add(q, unit(j, hq)), v, i) - dl_dv(sub(q, unit(j, hq)), v, i)) / (2.0 * hq);
        }
        dl_dq[i] =
            (lagrangian(add(q, unit(i, hq)), v) - lagrangian(sub(q, unit(i, hq)), v)) / (2.0 * hq);
    }
    let b: [f64; 2] = std::array::from_fn(|i| {
        generalized_force[i] + dl_dq[i] - mixed[i][0] * v[0] - mixed[i][1] * v[1]
    });
    let det = mass[0][0] * mass[1][1] - mass[0][1] * mass[1][0];
    [
        (mass[1][1] * b[0] - mass[0][1] * b[1]) / det,
        (mass[0][0] * b[1] - mass[1][0] * b[0]) / det,
    ]
}

fn frictionless(q0: [f64; 2], dq0: [f64; 2]) -> PlantConfig {
    PlantConfig {
        friction: FrictionModel::None,
        q0,
        dq0,
        ..PlantConfig::default()
    }
}

#[test]
fn defaults_are_the_papers_arm() {
    let arm = ArmParams::default();
    assert_eq!((arm.m1, arm.m2, arm.l1, arm.l2, arm.g), (M1, M2, L1, L2, G));
}

#[test]
fn accelerations_satisfy_the_euler_lagrange_equations() {
    let states = [
        ([-1.0, 1.0], [0.0, 0.0]),
        ([0.3, -0.7], [1.5, -2.0]),
        ([2.0, 2.5], [-3.0, 0.5]),
        ([-2.5, -0.1], [0.7, 4.0]),
    ];
    let torques = [[0.0, 0.0], [12.0, -5.0], [-30.0, 8.0]];
    for (q, dq) in states {
        for tau in torques {
            let plant = Plant::new(frictionless(q, dq)).unwrap();
            let got = plant.accelerations(tau);
            let want = euler_lagrange_accel(q, dq, tau);
            for i in 0..2 {
                let err = (got[i] - want[i]).abs();
                assert!(
                    err <= 1e-6 * (1.0 + want[i].abs()),
                    "q = {q:?}, dq = {dq:?}, tau = {tau:?}: q̈{} = {} but Euler-Lagrange gives {}",
                    i + 1,
                    got[i],
                    want[i]
                );
            }
        }
    }
}

#[test]
fn friction_enters_the_equations_of_motion_as_a_resisting_torque() {
    // Both joints sliding under Coulomb + viscous friction: τ_f = fv v + fc sgn v.
    let (q, dq, tau) = ([0.2, 0.9], [0.8, -1.3], [5.0, 2.0]);
    let plant = Plant::new(PlantConfig {
        friction: FrictionModel::CoulombViscous,
        ..frictionless(q, dq)
    })
    .unwrap();
    let tau_f = [1.0 * 0.8 + 2.0, 1.0 * -1.3 - 2.0];
    let want = euler_lagrange_accel(q, dq, [tau[0] - tau_f[0], tau[1] - tau_f[1]]);
    let got = plant.accelerations(tau);
    for i in 0..2 {
        assert!(
            (got[i] - want[i]).abs() <= 1e-6 * (1.0 + want[i].abs()),
            "{got:?} vs {want:?}"
        );
    }
}

#[test]
fn library_energy_and_inverse_dynamics_match_the_kinematics() {
    let arm = ArmParams::default();
    let (q, dq, ddq) = ([0.4, -1.2], [2.0, -0.5], [3.0, 1.0]);
    let (t, v) = energies(q, dq);
    assert!((arm.kinetic_energy(q, dq) - t).abs() < 1e-12 * (1.0 + t));
    assert!((arm.potential_energy(q) - v).abs() < 1e-12 * (1.0 + v.abs()));
    // τ = M q̈ + C q̇ + G must reproduce q̈ through the Euler-Lagrange equations.
    let tau = arm.inverse_dynamics(q, dq, ddq);
    let back = euler_lagrange_accel(q, dq, tau);
    for i in 0..2 {
        assert!((back[i] - ddq[i]).abs() < 1e-6, "{back:?} vs {ddq:?}");
    }
    let g = arm.gravity(q);
    let rest = euler_lagrange_accel(q, [0.0, 0.0], [g[0], g[1]]);
    assert!(
        rest[0].abs() < 1e-6 && rest[1].abs() < 1e-6,
        "G(q) does not hold the arm: {rest:?}"
    );
}

#[test]
fn frictionless_torque_free_motion_conserves_energy_over_ten_seconds() {
    // Start far from equilibrium with both joints moving: the arm tumbles through large angles.
    let (q0, dq0) = ([0.5, 0.8], [1.0, -2.0]);
    let mut plant = Plant::new(frictionless(q0, dq0)).unwrap();
    let e0 = energy(q0, dq0);
    let mut worst: f64 = 0.0;
    for _ in 0..10_000 {
        plant.step([0.0, 0.0], 1e-3).unwrap();
        let s = plant.state();
        worst = worst.max((energy(s.q, s.dq) - e0).abs() / e0.abs());
    }
    let s = plant.state();
    assert!(s.q != q0, "the arm must have moved");
    assert!(
        worst <= 1e-8,
        "relative energy drift {worst:e} over 10 s (E0 = {e0} J)"
    );

    // The same 10 s in one communication step, with the integrator choosing every step.
    let mut plant = Plant::new(frictionless(q0, dq0)).unwrap();
    plant.step([0.0, 0.0], 10.0).unwrap();
    let s = plant.state();
    let drift = (energy(s.q, s.dq) - e0).abs() / e0.abs();
    assert!(
        drift <= 1e-8,
        "relative energy drift {drift:e} after one 10 s step"
    );
}

/// Every friction model, with and without stiction, symmetric and asymmetric.
fn dissipative_configs() -> Vec<(String, PlantConfig)> {
    let asym = JointFriction {
        asymmetric: true,
        alpha0_neg: 1.5,
        alpha1_neg: 3.0,
        alpha2_neg: 0.5,
        ..JointFriction::default()
    };
    let mut out = Vec::new();
    for friction in [
        FrictionModel::None,
        FrictionModel::CoulombViscous,
        FrictionModel::Stribeck,
        FrictionModel::LuGre,
    ] {
        // LuGre has neither stiction modes nor asymmetry: one configuration suffices.
        let lugre = friction == FrictionModel::LuGre;
        let stictions: &[Stiction] = if lugre {
            &[Stiction::StickSlip]
        } else {
            &[Stiction::StickSlip, Stiction::Map]
        };
        let joint_sets: &[[JointFriction; 2]] = if lugre {
            &[[JointFriction::default(); 2]]
        } else {
            &[
                [JointFriction::default(); 2],
                [asym, JointFriction::default()],
            ]
        };
        for &stiction in stictions {
            for &joints in joint_sets {
                let cfg = PlantConfig {
                    friction,
                    stiction,
                    joints,
                    q0: [0.5, 0.8],
                    dq0: [1.0, -2.0],
                    ..PlantConfig::default()
                };
                out.push((
                    format!("{friction:?}/{stiction:?}/asym={}", joints[0].asymmetric),
                    cfg,
                ));
            }
        }
    }
    out
}

#[test]
fn friction_never_increases_the_energy_of_the_unforced_arm() {
    for (name, cfg) in dissipative_configs() {
        let mut plant = Plant::new(cfg).unwrap();
        // Mechanical energy plus, for LuGre, the energy ½ σ0 z² stored in the bristles.
        let total = |p: &Plant| {
            let s = p.state();
            let bristles: f64 = (0..2)
                .map(|i| 0.5 * cfg.joints[i].sigma0 * s.z[i] * s.z[i])
                .sum();
            energy(s.q, s.dq)
                + if cfg.friction == FrictionModel::LuGre {
                    bristles
                } else {
                    0.0
                }
        };
        let e0 = total(&plant);
        // The integrator's local error is below atol + rtol |y| ≈ 1e-8 per component per step;
        // with energy gradients of at most ~60 J per unit of q or q̇ this bounds the spurious
        // energy change per communication step by ~1e-6 J.
        let slack = 1e-6;
        let mut prev = e0;
        for k in 0..1500 {
            plant.step([0.0, 0.0], 1e-3).unwrap();
            let e = total(&plant);
            assert!(
                e <= prev + slack,
                "{name}: energy rose from {prev} J to {e} J at step {k}"
            );
            prev = e;
        }
        if cfg.friction != FrictionModel::None {
            assert!(
                prev < e0 - 1.0,
                "{name}: friction dissipated only {} J",
                e0 - prev
            );
        } else {
            assert!(
                (prev - e0).abs() < 1e-7 * e0.abs(),
                "{name}: energy changed"
            );
        }
    }
}

/// Classical 4th-order Runge-Kutta on the frictionless equations written out independently
/// (M q̈ = τ - C q̇ - G with the textbook two-link terms).
fn rk4_reference(q0: [f64; 2], dq0: [f64; 2], t_end: f64, n: usize) -> [f64; 4] {
    let f = |y: [f64; 4]| -> [f64; 4] {
        let (q1, q2, w1, w2) = (y[0], y[1], y[2], y[3]);
        let (s2, c2) = q2.sin_cos();
        let a = M2 * L1 * L2;
        let m11 = (M1 + M2) * L1 * L1 + M2 * L2 * L2 + 2.0 * a * c2;
        let m12 = M2 * L2 * L2 + a * c2;
        let m22 = M2 * L2 * L2;
        let g12 = M2 * L2 * G * (q1 + q2).cos();
        let r1 = a * s2 * (2.0 * w1 * w2 + w2 * w2) - (M1 + M2) * L1 * G * q1.cos() - g12;
        let r2 = -a * s2 * w1 * w1 - g12;
        let det = m11 * m22 - m12 * m12;
        [
            w1,
            w2,
            (m22 * r1 - m12 * r2) / det,
            (m11 * r2 - m12 * r1) / det,
        ]
    };
    let h = t_end / n as f64;
    let mut y = [q0[0], q0[1], dq0[0], dq0[1]];
    let axpy = |y: [f64; 4], k: [f64; 4], c: f64| std::array::from_fn(|i| y[i] + c * k[i]);
    for _ in 0..n {
        let k1 = f(y);
        let k2 = f(axpy(y, k1, h / 2.0));
        let k3 = f(axpy(y, k2, h / 2.0));
        let k4 = f(axpy(y, k3, h));
        y = std::array::from_fn(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    }
    y
}

/// Fixed-step convergence of `method` over `ns` steps of 1 s (designed order `order`, observed
/// slope within `slopes`) and, adaptively, an error that follows the tolerance.
fn check_integrator_order(
    method: SolverMethod,
    order: u32,
    ns: [usize; 4],
    slopes: std::ops::RangeInclusive<f64>,
) {
    let (q0, dq0) = ([-0.3, 0.8], [0.0, 0.0]);
    let t_end = 1.0;
    let reference = rk4_reference(q0, dq0, t_end, 5000);
    // Fixed steps: tolerances so loose that no step is ever rejected or shortened, the step
    // pinned by max_step and by the state's step proposal.
    let error_with = |n: usize| {
        let h = t_end / n as f64;
        let cfg = PlantConfig {
            solver: SolverSettings {
                rtol: 1e6,
                atol: 1e6,
                max_step: h,
                method,
            },
            ..frictionless(q0, dq0)
        };
        let mut plant = Plant::new(cfg).unwrap();
        let mut state = *plant.state();
        state.h_next = h;
        plant.set_state(state);
        let stats = plant.step([0.0, 0.0], t_end).unwrap();
        assert_eq!((stats.steps, stats.rejected), (n as u64, 0));
        let s = plant.state();
        (s.q[0] - reference[0])
            .abs()
            .max((s.q[1] - reference[1]).abs())
    };
    let errors: Vec<f64> = ns.iter().map(|&n| error_with(n)).collect();
    // Least-squares slope of log(error) against log(h).
    let xs: Vec<f64> = ns.iter().map(|&n| (t_end / n as f64).ln()).collect();
    let ys: Vec<f64> = errors.iter().map(|e| e.ln()).collect();
    let (mx, my) = (xs.iter().sum::<f64>() / 4.0, ys.iter().sum::<f64>() / 4.0);
    let slope = xs
        .iter()
        .zip(&ys)
        .map(|(x, y)| (x - mx) * (y - my))
        .sum::<f64>()
        / xs.iter().map(|x| (x - mx) * (x - mx)).sum::<f64>();
    assert!(
        slopes.contains(&slope),
        "{method:?}: observed order {slope:.2} (errors {errors:?}), designed order {order}"
    );
    // Adaptive mode: the error follows the tolerance.
    for tol in [1e-7, 1e-10] {
        let cfg = PlantConfig {
            solver: SolverSettings {
                rtol: tol,
                atol: tol,
                max_step: 1.0,
                method,
            },
            ..frictionless(q0, dq0)
        };
        let mut plant = Plant::new(cfg).unwrap();
        plant.step([0.0, 0.0], t_end).unwrap();
        let s = plant.state();
        let err = (s.q[0] - reference[0])
            .abs()
            .max((s.q[1] - reference[1]).abs());
        assert!(
            err < 100.0 * tol,
            "{method:?}: tolerance {tol:e} gave error {err:e}"
        );
    }
}

#[test]
fn dop853_error_shrinks_at_eighth_order() {
    check_integrator_order(SolverMethod::Dop853, 8, [10, 20, 40, 80], 7.5..=9.5);
}

#[test]
fn dopri5_error_shrinks_at_fifth_order() {
    check_integrator_order(SolverMethod::Dopri5, 5, [40, 80, 160, 320], 4.6..=5.6);
}
