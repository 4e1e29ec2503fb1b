//! `cosim ilc`: the paper's iterative-learning friction compensation on the TwoLinkArm FMU,
//! with results, plots, a progress bar, resume from a saved memory and a clean stop on
//! SIGINT/SIGTERM.
//!
//! `--trials N` is the total number of trials of the experiment: a run resumed from a
//! memory of m trials runs trials m + 1..=N, numbering them on and appending to
//! `summary.csv`. The memory is always saved to `DIR/memory.json` (also when it was loaded
//! from elsewhere). Every completed trial is saved at once to the page cache, and synced to
//! the disk after the first trial, then at most every `--sync-interval` seconds, and at the
//! end (see `result_files::results`). The first signal stops the run after the trial in
//! progress has been saved, and syncs; a second one exits at once (files are replaced
//! atomically or appended with one write, so nothing is left half-written, and what the last
//! sync did not cover is in the page cache).

use super::values::{at_least_one, finite, law_param, non_negative, positive};
use anyhow::Context;
use clap::Args;
use controller::{CsvTrajectory, IlcSettings, PaperTrajectory, Trajectory, TrialMemory};
use cosim::export::ControllerExport;
use cosim::master::{
    arm_controller, arm_sensitivity_model, arm_slave, run_records, set_law_param, ArmIlcConfig,
    Difference, EndingSlave, FiniteDifference, Friction, IlcExperiment, LawSpec, Laws, Linearise,
    MeasurementNoise, Restart, SensitivityModel, TrialOutcome,
};
use cosim::sweep::Target;
use fmi_import::{Fmu, OpenOptions};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use result_files::{is_sampled_trial, ResultsDir, SummaryColumns, SummaryRow};
use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Arguments of `cosim ilc`.
#[derive(Debug, Args)]
pub struct IlcArgs {
    /// The plant FMU (TwoLinkArm contract: inputs tau1, tau2; outputs q1, q2, dq1, dq2).
    #[arg(long, value_name = "FMU", default_value = "target/fmu/TwoLinkArm.fmu")]
    pub(super) fmu: PathBuf,
    /// Friction model of the plant.
    #[arg(long, value_name = "MODEL", default_value = "stribeck",
          value_parser = |s: &str| s.parse::<Friction>())]
    friction: Friction,
    /// Set a plant parameter (repeatable), applied after the friction model and the initial
    /// state taken from the trajectory.
    #[arg(long = "param", value_name = "NAME=VALUE")]
    params: Vec<String>,
    /// Total number of trials of the experiment (a resumed run continues up to it).
    #[arg(long, value_name = "N", default_value = "100", value_parser = at_least_one)]
    trials: u64,
    /// Communication step h [s]; the trajectory's duration must be a whole number of steps.
    #[arg(long, value_name = "H", default_value = "0.001", value_parser = positive)]
    step: f64,
    /// Learning law: pd (the paper's), p, d, current-iteration, or a law the binary
    /// registered (see `cosim::master::laws`).
    #[arg(long, value_name = "LAW", default_value = "pd")]
    law: String,
    /// A numeric parameter of the learning law (repeatable; the built-in laws take none).
    /// Recorded in the memory as `law.NAME`.
    #[arg(long = "law-param", value_name = "NAME=VALUE", value_parser = law_param)]
    law_params: Vec<(String, f64)>,
    /// A controller gain as `cosim sweep --param ilc.*` names it (repeatable): `kp`, `kv`,
    /// `learning_gain`, `lambda` for every joint, `kp1`, `lambda2`, ... for one (1-based).
    /// Default: the paper's, L = 6, Λ = 7/3, Kp = 2 Kv = diag(160, 80).
    #[arg(long = "gain", value_name = "NAME=VALUE", value_parser = law_param)]
    gains: Vec<(String, f64)>,
    /// The model FMU a model-based law (norm-optimal) differentiates (default: the plant
    /// FMU). It is set up like the plant: friction model, initial state, --param, then
    /// --model-param.
    #[arg(long = "model-fmu", value_name = "FMU")]
    model_fmu: Option<PathBuf>,
    /// A parameter of the model only (repeatable), applied after --param: the learner's
    /// model then differs from the plant it controls.
    #[arg(long = "model-param", value_name = "NAME=VALUE")]
    model_params: Vec<String>,
    /// Perturbation δ [N·m] of the finite differences of the model (docs/learning.md).
    #[arg(long = "fd-delta", value_name = "DELTA", default_value = "1e-4", value_parser = positive)]
    fd_delta: f64,
    /// Finite differences of the model: forward or central.
    #[arg(long = "fd-difference", value_name = "KIND", default_value = "forward",
          value_parser = |s: &str| s.parse::<Difference>())]
    fd_difference: Difference,
    /// Worker threads (one model instance each) for the sensitivity (default: one per core).
    #[arg(long = "workers", value_name = "N", value_parser = at_least_one)]
    workers: Option<u64>,
    /// Seeded zero-mean Gaussian noise on the measured q [rad] (and q̇ [rad/s]) that the
    /// feedback and the learning law see: SIGMA or SIGMA,SIGMA_DQ (default SIGMA_DQ = 0).
    /// summary.csv keeps the true error (from the plant's outputs) and adds the measured
    /// one (columns measured_error_l1, measured_error_max, measured_error_rms1, ...).
    #[arg(long, value_name = "SIGMA[,SIGMA_DQ]", value_parser = noise_levels)]
    noise: Option<(f64, f64)>,
    /// Seed of --noise.
    #[arg(long = "noise-seed", value_name = "S", default_value = "1")]
    noise_seed: u64,
    /// Zero-phase low-pass Q-filter on the memory update, cut-off in Hz (default: none).
    #[arg(long = "q-filter", value_name = "HZ", value_parser = positive)]
    q_filter: Option<f64>,
    /// Resume from this trial memory (its settings must match this run's).
    #[arg(long, value_name = "FILE")]
    memory: Option<PathBuf>,
    /// Reference trajectory CSV (time,q1,q2); default: the paper's q_d = [−cos 2πt, cos 2πt].
    #[arg(long, value_name = "CSV")]
    pub(super) trajectory: Option<PathBuf>,
    /// How each trial returns to the initial state: restore (fmi2SetFMUstate of the state
    /// saved after initialization, the faster) or reset (fmi2Reset and initialization).
    /// Default: restore, or reset with --drift.
    #[arg(long, value_name = "METHOD", value_parser = |s: &str| s.parse::<Restart>())]
    restart: Option<Restart>,
    #[command(flatten)]
    drift: super::drift::DriftArgs,
    /// Results directory (default: results/<friction>): summary.csv (a row per trial),
    /// memory.json (the trial memory; while the run lasts, the one of the last sync, and
    /// memory.slots the one of each trial), trials/trial_NNNN.csv (the samples of trials 1,
    /// 2, 5, 10, 20, 50, 100, ... and of the last) and the plots error_vs_trial.png,
    /// errors.png and inputs.png
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Seconds between the syncs of the results to the disk (fsync of the trial files and
    /// summary.csv, then memory.json written durably), which also come after the first trial
    /// and at the end: a crash of the operating system or a power loss costs at most the
    /// trials of one interval, which a resume runs again. Each trial is saved to the page
    /// cache as soon as it completes, so a killed cosim loses none. 0 syncs after every
    /// trial.
    #[arg(long, value_name = "SECONDS", default_value = "1", value_parser = non_negative)]
    sync_interval: f64,
    /// After the run, write an IlcController FMU (atomically) that replays the feedforward
    /// the LAST trial of this run ran with (the memory before that trial's learning update,
    /// also after a stop by signal), with the run's gains and step as its start values: in
    /// closed loop with the plant (examples/ilc_system.ssd, gauss-seidel) it reproduces the
    /// last row of summary.csv. The memory after the last update (DIR/memory.json) would
    /// control the next, unmeasured trial: to export that one, resume with --trials N+1.
    /// With --trajectory, the FMU carries that CSV file as resources/trajectory.csv.
    #[arg(long, value_name = "FILE.fmu")]
    export_controller: Option<PathBuf>,
    /// The IlcController.fmu that --export-controller copies (its binaries and
    /// documentation), replacing resources/memory.json, resources/trajectory.csv and the
    /// start values.
    #[arg(
        long,
        value_name = "FMU",
        default_value = "target/fmu/IlcController.fmu"
    )]
    controller_template: PathBuf,
    #[command(flatten)]
    pub(super) isolation: super::isolate::IsolateArgs,
}

