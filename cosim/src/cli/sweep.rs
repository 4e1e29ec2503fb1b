//! `cosim sweep` and `cosim sweep-merge`: ILC experiments over parameter sets (grid or
//! seeded Monte Carlo) in parallel, optionally one shard of the sets, and the joining of
//! shards. The logic is in [`cosim::sweep`]; this is the command-line glue.

use super::values::{at_least_one, law_param, positive};
use anyhow::Context;
use clap::Args;
use cosim::master::{ArmIlcConfig, Friction, Laws};
use cosim::sweep::{run_sweep_on, worker_count, InProcess, SweepPlan, SweepRun};
use fmi_import::{inspect, Described, Fmu, Inspection, OpenOptions};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use param_sweep::{
    merge_shards, start_results, write_results, Design, Manifest, ParamSpec, SetOutcome, Shard,
    SweepRow, SweepSummary,
};
use std::ffi::OsString;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, PoisonError};
use std::time::Instant;

/// Arguments of `cosim sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The plant FMU (TwoLinkArm contract: inputs tau1, tau2; outputs q1, q2, dq1, dq2).
    #[arg(long, value_name = "FMU", default_value = "target/fmu/TwoLinkArm.fmu")]
    pub(super) fmu: PathBuf,
    /// Friction model of the plant.
    #[arg(long, value_name = "MODEL", default_value = "stribeck",
          value_parser = |s: &str| s.parse::<Friction>())]
    friction: Friction,
    /// A swept parameter (repeatable): an FMU parameter (`joint1.fc`, `m1`, ...), a
    /// controller one (`ilc.learning_gain`, `ilc.lambda`, `ilc.kp`, `ilc.kv`, each also per
    /// joint as `ilc.kp1`, ..., and `ilc.q_filter_hz`) or one of the learning law
    /// (`law.<name>`, around its `--law-param`), with values `V`, `V1,V2,...`, `LO..HI:N`
    /// (grid), `LO..HI` (Monte Carlo) or `±P%[:N]` around the default.
    #[arg(long = "param", value_name = "NAME=VALUES",
          value_parser = |s: &str| s.parse::<ParamSpec>().map_err(|e| e.to_string()))]
    params: Vec<ParamSpec>,
    /// Monte Carlo: this many sets (default: a grid), each drawing every `LO..HI` or `±P%`
    /// parameter uniformly from its range and every `V1,V2,...` list one of its values with
    /// equal probability, from SplitMix64 seeded with --seed: the same sets for any --jobs
    /// and --shard.
    #[arg(long, value_name = "N", value_parser = at_least_one)]
    samples: Option<u64>,
    /// Seed of the Monte Carlo generator (SplitMix64).
    #[arg(long, value_name = "S", default_value = "1", requires = "samples")]
    seed: u64,
    /// Trials per parameter set.
    #[arg(long, value_name = "N", default_value = "100", value_parser = at_least_one)]
    trials: u64,
    /// Learning law: pd (the paper's), p, d, current-iteration, or a law the binary
    /// registered (see `cosim::master::laws`).
    #[arg(long, value_name = "LAW", default_value = "pd")]
    law: String,
    /// A numeric parameter of the learning law, the same for every set (repeatable; the
    /// built-in laws take none). Swept as `--param law.<name>=...`.
    #[arg(long = "law-param", value_name = "NAME=VALUE", value_parser = law_param)]
    law_params: Vec<(String, f64)>,
    /// Communication step h [s].
    #[arg(long, value_name = "H", default_value = "0.001", value_parser = positive)]
    step: f64,
    /// A set is converged when error_l1(final)/error_l1(1) is at most this and error_l1 does
    /// not increase over the last tenth of the trials.
    #[arg(long = "converged-ratio", value_name = "R", default_value = "0.002",
          value_parser = positive)]
    converged_ratio: f64,
    /// Worker threads (default: all cores), at most one per set to run: a larger J starts
    /// only as many workers as there are sets.
    #[arg(long, value_name = "J", value_parser = at_least_one)]
    jobs: Option<u64>,
    /// Run only the K-th of N slices of the sets (those with index mod N = K − 1).
    #[arg(long, value_name = "K/N",
          value_parser = |s: &str| s.parse::<Shard>().map_err(|e| e.to_string()))]
    shard: Option<Shard>,
    /// Results directory (sweep.csv, sweep.json, sweep.png), created and checked before any
    /// set runs, when the files of an earlier sweep in it are removed; each set's row goes to
    /// sweep.csv.partial as it completes (in the order the sets complete), removed when the
    /// complete table is written.
    #[arg(long, value_name = "DIR", default_value = "results/sweep")]
    out: PathBuf,
    #[command(flatten)]
    isolation: super::isolate::IsolateArgs,
}

