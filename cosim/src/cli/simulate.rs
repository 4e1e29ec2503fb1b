//! `cosim simulate FMU`: one simulation with optional CSV inputs, written as CSV in FMPy's
//! format (see [`cosim::master::simulate`] for the stepping and
//! [`cosim::master::input`] for how inputs are interpolated).

use super::values::{finite, positive};
use anyhow::Context;
use atomic_write::write_atomically;
use clap::Args;
use cosim::master::{
    recorded_outputs, simulate, FmuSlave, InputTable, Restart, SimulationSpec, SlaveSetup,
};
use cosim::output::{write_result_csv, FMPY_SIGNIFICANT_DIGITS};
use fmi_import::Fmu;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Arguments of `cosim simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The FMU (.fmu file, Co-Simulation).
    fmu: PathBuf,
    /// Input signals: CSV with a `time` column and one column per input variable, linearly
    /// interpolated between rows (first/last value held outside; at a repeated time the later
    /// row applies), applied at each communication point and held over the step. As in
    /// FMPy, the row of t_n (n ≥ 1) is recorded at the end of the step, before the inputs of
    /// t_n are applied: outputs with direct feedthrough show the inputs held over that step.
    #[arg(long, value_name = "CSV")]
    input: Option<PathBuf>,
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
    /// Output CSV file (default: standard output), written atomically.
    #[arg(long, value_name = "CSV")]
    out: Option<PathBuf>,
    /// Significant digits of the numbers (`%.<N>g`); FMPy writes 6, 17 keeps every bit.
    #[arg(long, value_name = "N", default_value_t = FMPY_SIGNIFICANT_DIGITS as u8,
          value_parser = clap::value_parser!(u8).range(1..=17))]
    digits: u8,
}

/// Runs the simulation and writes the result.
pub fn run(args: &SimulateArgs) -> anyhow::Result<()> {
    let input = args
        .input
        .as_deref()
        .map(InputTable::from_csv)
        .transpose()?;
    let fmu =
        Fmu::open(&args.fmu).with_context(|| format!("cannot open FMU {}", args.fmu.display()))?;
    let md = fmu.model_description();
    let spec = SimulationSpec::for_fmu(&fmu, args.start, args.stop, args.step);
    spec.validate()?;
    let outputs = recorded_outputs(&fmu);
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
    let mut slave = FmuSlave::new(&fmu, "simulate", setup).with_context(|| match &args.input {
        Some(p) => format!(
            "cannot set up {} with inputs from {}",
            md.model_name,
            p.display()
        ),
        None => format!("cannot set up {}", md.model_name),
    })?;
    let rows = simulate(&mut slave, input.as_ref(), &spec)?;
    slave.instance_mut().terminate()?;
    let names: Vec<String> = std::iter::once("time".to_owned()).chain(outputs).collect();
    let write =
        |out: &mut dyn Write| write_result_csv(out, &names, &rows, usize::from(args.digits));
    write_output(args.out.as_deref(), write)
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
