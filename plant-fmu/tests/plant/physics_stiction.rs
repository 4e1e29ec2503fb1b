//! Stick-slip: joints at rest stick exactly while the holding torque from the coupled dynamics
//! is within the breakaway torque, break away as soon as it is exceeded, and velocity zero
//! crossings are located to 1e-9 s (checked against closed-form crossing times).

use plant_fmu::physics::{ArmParams, FrictionModel, JointFriction, Plant, PlantConfig, Stiction};

const M1: f64 = 6.0;
const M2: f64 = 4.0;
const L1: f64 = 0.4;
const L2: f64 = 0.4;
const G: f64 = 9.8;

/// Gravity torques of the paper's arm, written out here.
fn gravity(q: [f64; 2]) -> [f64; 2] {
    let g2 = M2 * L2 * G * (q[0] + q[1]).cos();
    [(M1 + M2) * L1 * G * q[0].cos() + g2, g2]
}

/// Inertia matrix entries (M11, M12, M22) of the paper's arm.
fn inertia(q2: f64) -> (f64, f64, f64) {
    let c2 = q2.cos();
    let m22 = M2 * L2 * L2;
    (
        (M1 + M2) * L1 * L1 + m22 + 2.0 * M2 * L1 * L2 * c2,
        m22 + M2 * L1 * L2 * c2,
        m22,
    )
}

/// τ - (M q̈ + C q̇ + G): the torque that friction must supply, from the equations of motion.
fn friction_from_equations(q: [f64; 2], dq: [f64; 2], ddq: [f64; 2], tau: [f64; 2]) -> [f64; 2] {
    let (m11, m12, m22) = inertia(q[1]);
    let h = M2 * L1 * L2 * q[1].sin();
    let c = [
        -h * (2.0 * dq[0] * dq[1] + dq[1] * dq[1]),
        h * dq[0] * dq[0],
    ];
    let g = gravity(q);
    [
        tau[0] - m11 * ddq[0] - m12 * ddq[1] - c[0] - g[0],
        tau[1] - m12 * ddq[0] - m22 * ddq[1] - c[1] - g[1],
    ]
}

fn paper(stiction: Stiction) -> PlantConfig {
    PlantConfig {
        stiction,
        ..PlantConfig::default()
    }
}

fn plus(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] + b[0], a[1] + b[1]]
}

#[test]
fn both_joints_stay_exactly_at_rest_below_breakaway() {
    let cfg = paper(Stiction::StickSlip);
    assert_eq!((cfg.q0, cfg.dq0), ([-1.0, 1.0], [0.0, 0.0]));
    let tau = plus(gravity(cfg.q0), [3.0, -3.0]);
    let mut plant = Plant::new(cfg).unwrap();
    for k in 0..1000 {
        plant.step(tau, 1e-3).unwrap();
        let s = plant.state();
        assert!(
            s.q == cfg.q0 && s.dq == [0.0, 0.0],
            "moved at step {k}: {s:?}"
        );
        assert_eq!(s.stuck, [true, true]);
    }
    // Friction holds exactly the net torque τ - G.
    let out = plant.outputs(tau);
    assert!(
        (out.tau_f[0] - 3.0).abs() < 1e-12 && (out.tau_f[1] + 3.0).abs() < 1e-12,
        "{out:?}"
    );
    assert_eq!(plant.accelerations(tau), [0.0, 0.0]);
}