/// `cosim __fmu-worker sweep ARGS --set INDEX` and `cosim __model-worker sweep ARGS --set
/// INDEX`: the sweep's own arguments, planned again in the worker, and the set whose plant
/// or model it hosts.
#[derive(Debug, Args)]
pub struct SweepSetArgs {
    #[command(flatten)]
    sweep: SweepArgs,
    /// The set (0-based index).
    #[arg(long = "set", value_name = "INDEX")]
    set: u64,
}

impl SweepSetArgs {
    /// The worker's arguments for set `index` of this process's `cosim sweep`: `command`
    /// (the worker subcommand), this process's arguments (`sweep` first) and `--set INDEX`.
    pub(super) fn worker_args(command: &str, index: u64) -> Vec<OsString> {
        std::iter::once(OsString::from(command))
            .chain(std::env::args_os().skip(1))
            .chain(["--set".into(), index.to_string().into()])
            .collect()
    }

    /// The plant FMU, opened quietly (the sweep's process logged its findings), and the
    /// experiment of the set: the sweep planned again on it, its law looked up in `laws`,
    /// as the sweep's process planned it.
    pub(super) fn set(&self, laws: &Laws) -> anyhow::Result<(Fmu, ArmIlcConfig)> {
        let path = &self.sweep.fmu;
        let fmu = Fmu::open_with(path, &OpenOptions::quiet())
            .with_context(|| format!("cannot open FMU {}", path.display()))?;
        let plan = plan(&self.sweep, fmu.described(), laws)?;
        let config = plan.set_config(self.set).map_err(anyhow::Error::msg)?;
        Ok((fmu, config))
    }

    /// The set's index.
    pub(super) fn index(&self) -> u64 {
        self.set
    }
}

