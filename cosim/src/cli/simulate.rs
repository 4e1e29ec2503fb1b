//! `cosim simulate FMU`: one simulation with optional CSV inputs, written as CSV in FMPy's
//! format (see [`cosim::master::simulate`] for the stepping and
//! [`cosim::master::input`] for how inputs are interpolated).

use super::values::{finite, positive};
use anyhow::Context;
use atomic_write::write_atomically;
use clap::Args;
use cosim::master::input::InputKind;
use cosim::master::{
    first_non_finite, recorded_variables, simulate, simulate_with, EndingSlave, FmuSlave,
    InputTable, NonFinite, NonFiniteScan, Restart, SimulationSpec, Slave, SlaveSetup,
};
use fmi_import::{Fmu, OpenOptions};
use model_description::{Variability, VariableKind};
use result_files::{partial_path, write_result_csv, ColumnKind, PartialCsv, RealFormat};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Arguments of `cosim simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The FMU (.fmu file, Co-Simulation).
    pub(super) fmu: PathBuf,
    /// Input signals: CSV with a `time` column and one column per input variable (Real,
    /// Integer, Enumeration or Boolean), applied at each communication point and held over
    /// the step. Continuous Reals are linearly interpolated between rows (first/last value
    /// held outside; at a repeated time the later row applies); Integers, Booleans (0, 1,
    /// true, false) and discrete Reals take the last row at or before the point. As in
    /// FMPy, the row of t_n (n ≥ 1) is recorded at the end of the step, before the inputs of
    /// t_n are applied: outputs with direct feedthrough show the inputs held over that step.
    #[arg(long, value_name = "CSV")]
    pub(super) input: Option<PathBuf>,
    /// Set a parameter before initialization (repeatable); enumerations take item names.
    #[arg(long = "param", value_name = "NAME=VALUE")]
    params: Vec<String>,
    /// Start time [s] (default: the FMU's DefaultExperiment, else 0).
    #[arg(long, value_name = "T0", value_parser = finite)]
    start: Option<f64>,
    /// Stop time [s] (default: the FMU's DefaultExperiment, else start + 1).
    #[arg(long, value_name = "T1", value_parser = finite)]
    stop: Option<f64>,
    /// Communication step [s] (default: the FMU's DefaultExperiment, else (stop − start)/500).
    #[arg(long, value_name = "H", value_parser = positive)]
    step: Option<f64>,
    /// Variables to record (any Real, Integer, Enumeration or Boolean variable: outputs,
    /// locals, parameters), as FMPy's `--output-variables`; by default the outputs (an FMU
    /// without outputs: its states, else its first five variables, as FMPy). Columns are
    /// ordered as FMPy orders them: Reals, then Integers, then Booleans, each in
    /// model-description order.
    #[arg(long = "output-variables", value_name = "VARIABLE", num_args = 1..)]
    output_variables: Option<Vec<String>>,
    /// Refuse an FMU whose model description breaks any rule of FMI 2.0 (by default only
    /// rules that make a simulation impossible or unsafe refuse it, the others are warnings;
    /// `cosim validate` lists them all).
    #[arg(long)]
    strict: bool,
    /// Output CSV file (default: standard output), written atomically.
    #[arg(long, value_name = "CSV")]
    out: Option<PathBuf>,
    /// Write Reals with N significant digits (`%.<N>g`, as older FMPy versions did); by default
    /// each is the shortest text that reads back to the same double, as FMPy 0.3.32 writes it.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u8).range(1..=17))]
    digits: Option<u8>,
    /// Accept NaN and ±inf outputs. By default the results are written, the first
    /// non-finite value is reported (variable and time) and the exit status is non-zero.
    #[arg(long)]
    allow_non_finite: bool,
    #[command(flatten)]
    pub(super) isolation: super::isolate::IsolateArgs,
}

/// Runs the simulation and writes the result.
/// An `--out` file from an earlier run is removed first, so a failing run never leaves it
/// looking like this run's result.
pub fn run(args: &SimulateArgs) -> anyhow::Result<()> {
    if let Some(out) = &args.out {
        atomic_write::remove_if_present(out)
            .with_context(|| format!("cannot remove the earlier result {}", out.display()))?;
    }
    let input = super::passed_input::read(args.input.as_deref())?;
    let mut prepared: Prepared<dyn EndingSlave> = if args.isolation.isolate {
        super::isolate::spawn_simulate(args, input)?
    } else {
        let in_process = prepare(args, input.map(|read| read.table))?;
        Prepared {
            slave: in_process.slave,
            input: in_process.input,
            spec: in_process.spec,
            names: in_process.names,
            kinds: in_process.kinds,
        }
    };
    let Prepared {
        slave,
        input,
        spec,
        names,
        kinds,
    } = &mut prepared;
    let (slave, input, spec, names, kinds) =
        (&mut **slave, input.as_ref(), *spec, &*names, &*kinds);
    let format = RealFormat::from_digits(args.digits);
    let found = match args.out.as_deref() {
        Some(path) => simulate_to_file(slave, input, &spec, path, names, kinds, format)?,
        None => simulate_to_stdout(slave, input, &spec, names, kinds, format)?,
    };
    // The results are complete on disk before the FMU is terminated and freed: a failure
    // (or a crash) there is reported without losing them.
    let shown = args
        .out
        .as_ref()
        .map_or("standard output".to_owned(), |p| p.display().to_string());
    slave
        .end()
        .map_err(|e| anyhow::anyhow!(e))
        .with_context(|| {
            format!("the simulation completed and its results are in {shown}, but ending it failed")
        })?;
    refuse_non_finite(found, args.allow_non_finite)
}

/// The error of a result that holds a NaN or ±inf, `found` naming the first (variable and
/// time), unless `allow` (`--allow-non-finite`); the rows are written already.
pub(super) fn refuse_non_finite(found: Option<NonFinite>, allow: bool) -> anyhow::Result<()> {
    match found {
        Some(found) if !allow => Err(anyhow::anyhow!(
            "{found}; the results are written, --allow-non-finite accepts them"
        )),
        _ => Ok(()),
    }
}

/// Simulates and writes the rows to standard output at the end; returns the first
/// non-finite value written, if any.
pub(super) fn simulate_to_stdout(
    slave: &mut dyn Slave,
    input: Option<&InputTable>,
    spec: &SimulationSpec,
    names: &[String],
    kinds: &[ColumnKind],
    format: RealFormat,
) -> anyhow::Result<Option<NonFinite>> {
    let rows = simulate(slave, input, spec)?;
    write_output(None, |out| {
        write_result_csv(out, names, kinds, &rows, format)
    })?;
    Ok(first_non_finite(names, &rows))
}

/// Simulates with each row written to `path.partial` as it is computed, renamed to `path`
/// when the run completes (an older `path` is removed first), keeping no row in memory.
/// Returns the first non-finite value written, if any. A failed run names the partial file
/// that keeps its rows.
pub(super) fn simulate_to_file(
    slave: &mut dyn Slave,
    input: Option<&InputTable>,
    spec: &SimulationSpec,
    path: &Path,
    names: &[String],
    kinds: &[ColumnKind],
    format: RealFormat,
) -> anyhow::Result<Option<NonFinite>> {
    let mut file = PartialCsv::create(path, names, kinds, format)
        .with_context(|| format!("cannot write {}", partial_path(path).display()))?;
    let mut write_error = None;
    let mut scan = NonFiniteScan::default();
    simulate_with(slave, input, spec, &mut |row| {
        scan.push(names, row);
        if write_error.is_none() {
            write_error = file.push(row).err();
        }
    })
    .with_context(|| {
        format!(
            "the rows computed so far are in {}",
            file.partial().display()
        )
    })?;
    if let Some(e) = write_error {
        return Err(e).with_context(|| format!("cannot write {}", file.partial().display()));
    }
    file.finish()
        .with_context(|| format!("cannot complete {}", path.display()))?;
    Ok(scan.first())
}

/// A slave ready to simulate, with what the run needs to know of it.
pub(super) struct Prepared<S: ?Sized> {
    /// The FMU instance (in this process or isolated), initialized.
    pub(super) slave: Box<S>,
    /// The `--input` table with its columns' kinds.
    pub(super) input: Option<InputTable>,
    /// Start, stop and step.
    pub(super) spec: SimulationSpec,
    /// The result's column names, `time` first.
    pub(super) names: Vec<String>,
    /// The result's column kinds.
    pub(super) kinds: Vec<ColumnKind>,
}

/// In-process preparation (also what an isolated worker runs): opens the FMU, resolves
/// the inputs and recorded variables, sets the parameters and initializes the instance.
pub(super) fn prepare(
    args: &SimulateArgs,
    input: Option<InputTable>,
) -> anyhow::Result<Prepared<FmuSlave>> {
    let options = OpenOptions {
        strict: args.strict,
        ..OpenOptions::default()
    };
    let fmu = Fmu::open_with(&args.fmu, &options)
        .with_context(|| format!("cannot open FMU {}", args.fmu.display()))?;
    let md = fmu.model_description();
    let spec = SimulationSpec::for_fmu(&fmu, args.start, args.stop, args.step);
    spec.validate()?;
    let input = match input {
        Some(table) => {
            let kinds = input_kinds(&fmu, table.names())?;
            Some(table.with_kinds(&kinds)?)
        }
        None => None,
    };
    let recorded = recorded_variables(&fmu, args.output_variables.as_deref())?;
    let outputs: Vec<String> = recorded.iter().map(|r| r.name.clone()).collect();
    let parameters = args
        .params
        .iter()
        .map(|p| fmu.parse_assignment(p))
        .collect::<Result<Vec<_>, _>>()?;
    let setup = SlaveSetup {
        inputs: input
            .as_ref()
            .map(|t| t.names().to_vec())
            .unwrap_or_default(),
        outputs: outputs.clone(),
        parameters,
        start_time: spec.start,
        stop_time: Some(spec.stop),
        restart: Restart::ResetAndInitialize,
    };
    let slave = FmuSlave::new(&fmu, "simulate", setup).with_context(|| match &args.input {
        Some(p) => format!(
            "cannot set up {} with inputs from {}",
            md.model_name,
            p.display()
        ),
        None => format!("cannot set up {}", md.model_name),
    })?;
    let names: Vec<String> = std::iter::once("time".to_owned()).chain(outputs).collect();
    let kinds: Vec<ColumnKind> = std::iter::once(ColumnKind::Real)
        .chain(recorded.iter().map(|r| r.kind))
        .collect();
    Ok(Prepared {
        slave: Box::new(slave),
        input,
        spec,
        names,
        kinds,
    })
}

/// How each of the named input variables is applied (FMPy's rule: a Real of variability
/// discrete or tunable is held like an Integer or Boolean); an unknown variable or a String is
/// an error naming it.
fn input_kinds(fmu: &Fmu, names: &[String]) -> anyhow::Result<Vec<InputKind>> {
    names
        .iter()
        .map(|name| {
            let variable = fmu.variable(name)?;
            Ok(match variable.kind() {
                VariableKind::Real
                    if matches!(
                        variable.variability,
                        Variability::Discrete | Variability::Tunable
                    ) =>
                {
                    InputKind::DiscreteReal
                }
                VariableKind::Real => InputKind::Continuous,
                VariableKind::Integer | VariableKind::Enumeration => InputKind::Integer,
                VariableKind::Boolean => InputKind::Boolean,
                VariableKind::String => {
                    anyhow::bail!("input {name} is a String, which a CSV input cannot set")
                }
            })
        })
        .collect()
}

/// Writes with `write` to `path` atomically, or to standard output.
pub(super) fn write_output(
    path: Option<&Path>,
    write: impl Fn(&mut dyn Write) -> std::io::Result<()>,
) -> anyhow::Result<()> {
    match path {
        Some(path) => write_atomically(path, write)?,
        None => {
            let stdout = std::io::stdout();
            let mut lock = stdout.lock();
            write(&mut lock).context("cannot write to standard output")?;
            lock.flush()?;
        }
    }
    Ok(())
}
