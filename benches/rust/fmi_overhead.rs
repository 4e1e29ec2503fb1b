//! Criterion benchmarks of what FMI costs: one ILC trial through TwoLinkArm.fmu against the
//! same trial on the plant library linked in-process, and one communication step's FMI
//! calls on a trivial step. Medians go to `<ILCOSIM_BENCH_OUT>/fmi_overhead.txt` for
//! `cargo xtask bench`; criterion's own reports to `<ILCOSIM_BENCH_OUT>/criterion`.
//!
//! - `ilc_trial/fmu`, `ilc_trial/in_process`: trial 1 of the paper's experiment (Stribeck
//!   friction with stick-slip, h = 1 ms, 1000 steps, paper gains and trajectory): restart,
//!   1000 × (get outputs, controller, set inputs, do_step), the learning update. A fresh
//!   experiment per iteration (set up outside the timing), so every iteration runs the same
//!   trial; both give bitwise the same error_l1 (checked first), i.e. the same work.
//! - `ilc_trial.interleaved`: the same two trials timed alternately, pair by pair (one of
//!   each, in the order FMU first and in-process first by turns), after criterion's runs.
//!   The host of the 2-core VM changes its speed by up to 1.7× within minutes; criterion
//!   measures one side for seconds and then the other, so its two medians can come from
//!   different speeds. Within a pair the speed is the same, so the median of the per-pair
//!   ratios is ratio 1 as `cargo xtask bench` reports it (from the durations written here).
//! - `fmi_step/*`: a trivial step — the frictionless arm without gravity, at rest, τ = 0,
//!   h = 1 ms: the state never changes, so the integrator takes one internal step per
//!   communication step (its error estimate is zero) and the cost is the fixed cost of a
//!   step. `fmu` = set_reals(τ1, τ2) + do_step + get_reals(q1, q2, q̇1, q̇2) through the
//!   importer; `in_process` = `Plant::step` plus reading the state; `calls_only` =
//!   set_reals + get_reals without stepping. fmu − in_process is the FMI overhead of a step.
//! - `simulate/fmu`: what `cosim simulate` computes for TwoLinkArm.fmu, in process: its default
//!   experiment (0 to 1 s, h = 1 ms, no input), set up from the open FMU (instantiation,
//!   initialization), every Real output recorded at start and after each step, terminated.
//!   `benches/python/fmpy_trial.py` times `fmpy.simulate_fmu` on the same; both write the last
//!   recorded row, so `cargo xtask bench` can check that they computed the same simulation.
//! - `simulate/fmu_file`: the same simulation from the `.fmu` file, as one `cosim simulate`
//!   pays it: `Fmu::open` (unzip into a new directory, parse and check modelDescription.xml,
//!   load the library) and dropping the FMU (unload, remove the directory) are timed too.
//!   The Python script times `fmpy.simulate_fmu` on the file path likewise (it extracts,
//!   parses, loads and removes on each call).

#[allow(dead_code)] // each benchmark uses a part
mod common;

use common::{fmu_path, out_dir, Figures};
use controller::{IlcController, IlcSettings, PaperTrajectory, Trajectory};
use cosim::master::{
    arm_experiment, recorded_outputs, simulate, ArmIlcConfig, FmuSlave, Friction, IlcExperiment,
    Restart, SimulationSpec, Slave, SlaveSetup,
};
use criterion::{BatchSize, Criterion};
use fmi_import::{Fmu, Instance, ValueType, VariableRefs};
use ilcosim_tests::PlantSlave;
use plant_fmu::physics::{FrictionModel, Plant, PlantConfig};
use std::convert::Infallible;
use std::hint::black_box;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Instant;

/// Communication step.
const H: f64 = 1e-3;

fn paper() -> Arc<dyn Trajectory> {
    Arc::new(PaperTrajectory::new())
}

fn fmu_experiment(fmu: &Fmu) -> IlcExperiment<impl Slave> {
    let config = ArmIlcConfig {
        friction: "stribeck".parse::<Friction>().unwrap(),
        parameters: Vec::new(),
        settings: IlcSettings::paper(),
        step: H,
        restart: Restart::RestoreState,
    };
    arm_experiment(fmu, "bench", paper(), &config, None).expect("FMU experiment")
}