impl IlcArgs {
    /// The plant's part of the experiment's configuration (friction model, parameters,
    /// step, restart), what an isolated plant's worker sets its instance up with; the
    /// controller settings, which the plant does not use, are the paper's.
    pub(super) fn plant_config(&self) -> anyhow::Result<ArmIlcConfig> {
        self.config(IlcSettings::paper())
    }

    /// The experiment's configuration with the controller settings `settings`.
    fn config(&self, settings: IlcSettings) -> anyhow::Result<ArmIlcConfig> {
        Ok(ArmIlcConfig {
            friction: self.friction.clone(),
            parameters: self.params.clone(),
            settings,
            step: self.step,
            restart: self.drift.restart(self.restart)?,
        })
    }

    /// The controller settings for `n` joints: the paper's with --q-filter, each --gain
    /// and each --law-param.
    fn settings(&self, n: usize) -> anyhow::Result<IlcSettings> {
        let mut settings = IlcSettings {
            q_filter_hz: self.q_filter,
            ..IlcSettings::paper()
        };
        for (name, value) in &self.gains {
            let target = Target::resolve_controller(name, n)
                .map_err(|e| anyhow::anyhow!("--gain {name}: {e}"))?;
            let mut ignored = Vec::new();
            target.apply(*value, &mut settings, &mut ignored);
        }
        for (name, value) in &self.law_params {
            set_law_param(&mut settings, name, *value);
        }
        Ok(settings)
    }