/// Arguments of `cosim sweep-merge`.
#[derive(Debug, Args)]
pub struct SweepMergeArgs {
    /// The shard directories (each written by `cosim sweep --shard K/N`).
    #[arg(value_name = "DIR", required = true)]
    shards: Vec<PathBuf>,
    /// Directory for the merged results.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

/// A progress bar over `sets` on stderr when it is a terminal, hidden otherwise.
fn progress(sets: u64) -> ProgressBar {
    let target = if std::io::stderr().is_terminal() {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    };
    let bar = ProgressBar::with_draw_target(Some(sets), target);
    let style =
        ProgressStyle::with_template("{prefix} [{bar:30}] set {pos}/{len}  ({elapsed}, eta {eta})")
            .expect("the progress template is valid")
            .progress_chars("=> ");
    bar.set_style(style);
    bar.set_prefix("sweep");
    bar
}

/// The plant FMU's model description, read without loading its library (`--isolate`: no FMU
/// code runs in the sweep's process), after checking that the library is one this machine
/// can load, so that a truncated or foreign library is refused before any worker starts.
fn inspected_plant(path: &Path) -> anyhow::Result<Described> {
    inspect(path, &OpenOptions::default())
        .and_then(Inspection::into_described)
        .with_context(|| format!("cannot open FMU {}", path.display()))
}

/// The sweep `args` asks for, resolved against the plant `plant` describes, its law looked
/// up in `laws`: what the sweep's process runs, and what the model worker of a set of
/// `cosim sweep --isolate` plans again from the same arguments.
pub(super) fn plan(args: &SweepArgs, plant: &Described, laws: &Laws) -> anyhow::Result<SweepPlan> {
    let design = match args.samples {
        Some(samples) => Design::MonteCarlo {
            samples,
            seed: args.seed,
        },
        None => Design::Grid,
    };
    let run = SweepRun {
        friction: args.friction.clone(),
        law: args.law.clone(),
        law_params: args.law_params.iter().cloned().collect(),
        trials: args.trials,
        step: args.step,
        converged_ratio: args.converged_ratio,
    };
    Ok(SweepPlan::new(plant, &run, &args.params, design, laws)?)
}

/// Runs `cosim sweep` with the law `--law` from `laws`.
pub fn run(args: &SweepArgs, laws: &Laws) -> anyhow::Result<()> {
    let started = Instant::now();
    let fmu = match args.isolation.isolate {
        true => None,
        false => Some(
            Fmu::open(&args.fmu)
                .with_context(|| format!("cannot open FMU {}", args.fmu.display()))?,
        ),
    };
    let plant = match &fmu {
        Some(fmu) => fmu.described(),
        None => &inspected_plant(&args.fmu)?,
    };
    let plan = plan(args, plant, laws)?;
    let shard = args.shard.unwrap_or(Shard::ALL);
    let jobs = match args.jobs {
        Some(j) => usize::try_from(j).context("--jobs is too large")?,
        None => std::thread::available_parallelism().map_or(1, usize::from),
    };
    let count = shard.indices(plan.sets()).count() as u64;
    let jobs = worker_count(jobs, count);
    eprintln!(
        "sweep: {count} of {} sets (shard {shard}), {} trials each, {jobs} workers",
        plan.sets(),
        args.trials
    );
    let partial = Mutex::new(start_results(&args.out, &plan.spec().param_names())?);
    let partial_error = Mutex::new(None);
    let bar = progress(count);
    let running = Instant::now();
    let done = |outcome: &SetOutcome| {
        bar.inc(1);
        let row = SweepRow::new(outcome, args.converged_ratio);
        let mut table = partial.lock().unwrap_or_else(PoisonError::into_inner);
        if let Err(e) = table.push(&row) {
            let mut first = partial_error.lock().unwrap_or_else(PoisonError::into_inner);
            first.get_or_insert(e);
        }
    };
    let outcomes = match &fmu {
        Some(fmu) => run_sweep_on(plant, &plan, laws, shard, jobs, &InProcess(fmu), &done)?,
        None => {
            let host = super::isolate_run::IsolatedSets::new(&args.isolation, &args.fmu)?;
            run_sweep_on(plant, &plan, laws, shard, jobs, &host, &done)?
        }
    };
    let seconds = running.elapsed().as_secs_f64();
    bar.finish_and_clear();
    // One line for users sizing batch jobs (and for `cargo xtask bench`, which reads it).
    eprintln!(
        "sweep: ran {count} sets in {seconds:.3} s on {jobs} workers ({:.2} sets/s); peak RSS {}",
        count as f64 / seconds,
        peak_rss_kb().map_or("unknown".into(), |kb| format!("{kb} kB"))
    );
    let rows: Vec<SweepRow> = outcomes
        .iter()
        .map(|o| SweepRow::new(o, args.converged_ratio))
        .collect();
    let manifest = Manifest::new(plan.spec().clone(), plan.sets(), shard);
    if let Some(problem) = write_results(&args.out, &manifest, &rows)? {
        log::warn!("{problem}");
    }
    if let Some(e) = partial_error
        .into_inner()
        .unwrap_or_else(PoisonError::into_inner)
    {
        // The complete table is written; only the record of sets so far was lost.
        log::warn!("the rows of the sets as they completed could not all be written: {e}");
    }
    partial
        .into_inner()
        .unwrap_or_else(PoisonError::into_inner)
        .remove()?;
    print_summary(&rows, &args.out);
    eprintln!("sweep: {:.1} s in all", started.elapsed().as_secs_f64());
    let failed = SweepSummary::failed(&rows);
    match failed.first() {
        // Every set failed (most before their trials, some perhaps only in ending the plant
        // after them): an error, with the table and its reasons written all the same.
        Some(first) if failed.len() == rows.len() => Err(anyhow::anyhow!(
            "every set failed (set {}: {}); the reasons are in {}",
            first.set,
            first.failure,
            args.out.join("sweep.csv").display()
        )),
        _ => Ok(()),
    }
}

/// The process's peak resident set size (`VmHWM` of /proc/self/status) in kB, if known.
fn peak_rss_kb() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// Runs `cosim sweep-merge`.
pub fn merge(args: &SweepMergeArgs) -> anyhow::Result<()> {
    let (_, rows, plot) = merge_shards(&args.shards, &args.out)?;
    if let Some(problem) = plot {
        log::warn!("{problem}");
    }
    print_summary(&rows, &args.out);
    Ok(())
}

/// Prints the distribution of the reduction ratio, the fraction converged, the worst sets
/// and the failed ones.
fn print_summary(rows: &[SweepRow], dir: &Path) {
    let s = SweepSummary::of(rows);
    println!(
        "sets {}  completed {}  converged {} ({:.1} %)",
        s.sets,
        s.completed,
        s.converged,
        100.0 * s.converged as f64 / s.sets.max(1) as f64
    );
    if let Some([min, median, max]) = s.reduction {
        println!(
            "reduction error_l1(final)/error_l1(1): min {min:.3e}  median {median:.3e}  max {max:.3e}"
        );
    }
    for r in SweepSummary::worst(rows, 3) {
        println!(
            "  worst: set {} reduction {:.3e}{}",
            r.set,
            r.reduction.unwrap_or(f64::NAN),
            if r.converged { "" } else { " (not converged)" }
        );
    }
    let failed = SweepSummary::failed(rows);
    if let Some(first) = failed.first() {
        eprintln!(
            "warning: {} of {} sets failed (first: set {}: {})",
            failed.len(),
            rows.len(),
            first.set,
            first.failure
        );
    }
    println!("results in {}", dir.display());
}
