//! `--isolate` and `--call-timeout` of `cosim simulate`, `cosim ilc`, `cosim run` and
//! `cosim sweep`: the FMU instance lives in a child process, this program run as
//! `cosim __fmu-worker COMMAND ARGS` (the command's own arguments, parsed again; what the
//! master read of them, simulate's and run's `--input` and ilc's `--trajectory`, is passed,
//! not read again: `passed_input`), served by [`slave_host::isolate::WorkerChannel`] and
//! driven by [`slave_host::isolate::IsolatedSlave`].
//! What the workers of simulate and ilc build and tell the master is here, those of run and
//! sweep in `isolate_run`; the protocol and the process handling are in
//! [`slave_host::isolate`].

use super::ilc::IlcArgs;
use super::passed_input::{receive, received, InputFdArg, PassedInput, ReadInput};
use super::simulate::{prepare, Prepared, SimulateArgs};
use super::values::positive;
use anyhow::Context;
use clap::{Args, Subcommand};
use controller::Trajectory;
use cosim::master::input::InputKind;
use cosim::master::{arm_slave, run_records, EndingSlave, Laws, SimulationSpec};
use result_files::ColumnKind;
use serde::{Deserialize, Serialize};
use slave_host::isolate::{IsolatedSlave, Isolation, WorkerChannel};
use std::ffi::OsString;
use std::sync::Arc;
use std::time::Duration;

/// The name of the hidden worker subcommand.
pub const WORKER_COMMAND: &str = "__fmu-worker";

/// `--isolate` and `--call-timeout`.
#[derive(Debug, Clone, Args)]
pub struct IsolateArgs {
    /// Run each FMU instance in a child process (this program, over shared memory; a model
    /// over pipes): a crash, abort or exit of the FMU becomes an error naming the FMU, the
    /// function and the signal or exit status, and what was computed so far is kept
    /// (simulate and run: in `--out`'s `.partial` file; ilc: the completed trials in
    /// summary.csv and the memory; sweep: the other sets, the failing set's reason in
    /// sweep.csv). For `cosim run` each component has a process of its own, and an error
    /// also names the component; for `cosim ilc` the plant instance the trials run through;
    /// for `cosim sweep` each set's plant, and the sweep's process loads no FMU library at
    /// all. With a law that learns from a model (norm-optimal), the model instances of its
    /// sensitivity (of `cosim ilc`, of each set of `cosim sweep`) run in a child process of
    /// their own too.
    #[arg(long)]
    pub(super) isolate: bool,
    /// With --isolate: an FMI call (the set-up of the instance counting as one), or one
    /// build of a model's sensitivity, that takes longer than S seconds kills the child
    /// process and fails the run, naming the FMU and the function.
    #[arg(long = "call-timeout", value_name = "S", requires = "isolate", value_parser = positive)]
    call_timeout: Option<f64>,
}

impl IsolateArgs {
    /// How to isolate: this program as the worker, with the timeout.
    pub(super) fn isolation(&self) -> anyhow::Result<Isolation> {
        Ok(Isolation {
            program: std::env::current_exe()
                .context("cannot find the cosim program to isolate the FMU")?,
            call_timeout: self.call_timeout.map(Duration::from_secs_f64),
        })
    }
}

/// The commands a worker hosts the FMU instance of.
#[derive(Debug, Subcommand)]
pub enum WorkerCommand {
    /// The instance of `cosim simulate ARGS [--input-fd FD]`.
    Simulate(SimulateWorkerArgs),
    /// The plant instance of `cosim ilc ARGS [--input-fd FD]`.
    Ilc(Box<IlcWorkerArgs>),
    /// One component of `cosim run ARGS --component INDEX`.
    Run(Box<super::isolate_run::RunWorkerArgs>),
    /// One set's plant of `cosim sweep ARGS --isolate` (`--set INDEX`).
    Sweep(Box<super::sweep::SweepSetArgs>),
}