    /// How the model's G is differenced: --fd-delta, --fd-difference, --workers.
    fn finite_difference(&self) -> FiniteDifference {
        FiniteDifference {
            delta: self.fd_delta,
            difference: self.fd_difference,
            workers: self
                .workers
                .map_or(FiniteDifference::default().workers, |w| w as usize),
        }
    }

    /// The model FMU of a model-based law: --model-fmu (true: the model's own), else the
    /// plant's.
    pub(super) fn model_fmu(&self) -> (&Path, bool) {
        match &self.model_fmu {
            Some(path) => (path, true),
            None => (&self.fmu, false),
        }
    }

    /// The model of a model-based law as this process differentiates it: the model FMU
    /// (`plant` when it is the plant's and this process opened it) set up like the plant,
    /// then --model-param; with what the memory records of it ([`model_records`]).
    pub(super) fn sensitivity_model(
        &self,
        plant: Option<&Fmu>,
        trajectory: Arc<dyn Trajectory>,
    ) -> anyhow::Result<(SensitivityModel, Vec<(String, String)>)> {
        let (path, own) = self.model_fmu();
        // The model's worker opens the plant's FMU after the plant's worker logged its
        // findings: once is enough.
        let quiet = OpenOptions {
            quiet: plant.is_none() && !own,
            ..OpenOptions::default()
        };
        let model = match plant {
            Some(plant) if !own => plant.clone(),
            _ => Fmu::open_with(path, &quiet)
                .with_context(|| format!("cannot open the model FMU {}", path.display()))?,
        };
        let method = self.finite_difference();
        let records = model_records(&model, own, &self.model_params, method)?;
        let config = self.config(self.settings(trajectory.n_joints())?)?;
        let model = arm_sensitivity_model(&model, trajectory, &config, &self.model_params, method)
            .context("cannot set up the model for the sensitivity")?;
        Ok((model, records))
    }
}

/// A progress bar on stderr when it is a terminal, hidden otherwise.
fn progress(trials: u64, done: u64) -> ProgressBar {
    let target = if std::io::stderr().is_terminal() {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    };
    let bar = ProgressBar::with_draw_target(Some(trials), target);
    let style = ProgressStyle::with_template(
        "{prefix} [{bar:30}] trial {pos}/{len} at {per_sec:0}  {msg}  ({elapsed}, eta {eta})",
    )
    .expect("the progress template is valid")
    .progress_chars("=> ");
    bar.set_style(style);
    bar.set_prefix("ilc");
    bar.set_position(done);
    bar
}

/// A trajectory with the bytes of the `--trajectory` file it was read from, if any.
type ReadTrajectory = (Arc<dyn Trajectory>, Option<Vec<u8>>);

