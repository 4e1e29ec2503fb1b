//! Opens any FMI 2.0 Co-Simulation FMU, instantiates it, sets the `NAME=VALUE` assignments
//! (parameters, and inputs held over the run), steps it over its default experiment (or to
//! `STOP` in steps of `STEP`) and prints its Real outputs as CSV.
//!
//! ```text
//! cargo run -p fmi-import --example step -- FMU [STOP [STEP]] [NAME=VALUE ...]
//! ```

use fmi_import::{Fmu, ValueType};
use model_description::VariableType;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(args: &[String]) -> Result<(), Box<dyn std::error::Error>> {
    let (assignments, args): (Vec<&String>, Vec<&String>) =
        args.iter().partition(|a| a.contains('='));
    let path = args
        .first()
        .ok_or("usage: step FMU [STOP [STEP]] [NAME=VALUE ...]")?;
    let number = |i: usize| args.get(i).map(|a| a.parse::<f64>()).transpose();
    let fmu = Fmu::open(path)?;
    let experiment = fmu
        .model_description()
        .default_experiment
        .clone()
        .unwrap_or_default();
    let start = experiment.start_time.unwrap_or(0.0);
    let stop = number(1)?.or(experiment.stop_time).unwrap_or(start + 1.0);
    let step = number(2)?
        .or(experiment.step_size)
        .unwrap_or((stop - start) / 100.0);
    if !(step > 0.0 && stop > start) {
        return Err(format!("need STOP > {start} and STEP > 0, got {stop} and {step}").into());
    }
    let names: Vec<&str> = fmu
        .model_description()
        .outputs()
        .filter(|v| matches!(v.ty, VariableType::Real(_)))
        .map(|v| v.name.as_str())
        .collect();
    let outputs = fmu.refs(ValueType::Real, &names)?;
    let mut instance = fmu.instantiate("step", false)?;
    for text in assignments {
        instance.set_parameter_str(text)?;
    }
    instance.initialize(start, Some(stop))?;
    let mut values = vec![0.0; names.len()];
    println!("time,{}", names.join(","));
    let steps = ((stop - start) / step).round() as u64;
    for n in 0..=steps {
        let t = start + n as f64 * step;
        instance.get_reals(&outputs, &mut values)?;
        let row: Vec<String> = values.iter().map(f64::to_string).collect();
        println!("{t},{}", row.join(","));
        if n < steps {
            instance.do_step(t, step, true)?;
        }
    }
    instance.terminate()?;
    Ok(())
}
