//! The study behind the finite-difference settings of norm-optimal ILC (docs/learning.md):
//! G of the paper's closed-loop trial on TwoLinkArm.fmu for several δ, forward and central,
//! each against a central-difference reference, and the build time on 1 and on all workers.
//!
//! ```text
//! cargo run --release -p cosim --example fd_sensitivity -- FMU FRICTION [MEMORY.json]
//! cargo run --release -p cosim --example fd_sensitivity -- FMU FRICTION --timing
//! ```
//!
//! G is linearised about v = 0 (trial 1), or about the feedforward of MEMORY.json. With
//! `--timing` only the build times are measured (`cargo xtask bench` runs that), and the
//! last line reads `g_build_s WORKERS ONE_1 ALL_1 ONE_2 ALL_2 ...`, the seconds of each
//! alternating pair (1 worker, then all), for the bench's table.

use controller::{IlcSettings, PaperTrajectory, TrialMemory};
use cosim::master::{
    arm_sensitivity_model, ArmIlcConfig, Difference, FiniteDifference, Friction, Restart,
};
use fmi_import::Fmu;
use nalgebra::DMatrix;
use std::sync::Arc;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [fmu, friction, rest @ ..] = args.as_slice() else {
        return Err("usage: fd_sensitivity FMU FRICTION [MEMORY.json]".into());
    };
    let fmu = Fmu::open(fmu)?;
    let friction: Friction = friction.parse()?;
    let trajectory = Arc::new(PaperTrajectory::new());
    let config = ArmIlcConfig {
        friction,
        parameters: Vec::new(),
        settings: IlcSettings::paper(),
        step: 1e-3,
        restart: Restart::RestoreState,
    };
    let timing = rest.first().is_some_and(|a| a == "--timing");
    let about = match rest.first().filter(|_| !timing) {
        Some(path) => TrialMemory::load(path.as_ref())?.feedforward_all().to_vec(),
        None => vec![vec![0.0; 1001]; 2],
    };
    let all = FiniteDifference::default().workers;
    let build = |delta: f64, difference: Difference, workers: usize| {
        let method = FiniteDifference {
            delta,
            difference,
            workers,
        };
        let model = arm_sensitivity_model(&fmu, trajectory.clone(), &config, &[], method)?;
        let lin = model.linearise(&about)?;
        Ok::<_, Box<dyn std::error::Error>>((lin.sensitivity.matrix().clone(), lin.elapsed))
    };
    let relative = |a: &DMatrix<f64>, b: &DMatrix<f64>| (a - b).norm() / b.norm();
    // Build time: alternating 1 worker / all workers, 3 pairs, medians (below).
    if !timing {
        delta_table(&build, &relative, all)?;
    }
    let (mut one, mut many) = (Vec::new(), Vec::new());
    let mut pairs = String::new();
    for _ in 0..3 {
        one.push(build(1e-4, Difference::Forward, 1)?.1.as_secs_f64());
        many.push(build(1e-4, Difference::Forward, all)?.1.as_secs_f64());
        pairs += &format!(" {} {}", one[one.len() - 1], many[many.len() - 1]);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (t1, tn) = (median(&mut one), median(&mut many));
    println!(
        "G build (forward, δ = 1e-4): 1 worker {t1:.3} s, {all} workers {tn:.3} s, ratio {:.2}",
        t1 / tn
    );
    println!("g_build_s {all}{pairs}");
    Ok(())
}

type Build<'a> = dyn Fn(
        f64,
        Difference,
        usize,
    ) -> Result<(DMatrix<f64>, std::time::Duration), Box<dyn std::error::Error>>
    + 'a;

/// Prints G's relative error against δ, forward and central.
fn delta_table(
    build: &Build<'_>,
    relative: &dyn Fn(&DMatrix<f64>, &DMatrix<f64>) -> f64,
    all: usize,
) -> Result<(), Box<dyn std::error::Error>> {
    let (reference, _) = build(1e-4, Difference::Central, all)?;
    println!("reference: central δ = 1e-4; relative error ‖G − G_ref‖_F / ‖G_ref‖_F");
    println!("{:>8}  {:>12}  {:>12}", "δ", "forward", "central");
    for delta in [1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7] {
        let (forward, _) = build(delta, Difference::Forward, all)?;
        let (central, _) = build(delta, Difference::Central, all)?;
        println!(
            "{delta:>8.0e}  {:>12.3e}  {:>12.3e}",
            relative(&forward, &reference),
            relative(&central, &reference)
        );
    }
    Ok(())
}