/// `cosim __fmu-worker COMMAND ARGS`: sets the instance up as COMMAND does in process, greets
/// the master and serves it until it closes the mailbox (a sweep's law looked up in `laws`).
/// A failed set-up is reported to the master, which reports it as its own error.
pub fn worker(command: &WorkerCommand, laws: &Laws) -> anyhow::Result<()> {
    let channel = WorkerChannel::take_stdio().context("the FMU worker's shared memory")?;
    let served = match command {
        WorkerCommand::Simulate(args) => match simulate_worker(args) {
            Ok((mut slave, greeting)) => channel.serve(&mut *slave, greeting),
            Err(e) => channel.refuse(&super::report(&e)),
        },
        WorkerCommand::Ilc(args) => match ilc_worker(args) {
            Ok((mut slave, records)) => channel.serve(&mut slave, records),
            Err(e) => channel.refuse(&super::report(&e)),
        },
        WorkerCommand::Run(args) => match super::isolate_run::component_worker(args) {
            Ok((mut slave, name)) => channel.serve(&mut slave, name),
            Err(e) => channel.refuse(&super::report(&e)),
        },
        WorkerCommand::Sweep(args) => match super::isolate_run::sweep_plant_worker(args, laws) {
            Ok(mut slave) => channel.serve(&mut slave, ()),
            Err(e) => channel.refuse(&super::report(&e)),
        },
    };
    Ok(served?)
}

/// The arguments of the worker of this process's command: `__fmu-worker` and this
/// process's own arguments (the command first).
pub(super) fn worker_args() -> Vec<OsString> {
    std::iter::once(OsString::from(WORKER_COMMAND))
        .chain(std::env::args_os().skip(1))
        .collect()
}

/// `cosim __fmu-worker simulate ARGS [--input-fd FD]`: the master's arguments, and where it
/// passed the `--input` table it read.
#[derive(Debug, Args)]
pub struct SimulateWorkerArgs {
    #[command(flatten)]
    simulate: SimulateArgs,
    #[command(flatten)]
    input: InputFdArg,
}

/// `cosim __fmu-worker ilc ARGS [--input-fd FD]` (and `cosim __model-worker ilc …`): the
/// master's arguments, and where it passed the `--trajectory` file it read.
#[derive(Debug, Args)]
pub struct IlcWorkerArgs {
    #[command(flatten)]
    pub(super) ilc: IlcArgs,
    #[command(flatten)]
    pub(super) input: InputFdArg,
}

impl IlcWorkerArgs {
    /// The trajectory of the master's `--trajectory` file as it passed it, or the paper's.
    pub(super) fn trajectory(&self) -> anyhow::Result<Arc<dyn Trajectory>> {
        let path = self.ilc.trajectory.as_deref();
        let read = received("--trajectory", path, &self.input)?;
        super::ilc::parse_trajectory(read.as_ref().map(|(path, bytes)| (*path, bytes.as_slice())))
    }
}

/// What the worker of `cosim simulate` tells the master.
#[derive(Debug, Serialize, Deserialize)]
struct SimulateGreeting {
    names: Vec<String>,
    /// Column kinds: `r`eal, `i`nteger, `b`oolean.
    kinds: String,
    /// Input kinds: `c`ontinuous, `d`iscrete Real, `i`nteger, `b`oolean.
    input_kinds: String,
    start: f64,
    stop: f64,
    step: f64,
    variable_step: bool,
}

/// Starts the worker of `cosim simulate`, passing it the `input` the master read, and
/// returns it as the slave to simulate.
pub(super) fn spawn_simulate(
    args: &SimulateArgs,
    input: Option<ReadInput>,
) -> anyhow::Result<Prepared<dyn EndingSlave>> {
    let isolation = args.isolation.isolation()?;
    let passed = input
        .as_ref()
        .map(|read| PassedInput::new(read.text.as_bytes()))
        .transpose()?;
    let mut worker = worker_args();
    worker.extend(passed.iter().flat_map(PassedInput::args));
    let (slave, hello): (IsolatedSlave, SimulateGreeting) =
        IsolatedSlave::spawn(&isolation, &worker, &args.fmu)?;
    // The worker has greeted: it has read the input.
    drop(passed);
    let kinds = hello.kinds.chars().map(column_kind).collect();
    let input_kinds: Vec<InputKind> = hello.input_kinds.chars().map(input_kind).collect();
    let input = input
        .map(|read| read.table.with_kinds(&input_kinds))
        .transpose()?;
    Ok(Prepared {
        slave: Box::new(slave),
        input,
        spec: SimulationSpec {
            start: hello.start,
            stop: hello.stop,
            step: hello.step,
            variable_step: hello.variable_step,
        },
        names: hello.names,
        kinds,
    })
}

