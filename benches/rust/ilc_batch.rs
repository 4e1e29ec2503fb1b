//! The in-process side of `cargo xtask bench`'s row 8: the trials that
//! `cosim ilc --friction stribeck --trials N [--q-filter HZ]` computes, run in this process
//! and timed without anything around them — no results directory, no progress bar, no
//! plots. Through TwoLinkArm.fmu and the importer, with the law `pd` built as `cosim ilc`
//! builds it (`Laws::builtin`), the paper's settings and trajectory, h = 1 ms.
//!
//! `cargo bench -p ilcosim-benches --bench ilc_batch -- --trials N [--q-filter HZ]` writes
//! `<ILCOSIM_BENCH_OUT>/ilc_batch.txt`: `ilc_batch.seconds` (the trials alone: the FMU is
//! opened and the experiment set up before the clock starts) and `ilc_batch.error_l1` (the
//! last trial's), which `xtask bench` compares bit for bit with the last row of the
//! `summary.csv` of `cosim ilc`, so that both sides did the same work.

#[allow(dead_code)] // each benchmark uses a part
mod common;

use common::{fmu_path, Figures};
use controller::{IlcSettings, PaperTrajectory};
use cosim::master::{arm_experiment_with_law, ArmIlcConfig, Friction, LawSpec, Laws, Restart};
use fmi_import::Fmu;
use std::collections::BTreeMap;
use std::convert::Infallible;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Instant;

/// The value after `flag` in the arguments, parsed.
fn option<T: std::str::FromStr>(args: &[String], flag: &str) -> Option<T> {
    let at = args.iter().position(|a| a == flag)?;
    let value = args
        .get(at + 1)
        .unwrap_or_else(|| panic!("{flag} needs a value"));
    Some(
        value
            .parse()
            .unwrap_or_else(|_| panic!("{flag} {value}: not a valid value")),
    )
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let trials: u64 = option(&args, "--trials").expect("--trials N is required");
    let h = 1e-3;
    let settings = IlcSettings {
        q_filter_hz: option(&args, "--q-filter"),
        ..IlcSettings::paper()
    };
    let law = Laws::builtin()
        .build(&LawSpec {
            name: "pd",
            settings: &settings,
            step: h,
            params: &BTreeMap::new(),
        })
        .expect("the pd law");
    let config = ArmIlcConfig {
        friction: "stribeck".parse::<Friction>().unwrap(),
        parameters: Vec::new(),
        settings,
        step: h,
        restart: Restart::RestoreState,
    };
    let fmu = Fmu::open(fmu_path()).expect("open TwoLinkArm.fmu (run `cargo xtask fmu`)");
    let trajectory = Arc::new(PaperTrajectory::new());
    let mut experiment = arm_experiment_with_law(&fmu, "plant", trajectory, &config, law, None)
        .expect("set up the experiment");
    let mut error_l1 = f64::NAN;
    let start = Instant::now();
    experiment
        .run(trials, &AtomicBool::new(false), |o| {
            error_l1 = o.metrics.error_l1;
            Ok::<(), Infallible>(())
        })
        .expect("the trials");
    let seconds = start.elapsed().as_secs_f64();
    let mut figures = Figures::default();
    figures.put("ilc_batch.seconds", &[seconds]);
    figures.put("ilc_batch.error_l1", &[error_l1]);
    figures.write("ilc_batch");
}