#[test]
fn joint_one_breaks_away_while_joint_two_is_held_by_the_coupled_dynamics() {
    let cfg = paper(Stiction::StickSlip);
    let tau = plus(gravity(cfg.q0), [5.0, 0.0]);
    let mut plant = Plant::new(cfg).unwrap();
    // At breakaway joint 1 slides against α0 + α1 = 4.5 with joint 2 held (q̈2 = 0):
    // M11 q̈1 = 5 - 4.5, and joint 2 needs the holding torque -M21 q̈1, well inside ±4.5.
    let (m11, m12, _) = inertia(cfg.q0[1]);
    let a1 = 0.5 / m11;
    let ddq = plant.accelerations(tau);
    assert!(
        (ddq[0] - a1).abs() < 1e-12 && ddq[1] == 0.0,
        "{ddq:?} vs ({a1}, 0)"
    );
    let out = plant.outputs(tau);
    assert!((out.tau_f[0] - 4.5).abs() < 1e-12, "{out:?}");
    assert!((out.tau_f[1] + m12 * a1).abs() < 1e-12, "{out:?}");
    let mut moved = false;
    for _ in 0..200 {
        plant.step(tau, 1e-3).unwrap();
        let s = *plant.state();
        assert_eq!((s.q[1], s.dq[1]), (1.0, 0.0), "joint 2 must stay stuck");
        moved |= s.dq[0] > 0.0;
        // The state satisfies the equations of motion with joint 2's constraint torque.
        let ddq = plant.accelerations(tau);
        let want = friction_from_equations(s.q, s.dq, ddq, tau);
        let out = plant.outputs(tau);
        for i in 0..2 {
            assert!((out.tau_f[i] - want[i]).abs() < 1e-9, "{out:?} vs {want:?}");
        }
        assert!(out.tau_f[1].abs() <= 4.5);
    }
    assert!(
        moved && plant.state().q[0] > cfg.q0[0],
        "joint 1 did not break away"
    );
    // Without stiction the arm drifts under the sub-breakaway torque.
    let tau = plus(gravity(cfg.q0), [3.0, -3.0]);
    let mut plant = Plant::new(paper(Stiction::Map)).unwrap();
    for _ in 0..1000 {
        plant.step(tau, 1e-3).unwrap();
    }
    let s = plant.state();
    let drift = (s.q[0] - cfg.q0[0]).abs().max((s.q[1] - cfg.q0[1]).abs());
    assert!(drift > 1e-4, "map mode drifted only {drift} rad in 1 s");
}

#[test]
fn breakaway_threshold_is_sharp_and_direction_dependent() {
    let asym = JointFriction {
        asymmetric: true,
        alpha0_neg: 1.0,
        alpha1_neg: 1.5,
        ..JointFriction::default()
    };
    let cfg = PlantConfig {
        joints: [asym, JointFriction::default()],
        ..paper(Stiction::StickSlip)
    };
    let g = gravity(cfg.q0);
    // (push on joint 1, breakaway in that direction)
    for (dir, limit) in [(1.0, 4.5), (-1.0, 2.5)] {
        for (excess, moves) in [(-1e-9, false), (1e-6, true)] {
            let tau = plus(g, [dir * (limit + excess), 0.0]);
            let mut plant = Plant::new(cfg).unwrap();
            plant.step(tau, 1e-3).unwrap();
            let dq1 = plant.state().dq[0];
            if moves {
                assert!(
                    dir * dq1 > 0.0,
                    "push {} in direction {dir}: dq1 = {dq1}",
                    limit + excess
                );
            } else {
                assert_eq!(
                    dq1,
                    0.0,
                    "push {} in direction {dir} moved the joint",
                    limit + excess
                );
            }
        }
    }
}

/// A joint braked by friction alone: gravity off, joint 2 held by a large breakaway torque, so
/// joint 1 obeys M11 q̈1 = τ1 - fv q̇1 - fc sgn q̇1 with constant M11.
fn braked_joint(v0: f64, fv: f64) -> PlantConfig {
    let j1 = JointFriction {
        fc: 2.0,
        fv,
        ..JointFriction::default()
    };
    let j2 = JointFriction {
        fc: 50.0,
        ..JointFriction::default()
    };
    PlantConfig {
        arm: ArmParams {
            g: 0.0,
            ..ArmParams::default()
        },
        friction: FrictionModel::CoulombViscous,
        joints: [j1, j2],
        dq0: [v0, 0.0],
        ..paper(Stiction::StickSlip)
    }
}