/// The trajectory from `--trajectory`, read once, with the bytes read (which an isolated
/// plant is passed, `passed_input`), or the paper's.
fn read_trajectory(path: Option<&Path>) -> anyhow::Result<ReadTrajectory> {
    let bytes = path.map(CsvTrajectory::read_bytes).transpose()?;
    let trajectory = parse_trajectory(path.zip(bytes.as_deref()))?;
    Ok((trajectory, bytes))
}

/// The trajectory of the `--trajectory` file read, its path and bytes, or the paper's
/// without one.
pub(super) fn parse_trajectory(
    read: Option<(&Path, &[u8])>,
) -> anyhow::Result<Arc<dyn Trajectory>> {
    Ok(match read {
        Some((path, bytes)) => Arc::new(CsvTrajectory::from_reader(path, bytes)?),
        None => Arc::new(PaperTrajectory::new()),
    })
}

/// Runs the experiment with the law `--law` from `laws`.
pub fn run(args: &IlcArgs, laws: &Laws) -> anyhow::Result<super::Outcome> {
    let (trajectory, trajectory_bytes) = read_trajectory(args.trajectory.as_deref())?;
    let n = trajectory.n_joints();
    let mut settings = args.settings(n)?;
    let law_params: BTreeMap<String, f64> = args.law_params.iter().cloned().collect();
    let law = laws.build(&LawSpec {
        name: &args.law,
        settings: &settings,
        step: args.step,
        params: &law_params,
    })?;
    if !law.needs_sensitivity() && (args.model_fmu.is_some() || !args.model_params.is_empty()) {
        anyhow::bail!(
            "--model-fmu and --model-param are for a law that learns from a model \
             (norm-optimal); `{}` uses none",
            args.law
        );
    }
    let noise = args
        .noise
        .map(|(q, dq)| MeasurementNoise::new(q, dq, args.noise_seed))
        .transpose()?;
    if let Some(noise) = &noise {
        let extra = &mut settings.extra;
        extra.insert("noise.sigma_q".into(), noise.sigma_q().to_string());
        extra.insert("noise.sigma_dq".into(), noise.sigma_dq().to_string());
        extra.insert("noise.seed".into(), noise.seed().to_string());
    }
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("results").join(args.friction.name()));
    let mut columns = SummaryColumns::errors(n).with_parameters(args.drift.names());
    if noise.is_some() {
        columns = columns.with_measured();
    }
    args.drift.record(&mut settings);
    let (memory, resume) = match &args.memory {
        Some(path) => {
            let (memory, point) = ResultsDir::resume_point(&dir, &columns, path)?;
            (Some(memory), Some(point))
        }
        None => (None, None),
    };
    let export = args
        .export_controller
        .as_deref()
        .map(|target| {
            ControllerExport::prepare(
                &args.controller_template,
                target,
                &*trajectory,
                args.trajectory.as_deref(),
            )
        })
        .transpose()?;
    let needs_model = law.needs_sensitivity();
    let open_plant =
        || Fmu::open(&args.fmu).with_context(|| format!("cannot open FMU {}", args.fmu.display()));
    // An isolated plant is opened by its worker only, an isolated model by its own.
    let fmu = match args.isolation.isolate {
        false => Some(open_plant()?),
        true => None,
    };
    let model: Option<(Box<dyn Linearise>, _)> = match (needs_model, args.isolation.isolate) {
        (false, _) => None,
        (true, false) => {
            let (model, records) = args.sensitivity_model(fmu.as_ref(), trajectory.clone())?;
            Some((Box::new(model), records))
        }
        (true, true) => {
            let (model, records) = super::isolate_model::spawn(args, trajectory_bytes.as_deref())?;
            Some((Box::new(model), records))
        }
    };
    if let Some((_, records)) = &model {
        settings.extra.extend(records.iter().cloned());
    }
    let method = args.finite_difference();
    let config = args.config(settings)?;
    let resumed = memory.as_ref().map(TrialMemory::trials);
    let experiment = plant_experiment(
        args,
        fmu.as_ref(),
        (trajectory.clone(), trajectory_bytes.as_deref()),
        &config,
        law,
        memory,
    );
    let mut experiment = experiment
        .with_context(|| format!("cannot set up the ILC experiment on {}", args.fmu.display()))?;
    if let Some((model, _)) = model {
        experiment = experiment.with_model(model);
    }
    if let Some(noise) = noise {
        experiment = experiment.with_noise(noise)?;
    }
    if let Some(note) = resume.as_ref().and_then(|p| p.recovered()) {
        eprintln!("{note}");
    }
    let results = match resume {
        Some(point) => ResultsDir::resume(&dir, point)?,
        None => ResultsDir::create(&dir, columns)?,
    };
    // An interval too long for a Duration never comes: sync only at the end.
    let interval = Duration::try_from_secs_f64(args.sync_interval).unwrap_or(Duration::MAX);
    let mut results = results.sync_interval(interval);
    let done = experiment.controller().memory().trials();
    if let Some(m) = resumed {
        eprintln!("resuming after trial {m}");
    }
    let stop = super::signals::stop_flag();
    let bar = progress(args.trials, done.min(args.trials));
    let last = args.trials;
    let mut growth = GrowthWarning::default();
    let started = Instant::now();
    let run = experiment.run(last, &stop, |outcome: &TrialOutcome<'_>| {
        let row = SummaryRow {
            measured: outcome.measured_metrics.clone(),
            parameters: outcome.parameters.clone(),
            ..SummaryRow::new(outcome.trial, &outcome.metrics)
        };
        let sampled = is_sampled_trial(outcome.trial, last);
        let samples = sampled.then_some((outcome.record, outcome.measured));
        results.record_trial(row, samples, outcome.memory)?;
        if let Some(warning) = growth.check(results.rows()) {
            bar.suspend(|| log::warn!("{warning}"));
        }
        if let Some((build, gram)) = outcome.linearisation {
            bar.suspend(|| {
                println!(
                    "trial {}: G built about this trial in {:.3} s ({} workers), GᵀG {:.3} s; \
                     update with factorisation {:.3} s",
                    outcome.trial,
                    build.as_secs_f64(),
                    method.workers,
                    gram.as_secs_f64(),
                    outcome.update.as_secs_f64()
                )
            });
        }
        bar.set_position(outcome.trial);
        bar.set_message(format!("error_l1 {:.3e}", outcome.metrics.error_l1));
        Ok::<(), result_files::ResultsError>(())
    });
    // The trials completed so far are synced however the run ended.
    let finished = results.finish();
    let elapsed = started.elapsed();
    let summary = match (run, finished) {
        (Ok(summary), Ok(())) => summary,
        (Ok(_), Err(e)) => return Err(e.into()),
        (Err(e), finished) => {
            if let Err(also) = finished {
                log::error!("{also}");
            }
            return Err(e.into());
        }
    };
    bar.finish_and_clear();
    for problem in results.write_plots(&format!("{} friction", args.friction)) {
        log::warn!("{problem}");
    }
    print_summary(results.rows(), results.dir());
    let measured = |r: &SummaryRow| Some((r.trial, r.measured.as_ref()?.error_l1));
    let rows = results.rows();
    if let (Some(first), Some(last)) = (
        rows.first().and_then(measured),
        rows.last().and_then(measured),
    ) {
        println!(
            "measured error_l1 (the noisy q the controller saw): trial {} {:.4e}, trial {} {:.4e}",
            first.0, first.1, last.0, last.1
        );
    }
    if let Some(export) = &export {
        let memory = experiment.last_trial_memory().ok_or_else(|| {
            anyhow::anyhow!(
                "--export-controller: no trial was run, so there is no last trial to export \
                 (the memory has {} trials; raise --trials)",
                summary.total
            )
        })?;
        export.write(memory)?;
        println!(
            "controller for trial {} (memory of {} trials) written to {}",
            memory.trials() + 1,
            memory.trials(),
            export.target().display()
        );
    }
    experiment
        .slave_mut()
        .end()
        .map_err(|e| anyhow::anyhow!(e))
        .with_context(|| {
            format!(
                "the trials completed and their results are in {}, but ending the plant failed",
                results.dir().display()
            )
        })?;
    eprintln!("{}", timing(summary.completed, elapsed));
    if summary.stopped {
        eprintln!(
            "stopped after trial {}; resume with --memory {}",
            summary.total,
            results.memory_path().display()
        );
        return Ok(super::Outcome::Interrupted);
    }
    Ok(super::Outcome::Done)
}

