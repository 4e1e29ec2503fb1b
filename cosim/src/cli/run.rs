//! `cosim run SYSTEM`: simulates an SSP 1.0 system (`.ssp` archive or `.ssd` file) of FMU
//! components and writes every component output as CSV in FMPy's format (see
//! [`cosim::system`] for the checks and the algorithms).

use super::simulate::write_output;
use super::values::{finite, positive};
use anyhow::Context;
use clap::Args;
use cosim::master::InputTable;
use cosim::system::{self, Algorithm, RunOptions};
use result_files::{write_result_csv, RealFormat};
use std::path::PathBuf;

/// Arguments of `cosim run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The system: an SSP 1.0 archive (.ssp) or a system structure description (.ssd).
    system: PathBuf,
    /// Values of the system's input connectors: CSV with a `time` column and one column per
    /// connector, interpolated as by `cosim simulate --input`, converted from the connector's
    /// unit and set at each communication point on every component input it is connected to
    /// (as for `cosim simulate --input`, the row of t_k, k ≥ 1, is recorded before the values
    /// of t_k are set).
    #[arg(long, value_name = "CSV")]
    input: Option<PathBuf>,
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
    /// Output CSV file (default: standard output), written atomically. Columns:
    /// time, then COMPONENT.VARIABLE for every output of every component.
    #[arg(long, value_name = "CSV")]
    out: Option<PathBuf>,
    /// Write Reals with N significant digits (`%.<N>g`, as older FMPy versions did); by default
    /// each is the shortest text that reads back to the same double, as FMPy 0.3.32 writes it.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u8).range(1..=17))]
    digits: Option<u8>,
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

/// Runs the system, prints the warnings to standard error and writes the result.
pub fn run(args: &RunArgs) -> anyhow::Result<()> {
    let options = RunOptions {
        start: args.start,
        stop: args.stop,
        step: args.step,
        algorithm: args.algorithm,
        component_steps: args.component_steps.clone(),
        input: args
            .input
            .as_deref()
            .map(InputTable::from_csv)
            .transpose()?,
    };
    let result = system::run(&args.system, &options)
        .with_context(|| format!("cannot run system {}", args.system.display()))?;
    for warning in &result.warnings {
        eprintln!("warning: {warning}");
    }
    write_output(args.out.as_deref(), |out| {
        write_result_csv(
            out,
            &result.names,
            &result.kinds,
            &result.rows,
            RealFormat::from_digits(args.digits),
        )
    })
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
