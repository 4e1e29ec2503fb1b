//! Friction torques of every model against the formulas, written out here independently, and
//! the behaviour of the LuGre model (pre-sliding, stable stiff integration at 1 ms).

use plant_fmu::physics::{
    FrictionModel, JointFriction, Plant, PlantConfig, PlantState, SolverSettings, Stiction,
};

const VELOCITIES: [f64; 10] = [-5.0, -1.3, -0.4, -0.05, -1e-4, 1e-4, 0.05, 0.4, 1.3, 5.0];

/// A second joint with parameters different from the defaults, so per-joint parameters are
/// exercised, with asymmetric Stribeck values.
fn other_joint() -> JointFriction {
    JointFriction {
        fc: 1.5,
        fv: 0.3,
        alpha0: 1.0,
        alpha1: 3.0,
        alpha2: 0.5,
        beta1: 4.0,
        beta2: 0.7,
        asymmetric: true,
        alpha0_neg: 2.0,
        alpha1_neg: 1.0,
        alpha2_neg: 1.5,
        sigma0: 5e3,
        sigma1: 40.0,
        fs: 2.5,
        vs: 0.2,
    }
}

fn sign(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

fn coulomb_viscous(j: &JointFriction, v: f64) -> f64 {
    j.fv * v + j.fc * sign(v)
}

fn stribeck(j: &JointFriction, v: f64) -> f64 {
    let (a0, a1, a2) = if j.asymmetric && v < 0.0 {
        (j.alpha0_neg, j.alpha1_neg, j.alpha2_neg)
    } else {
        (j.alpha0, j.alpha1, j.alpha2)
    };
    let w = v.abs();
    (a0 + a1 * (-j.beta1 * w).exp() + a2 * (1.0 - (-j.beta2 * w).exp())) * sign(v)
}

fn lugre(j: &JointFriction, v: f64, z: f64) -> f64 {
    let g = j.fc + (j.fs - j.fc) * (-(v / j.vs).powi(2)).exp();
    let zdot = v - j.sigma0 * v.abs() / g * z;
    j.sigma0 * z + j.sigma1 * zdot + j.fv * v
}

fn plant_at(friction: FrictionModel, stiction: Stiction, dq: [f64; 2], z: [f64; 2]) -> Plant {
    let mut plant = Plant::new(PlantConfig {
        friction,
        stiction,
        joints: [JointFriction::default(), other_joint()],
        q0: [0.3, -0.6],
        dq0: dq,
        ..PlantConfig::default()
    })
    .unwrap();
    plant.set_state(PlantState {
        z,
        ..*plant.state()
    });
    plant
}

fn assert_close(got: f64, want: f64, what: &str) {
    assert!(
        (got - want).abs() <= 1e-12 * (1.0 + want.abs()),
        "{what}: got {got}, formula gives {want}"
    );
}

#[test]
fn static_friction_torques_follow_the_formulas() {
    type Formula = fn(&JointFriction, f64) -> f64;
    let cases: [(FrictionModel, Formula); 3] = [
        (FrictionModel::None, |_, _| 0.0),
        (FrictionModel::CoulombViscous, coulomb_viscous),
        (FrictionModel::Stribeck, stribeck),
    ];
    let joints = [JointFriction::default(), other_joint()];
    for (model, formula) in cases {
        for stiction in [Stiction::StickSlip, Stiction::Map] {
            for (k, &v) in VELOCITIES.iter().enumerate() {
                // The joints move at different speeds and in different directions.
                let w = VELOCITIES[VELOCITIES.len() - 1 - k] * 0.7;
                let plant = plant_at(model, stiction, [v, w], [0.0; 2]);
                // The torque input does not change the friction of moving joints.
                for tau in [[0.0, 0.0], [50.0, -20.0]] {
                    let out = plant.outputs(tau);
                    let what = format!("{model:?}/{stiction:?} at q̇ = ({v}, {w})");
                    assert_close(out.tau_f[0], formula(&joints[0], v), &what);
                    assert_close(out.tau_f[1], formula(&joints[1], w), &what);
                }
                assert_close(
                    joints[1].map_torque(model, w),
                    formula(&joints[1], w),
                    "map_torque",
                );
            }
        }
    }
}

#[test]
fn paper_case_values() {
    // The paper's case 1: F = q̇ + 2 sgn q̇; case 2 at the breakaway and at high speed.
    let j = JointFriction::default();
    assert_close(
        j.map_torque(FrictionModel::CoulombViscous, 0.5),
        2.5,
        "case 1",
    );
    assert_close(
        j.map_torque(FrictionModel::CoulombViscous, -3.0),
        -5.0,
        "case 1",
    );
    assert_close(j.map_torque(FrictionModel::Stribeck, 1e-12), 4.5, "α0 + α1");
    assert_close(j.map_torque(FrictionModel::Stribeck, -1e3), -4.5, "α0 + α2");
    assert_close(j.breakaway(FrictionModel::Stribeck, 1.0), 4.5, "breakaway");
    assert_close(
        j.breakaway(FrictionModel::CoulombViscous, -1.0),
        2.0,
        "breakaway",
    );
    let o = other_joint();
    assert_close(
        o.breakaway(FrictionModel::Stribeck, 1.0),
        4.0,
        "breakaway +",
    );
    assert_close(
        o.breakaway(FrictionModel::Stribeck, -1.0),
        3.0,
        "breakaway -",
    );
    // The static map with sgn 0 = 0.
    for model in [FrictionModel::CoulombViscous, FrictionModel::Stribeck] {
        assert_eq!(j.map_torque(model, 0.0), 0.0);
        let plant = plant_at(model, Stiction::Map, [0.0, 0.0], [0.0; 2]);
        assert_eq!(plant.outputs([1.0, 1.0]).tau_f, [0.0, 0.0]);
    }
}

#[test]
fn lugre_torque_follows_the_formula() {
    let joints = [JointFriction::default(), other_joint()];
    for &v in &VELOCITIES {
        for z in [-3e-4, -1e-5, 0.0, 2e-4, 5e-4] {
            let plant = plant_at(
                FrictionModel::LuGre,
                Stiction::StickSlip,
                [v, -v],
                [z, -z / 2.0],
            );
            let out = plant.outputs([10.0, 10.0]);
            let what = format!("LuGre at v = {v}, z = {z}");
            assert_close(out.tau_f[0], lugre(&joints[0], v, z), &what);
            assert_close(out.tau_f[1], lugre(&joints[1], -v, -z / 2.0), &what);
            assert_close(
                joints[1].lugre_torque(-v, -z / 2.0),
                lugre(&joints[1], -v, -z / 2.0),
                &what,
            );
        }
    }
    // At constant velocity the bristles settle where ż = 0: the steady-state map.
    let j = JointFriction::default();
    for &v in &VELOCITIES {
        let g = j.fc + (j.fs - j.fc) * (-(v / j.vs).powi(2)).exp();
        let z_ss = g * sign(v) / j.sigma0;
        assert_close(
            j.lugre_torque(v, z_ss),
            j.map_torque(FrictionModel::LuGre, v),
            "steady state",
        );
        assert_close(
            j.map_torque(FrictionModel::LuGre, v),
            g * sign(v) + j.fv * v,
            "steady map",
        );
    }
}

fn lugre_config(q0: [f64; 2], dq0: [f64; 2]) -> PlantConfig {
    PlantConfig {
        friction: FrictionModel::LuGre,
        q0,
        dq0,
        ..PlantConfig::default()
    }
}

#[test]
fn lugre_holds_below_breakaway_with_presliding_deflection_only() {
    let cfg = lugre_config([-1.0, 1.0], [0.0, 0.0]);
    let g = cfg.arm.gravity(cfg.q0);
    let j = cfg.joints[0];
    // Below the static level Fs = 3: the bristles deflect, the joints do not slide.
    let mut plant = Plant::new(cfg).unwrap();
    let tau = [g[0] + 2.0, g[1] - 2.0];
    for _ in 0..500 {
        plant.step(tau, 1e-3).unwrap();
    }
    let half = *plant.state();
    for _ in 0..500 {
        plant.step(tau, 1e-3).unwrap();
    }
    let s = *plant.state();
    let z_max = j.fs / j.sigma0;
    for i in 0..2 {
        let dq = s.q[i] - cfg.q0[i];
        // Pre-sliding: the bristles take the load with a deflection of order Fs / σ0 (while they
        // deflect, a fraction σ0 |z| / g of the motion slips, so the displacement somewhat
        // exceeds z itself), and the joint then comes to rest: apart from the slow creep the
        // LuGre model is known for (its slip rate fades with the velocity), no drift.
        assert!(dq.abs() < 3.0 * z_max, "joint {} slid by {dq} rad", i + 1);
        assert!(
            dq.abs() > 0.5 * 2.0 / j.sigma0,
            "joint {} did not deflect ({dq})",
            i + 1
        );
        assert!(
            s.dq[i].abs() < 1e-6,
            "joint {} still moves at {} rad/s",
            i + 1,
            s.dq[i]
        );
        let drift = s.q[i] - half.q[i];
        assert!(
            drift.abs() < 1e-2 * z_max,
            "joint {} drifts by {drift} rad in 0.5 s",
            i + 1
        );
    }
    // Above it joint 1 slides.
    let mut plant = Plant::new(cfg).unwrap();
    for _ in 0..300 {
        plant.step([g[0] + 5.0, g[1]], 1e-3).unwrap();
    }
    assert!(
        plant.state().q[0] - cfg.q0[0] > 1e-3,
        "joint 1 did not break away"
    );
}

#[test]
fn lugre_integrates_stably_and_accurately_at_one_millisecond() {
    // Fast sliding with reversals: the bristle mode is stiff (σ0 |v| / g up to ~2e4 s⁻¹).
    let cfg = lugre_config([0.5, 0.8], [1.0, -2.0]);
    let mut plant = Plant::new(cfg).unwrap();
    let mut steps = 0;
    for _ in 0..500 {
        steps += plant.step([0.0, 0.0], 1e-3).unwrap().steps;
    }
    let s = *plant.state();
    assert!(s.q.iter().chain(&s.dq).chain(&s.z).all(|x| x.is_finite()));
    // Far fewer internal steps than an explicit method's stability limit (h < ~1e-4 s) needs.
    assert!(
        steps < 3000,
        "{steps} internal steps for 500 communication steps"
    );
    // Compare with a run at much tighter tolerance.
    let tight = PlantConfig {
        solver: SolverSettings {
            rtol: 1e-12,
            atol: 1e-14,
            ..SolverSettings::default()
        },
        ..cfg
    };
    let mut reference = Plant::new(tight).unwrap();
    for _ in 0..500 {
        reference.step([0.0, 0.0], 1e-3).unwrap();
    }
    let r = reference.state();
    for i in 0..2 {
        assert!(
            (s.q[i] - r.q[i]).abs() < 1e-7,
            "q{} off by {}",
            i + 1,
            s.q[i] - r.q[i]
        );
    }
}

/// The arm released at rest at q = (-1, 1) with τ = 0 under `friction`: q after each of
/// `steps` communication steps of 1 ms.
fn fall(friction: FrictionModel, joint: JointFriction, steps: usize) -> Vec<[f64; 2]> {
    let mut plant = Plant::new(PlantConfig {
        friction,
        joints: [joint; 2],
        ..PlantConfig::default()
    })
    .unwrap();
    (0..steps)
        .map(|_| {
            plant.step([0.0; 2], 1e-3).unwrap();
            plant.state().q
        })
        .collect()
}

#[test]
fn a_huge_stribeck_beta_runs_as_its_coulomb_limit() {
    // As β → ∞ the map becomes Coulomb friction at α0 + α2 in motion, with breakaway at
    // α0 + α1. The paper's values have α1 = α2, so the limit is Coulomb + viscous with
    // fc = α0 + α2 and fv = 0. A β of 1e16 overflowed the map's continuation past v = 0 at
    // the first velocity reversal (t = 0.598 s) and the step failed.
    let paper = JointFriction::default();
    assert_eq!(paper.alpha1, paper.alpha2);
    let stribeck = fall(
        FrictionModel::Stribeck,
        JointFriction {
            beta1: 1e16,
            beta2: 1e16,
            ..paper
        },
        2000,
    );
    let coulomb = fall(
        FrictionModel::CoulombViscous,
        JointFriction {
            fc: paper.alpha0 + paper.alpha2,
            fv: 0.0,
            ..paper
        },
        2000,
    );
    // Both are integrated to rtol 1e-10; the maps differ only for |v| below ~1e-15 rad/s.
    for (k, (a, b)) in stribeck.iter().zip(&coulomb).enumerate() {
        for j in 0..2 {
            assert!(
                (a[j] - b[j]).abs() < 1e-9,
                "step {k}, q{}: {} against {}",
                j + 1,
                a[j],
                b[j]
            );
        }
    }
    // The run passes reversals: the arm swings back at least once on joint 1.
    let q1: Vec<f64> = stribeck.iter().map(|q| q[0]).collect();
    assert!(q1.windows(3).any(|w| (w[1] - w[0]) * (w[2] - w[1]) < 0.0));
}