/// The worker's slave of `cosim simulate`: prepared as in process, with the input table the
/// master passed.
fn simulate_worker(
    args: &SimulateWorkerArgs,
) -> anyhow::Result<(Box<dyn EndingSlave>, SimulateGreeting)> {
    let input = receive(args.simulate.input.as_deref(), &args.input)?;
    let prepared = prepare(&args.simulate, input)?;
    let greeting = SimulateGreeting {
        names: prepared.names,
        kinds: prepared.kinds.iter().map(|k| kind_char(*k)).collect(),
        input_kinds: prepared
            .input
            .as_ref()
            .map(|t| t.kinds().iter().map(|k| input_kind_char(*k)).collect())
            .unwrap_or_default(),
        start: prepared.spec.start,
        stop: prepared.spec.stop,
        step: prepared.spec.step,
        variable_step: prepared.spec.variable_step,
    };
    Ok((prepared.slave, greeting))
}

/// Starts the worker of `cosim ilc`'s plant, passing it the bytes of the `--trajectory` file
/// the master read; returns it with the plant's run settings ([`run_records`]) for the memory.
pub(super) fn spawn_ilc_plant(
    args: &IlcArgs,
    trajectory: Option<&[u8]>,
) -> anyhow::Result<(IsolatedSlave, Vec<(String, String)>)> {
    let isolation = args.isolation.isolation()?;
    let passed = trajectory.map(PassedInput::new).transpose()?;
    let mut worker = worker_args();
    worker.extend(passed.iter().flat_map(PassedInput::args));
    Ok(IsolatedSlave::spawn(&isolation, &worker, &args.fmu)?)
}

/// The worker's slave of `cosim ilc`: the plant as [`arm_slave`] sets it up in process, on
/// the trajectory the master passed.
fn ilc_worker(
    worker: &IlcWorkerArgs,
) -> anyhow::Result<(cosim::master::FmuSlave, Vec<(String, String)>)> {
    let args = &worker.ilc;
    let trajectory = worker.trajectory()?;
    let config = args.plant_config()?;
    let fmu = fmi_import::Fmu::open(&args.fmu)
        .with_context(|| format!("cannot open FMU {}", args.fmu.display()))?;
    let records = run_records(fmu.described(), &config)?;
    let slave = arm_slave(&fmu, "plant", &*trajectory as &dyn Trajectory, &config)
        .with_context(|| format!("cannot set up the ILC experiment on {}", args.fmu.display()))?;
    Ok((slave, records))
}

fn kind_char(kind: ColumnKind) -> char {
    match kind {
        ColumnKind::Real => 'r',
        ColumnKind::Integer => 'i',
        ColumnKind::Boolean => 'b',
    }
}

fn column_kind(c: char) -> ColumnKind {
    match c {
        'i' => ColumnKind::Integer,
        'b' => ColumnKind::Boolean,
        _ => ColumnKind::Real,
    }
}

fn input_kind_char(kind: InputKind) -> char {
    match kind {
        InputKind::Continuous => 'c',
        InputKind::DiscreteReal => 'd',
        InputKind::Integer => 'i',
        InputKind::Boolean => 'b',
    }
}

fn input_kind(c: char) -> InputKind {
    match c {
        'd' => InputKind::DiscreteReal,
        'i' => InputKind::Integer,
        'b' => InputKind::Boolean,
        _ => InputKind::Continuous,
    }
}