/// The experiment on the plant `fmu` in this process, or with `--isolate` (`fmu` is then
/// `None`) on the plant instance of a worker process, which is passed the bytes of the
/// `--trajectory` file read; the controller's memory records the plant's run settings either
/// way.
fn plant_experiment(
    args: &IlcArgs,
    fmu: Option<&Fmu>,
    (trajectory, trajectory_bytes): (Arc<dyn Trajectory>, Option<&[u8]>),
    config: &ArmIlcConfig,
    law: Box<dyn controller::LearningLaw>,
    memory: Option<TrialMemory>,
) -> anyhow::Result<IlcExperiment<Box<dyn EndingSlave>>> {
    let (slave, records, drift): (Box<dyn EndingSlave>, _, _) = match fmu {
        Some(fmu) => {
            let mut slave = arm_slave(fmu, "plant", &*trajectory, config)?;
            let drift = args.drift.build(&mut slave, fmu)?;
            (
                Box::new(slave),
                run_records(fmu.described(), config)?,
                drift,
            )
        }
        None => {
            anyhow::ensure!(
                args.drift.is_empty(),
                "--drift cannot be combined with --isolate: the isolated plant takes no \
                 parameters between trials"
            );
            let (slave, records) = super::isolate::spawn_ilc_plant(args, trajectory_bytes)?;
            (Box::new(slave), records, None)
        }
    };
    let controller = arm_controller(trajectory, config, records, law, memory)?;
    let experiment = IlcExperiment::new(slave, controller)?;
    Ok(match drift {
        Some(drift) => experiment.with_drift(drift),
        None => experiment,
    })
}