fn in_process_experiment() -> IlcExperiment<impl Slave> {
    // The default plant is the paper's: Stribeck friction, stick-slip, at rest at
    // q = (-1, 1) = q_d(0).
    let controller = IlcController::new(paper(), &IlcSettings::paper(), H).expect("controller");
    let plant = PlantSlave::new(PlantConfig::default()).expect("default plant");
    IlcExperiment::new(plant, controller).expect("experiment")
}

/// Runs one (the next) trial and returns its error_l1.
fn trial(experiment: &mut IlcExperiment<impl Slave>) -> f64 {
    let mut error = f64::NAN;
    let last = experiment.controller().memory().trials() + 1;
    experiment
        .run(last, &AtomicBool::new(false), |o| {
            error = o.metrics.error_l1;
            Ok::<(), Infallible>(())
        })
        .expect("trial");
    error
}

/// Pairs of interleaved trials (about 1 s in all), after this many unreported warm-up pairs.
const PAIRS: usize = 300;
const WARM_UP_PAIRS: usize = 20;

/// The duration of the next trial of `experiment` in ns.
fn timed_trial(experiment: &mut IlcExperiment<impl Slave>) -> f64 {
    let start = Instant::now();
    black_box(trial(experiment));
    start.elapsed().as_secs_f64() * 1e9
}

/// Durations in ns of FMU trials and of in-process trials, timed alternately in pairs.
fn interleaved_trials(fmu: &Fmu) -> (Vec<f64>, Vec<f64>) {
    let (mut through_fmu, mut in_process) = (Vec::new(), Vec::new());
    for k in 0..WARM_UP_PAIRS + PAIRS {
        let (mut a, mut b) = (fmu_experiment(fmu), in_process_experiment());
        let (t_fmu, t_lib) = if k % 2 == 0 {
            let t_fmu = timed_trial(&mut a);
            (t_fmu, timed_trial(&mut b))
        } else {
            let t_lib = timed_trial(&mut b);
            (timed_trial(&mut a), t_lib)
        };
        if k >= WARM_UP_PAIRS {
            through_fmu.push(t_fmu);
            in_process.push(t_lib);
        }
    }
    (through_fmu, in_process)
}

/// An initialized instance of the trivial-step plant and its τ and output references.
fn trivial_instance(fmu: &Fmu) -> (Instance, VariableRefs, VariableRefs) {
    let mut instance = fmu.instantiate("trivial", false).expect("instantiate");
    for p in ["friction_model=none", "g=0", "q1_0=-1", "q2_0=1"] {
        instance.set_parameter_str(p).expect(p);
    }
    instance.initialize(0.0, None).expect("initialize");
    let inputs = fmu
        .refs(ValueType::Real, &["tau1", "tau2"])
        .expect("inputs");
    let outputs = fmu
        .refs(ValueType::Real, &["q1", "q2", "dq1", "dq2"])
        .expect("outputs");
    (instance, inputs, outputs)
}

fn trivial_plant() -> Plant {
    let mut config = PlantConfig {
        friction: FrictionModel::None,
        ..PlantConfig::default()
    };
    config.arm.g = 0.0;
    Plant::new(config).expect("trivial plant")
}

/// `cosim simulate`'s run of `fmu` without the CSV: the default experiment, every Real
/// output recorded at start and after each step. Returns the rows `[t, outputs...]`.
fn simulate_default(fmu: &Fmu) -> Vec<Vec<f64>> {
    let spec = SimulationSpec::for_fmu(fmu, None, None, None);
    let setup = SlaveSetup {
        inputs: Vec::new(),
        outputs: recorded_outputs(fmu),
        parameters: Vec::new(),
        start_time: spec.start,
        stop_time: Some(spec.stop),
        restart: Restart::ResetAndInitialize,
    };
    let mut slave = FmuSlave::new(fmu, "simulate", setup).expect("set up the simulation");
    let rows = simulate(&mut slave, None, &spec).expect("simulate");
    slave.instance_mut().terminate().expect("terminate");
    rows
}

