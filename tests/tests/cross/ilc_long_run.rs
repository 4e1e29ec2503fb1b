//! The paper's targets over 400 trials of the in-process plant (stick-slip, paper's law):
//! error_l1(100) ≤ error_l1(1) / 500 in both friction cases, decreasing over the first 100
//! trials, and no growth through trial 400 (no later trial worse than trial 100).
//!
//! The 1/500 target comes from the issue (an independent RK4 computation reaches ≈ 2e-4 from
//! ≈ 0.26, 1/1300); with the contraction ≈ 0.92 per trial of the slowest mode (see
//! `ilc_convergence.rs`) 99 updates alone would give 0.92^99 ≈ 2.6e-4, so the target leaves
//! room for the residual the zero-order hold leaves near t = 0.

use ilcosim_tests::paper_error_l1;
use plant_fmu::physics::FrictionModel;

fn check(friction: FrictionModel) {
    let e = paper_error_l1(friction, 400);
    let ratio = e[99] / e[0];
    let worst_later = e[100..].iter().copied().fold(0.0, f64::max);
    eprintln!(
        "{friction:?}: error_l1 1 {:.4e}, 100 {:.4e} (1/{:.0}), 400 {:.4e}, worst after 100 {worst_later:.4e}",
        e[0],
        e[99],
        1.0 / ratio,
        e[399]
    );
    assert!(
        ratio <= 1.0 / 500.0,
        "{friction:?}: error_l1(100)/error_l1(1) = {ratio}"
    );
    if let Some(i) = e[..100].windows(2).position(|w| w[1] >= w[0]) {
        panic!(
            "{friction:?}: error_l1 did not decrease from trial {} to {}",
            i + 1,
            i + 2
        );
    }
    assert!(
        worst_later <= e[99],
        "{friction:?}: error_l1 grew after trial 100 to {worst_later} (trial 100: {})",
        e[99]
    );
}

#[test]
fn coulomb_viscous_reaches_the_papers_target_without_growth() {
    check(FrictionModel::CoulombViscous);
}

#[test]
fn stribeck_reaches_the_papers_target_without_growth() {
    check(FrictionModel::Stribeck);
}