/// `SIGMA` or `SIGMA,SIGMA_DQ`, each finite and ≥ 0.
fn noise_levels(text: &str) -> Result<(f64, f64), String> {
    let level = |t: &str| {
        let v = finite(t)?;
        if v >= 0.0 {
            Ok(v)
        } else {
            Err(format!("noise level `{t}` must be >= 0"))
        }
    };
    match text.split_once(',') {
        Some((q, dq)) => Ok((level(q)?, level(dq)?)),
        None => Ok((level(text)?, 0.0)),
    }
}

/// Warns, once per run, when error_l1 has grown to more than twice its minimum so far.
#[derive(Debug, Default)]
struct GrowthWarning {
    warned: bool,
}

impl GrowthWarning {
    /// The warning for the last of `rows`, if it is the first trial whose error_l1 exceeds
    /// twice the smallest before it.
    fn check(&mut self, rows: &[SummaryRow]) -> Option<String> {
        let (last, before) = rows.split_last()?;
        let best = before
            .iter()
            .min_by(|a, b| a.error_l1.total_cmp(&b.error_l1))?;
        if self.warned || last.error_l1 <= 2.0 * best.error_l1 {
            return None;
        }
        self.warned = true;
        Some(format!(
            "error_l1 of trial {} ({:.3e}) is more than twice its minimum ({:.3e} at trial {}): \
             the learning is not stable in the long run (a --q-filter, or for norm-optimal a \
             decay, keeps it down; docs/learning.md)",
            last.trial, last.error_l1, best.error_l1, best.trial
        ))
    }
}

/// What the memory records of the model a model-based law differentiates: its source
/// (`plant`, or the model FMU's name and GUID when it is `own_model`), each --model-param as
/// parsed, and δ and the difference, so that a resume with another model is refused by name.
fn model_records(
    model: &Fmu,
    own_model: bool,
    model_params: &[String],
    method: FiniteDifference,
) -> anyhow::Result<Vec<(String, String)>> {
    let source = if own_model {
        let md = model.model_description();
        format!("{} {}", md.model_name, md.guid)
    } else {
        "plant".into()
    };
    let mut records = vec![("model.source".to_owned(), source)];
    for text in model_params {
        let a = model
            .parse_assignment(text)
            .with_context(|| format!("--model-param {text}"))?;
        records.push((format!("model.param.{}", a.name), a.value.to_string()));
    }
    records.push(("model.fd_delta".into(), method.delta.to_string()));
    records.push(("model.fd_difference".into(), method.difference.to_string()));
    Ok(records)
}

