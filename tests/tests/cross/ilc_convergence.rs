//! 30 trials of the paper's experiment per friction case (in-process plant, stick-slip),
//! checked against the contraction the learning law guarantees.
//!
//! Threshold: linearize the closed loop of joint j around the trajectory, M_j ë + Kv ė + Kp e
//! = −δv (δv = v − v*, v* the perfectly compensating feedforward, friction included). The
//! PD update v_{i+1} = v_i + L (ė_i + Λ e_i) then maps δv_{i+1} = (1 − L (s + Λ) G(s)) δv_i
//! with G(s) = 1 / (M s² + Kv s + Kp). For joint 1 (Kp = 160, Kv = 80, M ≈ 3 kg m² for the
//! paper's arm) the factor is 1 − LΛ/Kp = 0.9125 at DC and |·| ≈ 0.924 at the trajectory's
//! 1 Hz; joint 2 (Kp = 80, Kv = 40) contracts faster. The slowest mode therefore shrinks by
//! at least 0.93 per trial, so after 29 updates error_l1(30) ≤ 0.93^29 error_l1(1) ≈ 0.12
//! error_l1(1); friction only moves v*, not the rate. Every trial must also improve on the
//! previous one (all modes contract).

use ilcosim_tests::paper_error_l1;
use plant_fmu::physics::FrictionModel;

/// Per-trial contraction bound of the slowest mode (joint 1 at 1 Hz, rounded up).
const CONTRACTION: f64 = 0.93;

fn check_case(friction: FrictionModel) {
    let e = paper_error_l1(friction, 30);
    // Trial 1 is PD feedback alone; the paper's Fig. 4/5 and an independent RK4 computation
    // put its error near 0.26.
    assert!(
        (0.2..0.33).contains(&e[0]),
        "{friction:?}: error_l1(1) = {}",
        e[0]
    );
    for (i, pair) in e.windows(2).enumerate() {
        assert!(
            pair[1] < pair[0],
            "{friction:?}: error_l1 grew from trial {} ({}) to {} ({})",
            i + 1,
            pair[0],
            i + 2,
            pair[1]
        );
    }
    let bound = CONTRACTION.powi(29) * e[0];
    eprintln!(
        "{friction:?}: error_l1(1) = {:.4e}, error_l1(30) = {:.4e} (bound {bound:.4e}, ratio {:.3})",
        e[0],
        e[29],
        e[29] / e[0]
    );
    assert!(
        e[29] <= bound,
        "{friction:?}: error_l1(30) = {} > {bound}",
        e[29]
    );
}

#[test]
fn coulomb_viscous_converges_at_the_laws_rate() {
    check_case(FrictionModel::CoulombViscous);
}

#[test]
fn stribeck_converges_at_the_laws_rate() {
    check_case(FrictionModel::Stribeck);
}