/// The crossing time the plant locates: the shortest communication step `h` after which the
/// velocity of joint 1 has passed zero, found by bisection on `h`.
fn located_crossing(cfg: PlantConfig, tau: [f64; 2], mut lo: f64, mut hi: f64) -> f64 {
    let passed = |h: f64| {
        let mut plant = Plant::new(cfg).unwrap();
        plant.step(tau, h).unwrap();
        plant.state().dq[0] <= 0.0
    };
    assert!(!passed(lo) && passed(hi));
    while hi - lo > 1e-13 {
        let mid = 0.5 * (lo + hi);
        if passed(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

#[test]
fn velocity_zero_crossings_are_located_to_a_nanosecond() {
    let v0 = 0.5;
    // With viscous friction the velocity decays exponentially,
    // q̇1(t) = (v0 + b / fv) e^(-fv t / M11) - b / fv with b = fc - τ1, and crosses zero at
    // t* = (M11 / fv) ln(1 + fv v0 / b).
    let fv = 1.0;
    let cfg = braked_joint(v0, fv);
    let (m11, _, _) = inertia(cfg.q0[1]);
    for tau1 in [0.5, -3.0] {
        let b = cfg.joints[0].fc - tau1;
        let t_star = m11 / fv * (1.0 + fv * v0 / b).ln();
        let t_loc = located_crossing(cfg, [tau1, 0.0], 0.5 * t_star, 2.0 * t_star);
        let err = (t_loc - t_star).abs();
        assert!(
            err < 1e-9,
            "fv = {fv}, τ1 = {tau1}: crossing at {t_loc} s, exact {t_star} s (error {err:e} s)"
        );
    }
    let cfg = braked_joint(v0, 0.0);
    let (m11, _, _) = inertia(cfg.q0[1]);
    let fc = cfg.joints[0].fc;
    // τ1 = 0.5 < fc: the joint stops at t* = v0 M11 / (fc - τ1) and sticks;
    // τ1 = -3 > fc in magnitude: it stops at t* = v0 M11 / (fc + 3) and reverses.
    for tau1 in [0.5, -3.0] {
        let tau = [tau1, 0.0];
        let t_star = v0 * m11 / (fc - tau1);
        let t_loc = located_crossing(cfg, tau, 0.5 * t_star, 2.0 * t_star);
        let err = (t_loc - t_star).abs();
        assert!(
            err < 1e-9,
            "τ1 = {tau1}: crossing at {t_loc} s, exact {t_star} s (error {err:e} s)"
        );

        // In 1 ms communication steps the joint stops (or turns) without chattering: exactly one
        // event, then sticking exactly or reversing with the reverse deceleration.
        let mut plant = Plant::new(cfg).unwrap();
        let mut events = 0;
        let n = (2.0 * t_star / 1e-3) as usize;
        for _ in 0..n {
            events += plant.step(tau, 1e-3).unwrap().events;
        }
        assert_eq!(events, 1, "τ1 = {tau1}");
        let s = plant.state();
        let t = n as f64 * 1e-3;
        let q_stop = cfg.q0[0] + 0.5 * v0 * t_star;
        if tau1.abs() < fc {
            assert_eq!(s.dq[0], 0.0);
            assert!(
                (s.q[0] - q_stop).abs() < 1e-9,
                "stopped at {} instead of {q_stop}",
                s.q[0]
            );
        } else {
            let a = (tau1 + fc) / m11;
            let (v, q) = (a * (t - t_star), q_stop + 0.5 * a * (t - t_star).powi(2));
            assert!(
                (s.dq[0] - v).abs() < 1e-9 && (s.q[0] - q).abs() < 1e-9,
                "{s:?} vs {v}, {q}"
            );
        }
        assert_eq!((s.q[1], s.dq[1]), (cfg.q0[1], 0.0));
    }
}

#[test]
fn a_held_joint_breaks_away_exactly_when_its_holding_torque_reaches_breakaway() {
    // Joint 1 is driven hard from rest; the torque that holds joint 2 grows through the
    // coupling (inertia, centrifugal and gravity terms) until joint 2 breaks away.
    let cfg = paper(Stiction::StickSlip);
    let tau = plus(gravity(cfg.q0), [15.0, 0.0]);
    let broke = |h: f64| {
        let mut plant = Plant::new(cfg).unwrap();
        plant.step(tau, h).unwrap();
        plant.state().dq[1] != 0.0
    };
    let (mut lo, mut hi) = (1e-3, 1.0);
    assert!(
        !broke(lo) && broke(hi),
        "joint 2 must break away within 1 s"
    );
    while hi - lo > 1e-12 {
        let mid = 0.5 * (lo + hi);
        if broke(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let mut plant = Plant::new(cfg).unwrap();
    plant.step(tau, lo).unwrap();
    let s = *plant.state();
    assert_eq!(s.dq[1], 0.0);
    assert!(s.dq[0] > 0.0);
    let held = plant.outputs(tau).tau_f[1];
    // At the last moment before breakaway the holding torque (from the equations of motion
    // with q̈2 = 0) is at the breakaway torque 4.5.
    let ddq1 = plant.accelerations(tau)[0];
    let from_eom = friction_from_equations(s.q, s.dq, [ddq1, 0.0], tau)[1];
    assert!((held - from_eom).abs() < 1e-9);
    assert!(
        (held.abs() - 4.5).abs() < 1e-6,
        "held {held} N·m just before breakaway at t = {lo}"
    );
}
