//! `cosim run SYSTEM`: simulates an SSP 1.0 system (`.ssp` archive or `.ssd` file) of FMU
//! components and writes every component output as CSV in FMPy's format (see
//! [`cosim::system`] for the checks and the algorithms). With `--out FILE` the rows go to
//! `FILE.partial` as they are computed, renamed to `FILE` when the run completes; with
//! `--isolate` each component runs in a worker process of its own (`isolate_run`).

use super::simulate::{refuse_non_finite, simulate_to_file, simulate_to_stdout};
use super::values::{finite, positive};
use anyhow::Context;
use clap::Args;
use cosim::master::InputTable;
use cosim::system::{open_fmus, Algorithm, RunOptions, SystemSetup, SystemSlave};
use fmi_import::Fmu;
use result_files::{ColumnKind, RealFormat};
use std::path::PathBuf;

/// Arguments of `cosim run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The system: an SSP 1.0 archive (.ssp) or a system structure description (.ssd).
    pub(super) system: PathBuf,
    /// Values of the system's input connectors: CSV with a `time` column and one column per
    /// connector, interpolated as by `cosim simulate --input`, converted from the connector's
    /// unit and set at each communication point on every component input it is connected to
    /// (as for `cosim simulate --input`, the row of t_k, k ≥ 1, is recorded before the values
    /// of t_k are set).
    #[arg(long, value_name = "CSV")]
    pub(super) input: Option<PathBuf>,
    /// Start time [s] (default: the SSD's DefaultExperiment, else 0).
    #[arg(long, value_name = "T0", value_parser = finite)]
    start: Option<f64>,
    /// Stop time [s] (default: the SSD's DefaultExperiment, else start + 1).
    #[arg(long, value_name = "T", value_parser = finite)]
    stop: Option<f64>,
    /// Communication step [s] (default: the smallest DefaultExperiment stepSize of the FMUs,
    /// else (stop − start)/500).
    #[arg(long, value_name = "H", value_parser = positive)]
    step: Option<f64>,
    /// jacobi: inputs from the outputs of the previous step (one-step delay through direct
    /// feedthrough); gauss-seidel: inputs and outputs resolved in dependency order at every
    /// communication point (no delay; algebraic loops are an error).
    #[arg(long, value_name = "ALGORITHM", default_value = "jacobi",
          value_parser = clap::builder::ValueParser::new(str::parse::<Algorithm>))]
    algorithm: Algorithm,
    /// A component's own step h_c = H/N for a whole N (repeatable; overrides the SSD's
    /// org.ilcosim ComponentStep annotation).
    #[arg(long = "component-step", value_name = "NAME=H", value_parser = component_step)]
    component_steps: Vec<(String, f64)>,
    /// Output CSV file (default: standard output): each row is written to FILE.partial as it
    /// is computed, and the file is renamed to FILE when the run completes. Columns:
    /// time, then COMPONENT.VARIABLE for every output of every component.
    #[arg(long, value_name = "CSV")]
    out: Option<PathBuf>,
    /// Write Reals with N significant digits (`%.<N>g`, as older FMPy versions did); by default
    /// each is the shortest text that reads back to the same double, as FMPy 0.3.32 writes it.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u8).range(1..=17))]
    digits: Option<u8>,
    /// Accept NaN and ±inf outputs. By default the results are written, the first
    /// non-finite value is reported (component, variable and time) and the exit status is
    /// non-zero.
    #[arg(long)]
    allow_non_finite: bool,
    #[command(flatten)]
    isolation: super::isolate::IsolateArgs,
}

impl RunArgs {
    /// The settings of the run, with the table of its `--input` CSV.
    pub(super) fn options(&self, input: Option<InputTable>) -> RunOptions {
        RunOptions {
            start: self.start,
            stop: self.stop,
            step: self.step,
            algorithm: self.algorithm,
            component_steps: self.component_steps.clone(),
            input,
        }
    }
}

/// `NAME=H` with H a positive number.
fn component_step(text: &str) -> Result<(String, f64), String> {
    let (name, step) = text
        .split_once('=')
        .ok_or_else(|| format!("`{text}` is not NAME=H"))?;
    if name.trim().is_empty() {
        return Err(format!("`{text}` has no component name before '='"));
    }
    Ok((name.trim().to_owned(), positive(step)?))
}

/// Runs the system, prints the warnings to standard error and writes the result. An `--out`
/// file from an earlier run is removed first, so a failing run never leaves it looking like
/// this run's result.
pub fn run(args: &RunArgs) -> anyhow::Result<()> {
    if let Some(out) = &args.out {
        atomic_write::remove_if_present(out)
            .with_context(|| format!("cannot remove the earlier result {}", out.display()))?;
    }
    let cannot = || format!("cannot run system {}", args.system.display());
    let (text, table) = match super::passed_input::read(args.input.as_deref())? {
        Some(read) => (Some(read.text), Some(read.table)),
        None => (None, None),
    };
    let options = args.options(table);
    let ssp = ssp::read(&args.system).with_context(cannot)?;
    let (setup, mut slave) = match args.isolation.isolate {
        true => super::isolate_run::spawn_system(&args.isolation, &ssp, &options, text.as_deref()),
        false => in_process(&ssp, &options),
    }
    .with_context(cannot)?;
    for warning in &setup.warnings {
        eprintln!("warning: {warning}");
    }
    let names: Vec<String> = std::iter::once("time".to_owned())
        .chain(slave.output_names())
        .collect();
    let kinds: Vec<ColumnKind> = std::iter::once(ColumnKind::Real)
        .chain(slave.output_kinds())
        .collect();
    let format = RealFormat::from_digits(args.digits);
    let (input, spec) = (options.input.as_ref(), &setup.spec);
    let found = match args.out.as_deref() {
        Some(path) => simulate_to_file(&mut slave, input, spec, path, &names, &kinds, format),
        None => simulate_to_stdout(&mut slave, input, spec, &names, &kinds, format),
    }
    .with_context(cannot)?;
    // The results are complete before the components are terminated: a failure (or a
    // crash) there is reported without losing them.
    let shown = args
        .out
        .as_ref()
        .map_or("standard output".to_owned(), |p| p.display().to_string());
    slave.terminate().with_context(|| {
        format!("the simulation completed and its results are in {shown}, but ending it failed")
    })?;
    refuse_non_finite(found, args.allow_non_finite)
}

/// The system of `ssp` with its components in this process.
fn in_process(ssp: &ssp::Ssp, options: &RunOptions) -> anyhow::Result<(SystemSetup, SystemSlave)> {
    let fmus = open_fmus(ssp)?;
    let descriptions: Vec<_> = fmus.iter().map(Fmu::model_description).collect();
    let setup = SystemSetup::new(ssp, &descriptions, options)?;
    let slave = SystemSlave::new(setup.plan.clone(), &fmus, setup.spec.start, setup.spec.stop)?;
    Ok((setup, slave))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn component_steps_are_name_and_positive_step() {
        assert_eq!(component_step("A=1e-4"), Ok(("A".to_owned(), 1e-4)));
        assert!(component_step("A").unwrap_err().contains("NAME=H"));
        assert!(component_step("=1e-4")
            .unwrap_err()
            .contains("no component name"));
        assert!(component_step("A=0")
            .unwrap_err()
            .contains("greater than zero"));
    }
}