/// Prints error_l1 at trials 1, 10, 50, 100, 200, 400 and the last, and the reduction ratio.
fn print_summary(rows: &[SummaryRow], dir: &Path) {
    let Some(last) = rows.last() else {
        println!("no trials run; results in {}", dir.display());
        return;
    };
    println!("{:>6}  {:>12}  {:>12}", "trial", "error_l1", "error_max");
    let shown =
        |r: &&SummaryRow| [1, 10, 50, 100, 200, 400].contains(&r.trial) || r.trial == last.trial;
    for r in rows.iter().filter(shown) {
        println!(
            "{:>6}  {:>12.4e}  {:>12.4e}",
            r.trial, r.error_l1, r.error_max
        );
    }
    if let Some(first) = rows.first().filter(|f| f.trial == 1 && last.trial > 1) {
        let ratio = last.error_l1 / first.error_l1;
        println!(
            "reduction error_l1({}) / error_l1(1) = {ratio:.3e} ({})",
            last.trial,
            ratio_in_words(ratio)
        );
    }
    println!("results in {}", dir.display());
}

/// The closing line: how many trials this run completed, in how long (the trials with
/// their saving and syncing), and the time per trial.
fn timing(trials: u64, elapsed: Duration) -> String {
    let seconds = elapsed.as_secs_f64();
    match trials {
        0 => "ilc: ran no trials".to_owned(),
        1 => format!("ilc: ran 1 trial in {:.1} ms", seconds * 1e3),
        n => format!(
            "ilc: ran {n} trials in {seconds:.3} s ({:.3} ms per trial)",
            seconds * 1e3 / n as f64
        ),
    }
}

/// `ratio` = error_l1(last) / error_l1(1) as a reader takes it in: `1/N` for a reduction
/// (N whole from 10 on), `grew ×R` when the error grew.
fn ratio_in_words(ratio: f64) -> String {
    if !(ratio.is_finite() && ratio > 0.0) {
        return format!("{ratio}");
    }
    if ratio >= 1.0 {
        return format!("grew ×{ratio:.3}");
    }
    let inverse = 1.0 / ratio;
    if inverse >= 10.0 {
        format!("1/{inverse:.0}")
    } else {
        format!("1/{inverse:.2}")
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn ratios_read_as_reductions_or_growth() {
        assert_eq!(super::ratio_in_words(7.377e-4), "1/1356");
        assert_eq!(super::ratio_in_words(0.86), "1/1.16");
        assert_eq!(super::ratio_in_words(1.0), "grew ×1.000");
        assert_eq!(super::ratio_in_words(3.233), "grew ×3.233");
        assert_eq!(super::ratio_in_words(0.0), "0");
    }

    #[test]
    fn the_timing_line_gives_trials_time_and_time_per_trial() {
        use std::time::Duration;
        assert_eq!(
            super::timing(0, Duration::from_secs(2)),
            "ilc: ran no trials"
        );
        assert_eq!(
            super::timing(1, Duration::from_micros(812_345)),
            "ilc: ran 1 trial in 812.3 ms"
        );
        assert_eq!(
            super::timing(1000, Duration::from_millis(934)),
            "ilc: ran 1000 trials in 0.934 s (0.934 ms per trial)"
        );
    }

    #[test]
    fn growth_past_twice_the_minimum_warns_once() {
        let row = |trial, error_l1| super::SummaryRow {
            trial,
            error_l1,
            error_max: 0.0,
            measured: None,
            parameters: Vec::new(),
            error_rms: vec![0.0, 0.0],
        };
        let mut growth = super::GrowthWarning::default();
        let mut rows = vec![row(1, 1.0), row(2, 0.1), row(3, 0.2)];
        assert_eq!(growth.check(&rows), None, "exactly twice is not more");
        rows.push(row(4, 0.2000001));
        let warning = growth.check(&rows).unwrap();
        assert!(
            warning.contains("trial 4") && warning.contains("at trial 2"),
            "{warning}"
        );
        rows.push(row(5, 0.5));
        assert_eq!(growth.check(&rows), None, "once per run");
        assert_eq!(super::noise_levels("1e-5"), Ok((1e-5, 0.0)));
        assert_eq!(super::noise_levels("1e-5,2e-3"), Ok((1e-5, 2e-3)));
        assert!(super::noise_levels("-1").is_err() && super::noise_levels("1,x").is_err());
    }
}
