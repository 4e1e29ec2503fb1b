//! The `cosim` command line: argument definitions (clap) and the dispatch to the
//! subcommands. [`main`] is the whole program; the stock `cosim` binary runs it with
//! [`Laws::builtin`], and a user's binary with its own laws registered as well (see
//! [`crate::master::laws`] and `examples/custom_law/`).
//!
//! Errors are printed as one line with their whole cause chain (`error: a: b: c`) and the
//! process exits with status 1; a run of `cosim ilc` stopped by SIGINT/SIGTERM after a
//! completed trial exits with status 130.

mod compare;
mod drift;
mod ilc;
mod inspect;
mod isolate;
mod isolate_model;
mod isolate_run;
mod passed_input;
mod run;
mod signals;
mod simulate;
mod sweep;
mod validate;
mod values;

use crate::master::Laws;
use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// FMI 2.0 Co-Simulation: inspect and simulate FMUs, and run iterative learning control
/// experiments on a robot-arm plant FMU.
#[derive(Debug, Parser)]
#[command(name = "cosim", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Show an FMU's model, capabilities, default experiment and variables.
    Inspect(inspect::InspectArgs),
    /// Simulate an FMU with optional inputs and write the outputs as CSV.
    Simulate(simulate::SimulateArgs),
    /// List every rule of FMI 2.0 an FMU's model description breaks (as `fmpy validate`);
    /// exit status 1 when there is any.
    Validate(validate::ValidateArgs),
    /// Run an iterative-learning-control experiment on the TwoLinkArm plant FMU.
    Ilc(Box<ilc::IlcArgs>),
    /// Compare the learning curves of several `cosim ilc` results (table and plot).
    Compare(compare::CompareArgs),
    /// Run one ILC experiment per parameter set (grid or Monte Carlo) in parallel.
    Sweep(sweep::SweepArgs),
    /// Join the shards of a sweep (`cosim sweep --shard K/N`) into one result.
    SweepMerge(sweep::SweepMergeArgs),
    /// Simulate an SSP 1.0 system (.ssp or .ssd) of FMUs and write all outputs as CSV.
    Run(run::RunArgs),
    /// The child process of `--isolate` (simulate, ilc, run, sweep; internal).
    #[command(name = "__fmu-worker", hide = true, subcommand)]
    FmuWorker(isolate::WorkerCommand),
    /// The child process of the model of `ilc --isolate` and `sweep --isolate` with a
    /// model-based law (internal).
    #[command(name = "__model-worker", hide = true, subcommand)]
    ModelWorker(isolate_model::ModelWorkerCommand),
}

/// How a successful command ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Everything asked for was done.
    Done,
    /// Stopped early on request (SIGINT/SIGTERM) after saving all completed work.
    Interrupted,
    /// `cosim validate` found problems (exit status 1, no error message).
    Findings,
}

/// Runs the parsed command; `cosim ilc --law NAME` and `cosim sweep --law NAME` look NAME up
/// in `laws`.
pub fn run(cli: Cli, laws: &Laws) -> anyhow::Result<Outcome> {
    match cli.command {
        Command::Inspect(args) => inspect::run(&args).map(|()| Outcome::Done),
        Command::Simulate(args) => simulate::run(&args).map(|()| Outcome::Done),
        Command::Validate(args) => validate::run(&args).map(|verdict| match verdict {
            validate::Verdict::Clean => Outcome::Done,
            validate::Verdict::Findings => Outcome::Findings,
        }),
        Command::Ilc(args) => ilc::run(&args, laws),
        Command::Compare(args) => compare::run(&args).map(|()| Outcome::Done),
        Command::Sweep(args) => sweep::run(&args, laws).map(|()| Outcome::Done),
        Command::SweepMerge(args) => sweep::merge(&args).map(|()| Outcome::Done),
        Command::Run(args) => run::run(&args).map(|()| Outcome::Done),
        Command::FmuWorker(args) => isolate::worker(&args, laws).map(|()| Outcome::Done),
        Command::ModelWorker(args) => isolate_model::worker(&args, laws).map(|()| Outcome::Done),
    }
}

/// The `cosim` program with the learning laws `laws`: sets up logging (`RUST_LOG`, default
/// `warn`), parses the command line, runs it and maps the result to the exit status (0, 1
/// with the error on stderr, or 130 when stopped by a signal).
pub fn main(laws: &Laws) -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    if let Err(e) = signals::install() {
        eprintln!("error: {e:#}");
        return ExitCode::FAILURE;
    }
    match run(Cli::parse(), laws) {
        Ok(Outcome::Done) => ExitCode::SUCCESS,
        Ok(Outcome::Interrupted) => ExitCode::from(130),
        Ok(Outcome::Findings) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("error: {}", report(&e));
            ExitCode::FAILURE
        }
    }
}

/// `e` and its causes joined by ": ", leaving out a cause that its parent's message already
/// ends with (many errors show their source, which the chain then repeats).
fn report(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let part = cause.to_string();
        if text.ends_with(&part) {
            continue;
        }
        if !text.is_empty() {
            text.push_str(": ");
        }
        text.push_str(&part);
    }
    text
}