fn main() {
    let fmu = Fmu::open(fmu_path()).expect("open TwoLinkArm.fmu (run `cargo xtask fmu`)");
    let mut figures = Figures::default();

    // Same work on both sides: the first trial's error_l1 agrees bitwise.
    let (e_fmu, e_lib) = (
        trial(&mut fmu_experiment(&fmu)),
        trial(&mut in_process_experiment()),
    );
    assert_eq!(
        e_fmu.to_bits(),
        e_lib.to_bits(),
        "FMU {e_fmu} vs in-process {e_lib}"
    );
    figures.put("ilc_trial.error_l1", &[e_fmu]);
    let mut plant = trivial_plant();
    let stats = plant.step([0.0; 2], H).expect("trivial step");
    figures.put("fmi_step.rhs_evals", &[stats.rhs_evals as f64]);
    let rows = simulate_default(&fmu);
    figures.put("simulate.rows", &[rows.len() as f64]);
    figures.put("simulate.last_row", rows.last().expect("rows"));

    let dir = out_dir().join("criterion");
    // No plots: criterion's need a system font, and the table is what `xtask bench` shows.
    let mut c = Criterion::default()
        .output_directory(&dir)
        .configure_from_args()
        .without_plots();
    {
        let mut group = c.benchmark_group("ilc_trial");
        group.bench_function("fmu", |b| {
            b.iter_batched(
                || fmu_experiment(&fmu),
                |mut e| {
                    black_box(trial(&mut e));
                    e
                },
                BatchSize::PerIteration,
            )
        });
        group.bench_function("in_process", |b| {
            b.iter_batched(
                in_process_experiment,
                |mut e| {
                    black_box(trial(&mut e));
                    e
                },
                BatchSize::PerIteration,
            )
        });
        group.finish();
    }
    {
        let mut group = c.benchmark_group("fmi_step");
        let (mut instance, inputs, outputs) = trivial_instance(&fmu);
        let mut y = [0.0; 4];
        let mut t = 0.0;
        group.bench_function("fmu", |b| {
            b.iter(|| {
                instance.set_reals(&inputs, black_box(&[0.0, 0.0])).unwrap();
                instance.do_step(t, H, true).unwrap();
                t += H;
                instance.get_reals(&outputs, &mut y).unwrap();
                black_box(&y);
            })
        });
        group.bench_function("in_process", |b| {
            b.iter(|| {
                plant.step(black_box([0.0, 0.0]), H).unwrap();
                let s = plant.state();
                black_box([s.q[0], s.q[1], s.dq[0], s.dq[1]]);
            })
        });
        group.bench_function("calls_only", |b| {
            b.iter(|| {
                instance.set_reals(&inputs, black_box(&[0.0, 0.0])).unwrap();
                instance.get_reals(&outputs, &mut y).unwrap();
                black_box(&y);
            })
        });
        group.finish();
        // The trivial plant did not move: the step really was trivial.
        instance.get_reals(&outputs, &mut y).unwrap();
        assert_eq!(y, [-1.0, 1.0, 0.0, 0.0], "the trivial plant moved");
    }
    {
        let mut group = c.benchmark_group("simulate");
        group.bench_function("fmu", |b| b.iter(|| black_box(simulate_default(&fmu))));
        group.bench_function("fmu_file", |b| {
            b.iter(|| {
                let fmu = Fmu::open(fmu_path()).expect("open TwoLinkArm.fmu");
                black_box(simulate_default(&fmu))
            })
        });
        group.finish();
    }
    c.final_summary();

    // The pairs' durations, in pair order; `cargo xtask bench` takes the medians.
    let (t_fmu, t_lib) = interleaved_trials(&fmu);
    figures.put("ilc_trial.interleaved.fmu_ns", &t_fmu);
    figures.put("ilc_trial.interleaved.in_process_ns", &t_lib);

    for id in [
        "ilc_trial/fmu",
        "ilc_trial/in_process",
        "fmi_step/fmu",
        "fmi_step/in_process",
        "fmi_step/calls_only",
        "simulate/fmu",
        "simulate/fmu_file",
    ] {
        let path = dir.join(id).join("new/estimates.json");
        let text =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let json: serde_json::Value = serde_json::from_str(&text).expect("criterion estimates");
        let median = json["median"]["point_estimate"]
            .as_f64()
            .unwrap_or_else(|| panic!("{}: no median", path.display()));
        figures.put(&format!("{}.median_ns", id.replace('/', ".")), &[median]);
    }
    figures.write("fmi_overhead");
}
