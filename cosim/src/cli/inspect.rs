//! `cosim inspect FMU`: model information, capabilities, default experiment, a table of
//! the variables and the FMI functions the binary exports. It reads, never executes: the
//! library is read as an ELF file and never loaded, so none of the FMU's code runs.

use anyhow::Context;
use clap::Args;
use fmi_import::{Inspection, OpenOptions};
use model_description::{
    ModelDescription, ScalarVariable, SimpleTypeKind, StartValue, VariableType,
};
use std::fmt::Write;
use std::path::PathBuf;

/// Arguments of `cosim inspect`.
#[derive(Debug, Args)]
pub struct InspectArgs {
    /// The FMU (.fmu file).
    fmu: PathBuf,
}

/// Prints the report for `args.fmu` to stdout.
/// A library that cannot be loaded (missing, truncated, foreign, lacking FMI functions) is
/// a warning in the report and makes the exit status non-zero.
pub fn run(args: &InspectArgs) -> anyhow::Result<()> {
    let inspection = fmi_import::inspect(&args.fmu, &OpenOptions::default())
        .with_context(|| format!("cannot open FMU {}", args.fmu.display()))?;
    print!("{}", report(&inspection.description));
    let (text, problem) = binary_report(&inspection);
    print!("{text}");
    match problem {
        Some(problem) => anyhow::bail!("FMU {}: {problem}", args.fmu.display()),
        None => Ok(()),
    }
}

/// The binary's section of the report and what makes it unusable, if anything.
fn binary_report(inspection: &Inspection) -> (String, Option<String>) {
    let mut out = format!(
        "\nBinary {} (read as ELF, not loaded):\n",
        inspection.binary
    );
    let problem = match &inspection.library {
        Ok(image) => {
            let _ = writeln!(
                out,
                "  exports {} FMI functions: {}",
                image.fmi_symbols.len(),
                image.fmi_symbols.join(" ")
            );
            let missing = image.missing_functions();
            (!missing.is_empty()).then(|| {
                format!(
                    "{} does not export the FMI 2.0 functions {}",
                    inspection.binary,
                    missing.join(", ")
                )
            })
        }
        Err(e) => Some(e.to_string()),
    };
    if let Some(problem) = &problem {
        let _ = writeln!(out, "  warning: {problem}");
    }
    (out, problem)
}

/// `yes`/`no`.
fn yes_no(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}

/// The whole report as text.
fn report(md: &ModelDescription) -> String {
    let mut out = String::new();
    let mut field = |name: &str, value: &str| {
        let _ = writeln!(out, "{name:<20} {value}");
    };
    field("Model", &md.model_name);
    field("FMI version", &md.fmi_version);
    field("GUID", &md.guid);
    for (name, value) in [
        ("Description", &md.description),
        ("Author", &md.author),
        ("Version", &md.version),
        ("Generation tool", &md.generation_tool),
        ("License", &md.license),
    ] {
        if let Some(v) = value {
            field(name, v);
        }
    }
    if let Some(date) = &md.generation_date_and_time {
        field("Generated", date.as_str());
    }
    field(
        "Model Exchange",
        if md.model_exchange.is_some() {
            "yes"
        } else {
            "no"
        },
    );
    match &md.co_simulation {
        Some(cs) => {
            field(
                "Co-Simulation",
                &format!("yes (modelIdentifier {})", cs.model_identifier),
            );
            for (name, value) in [
                (
                    "canHandleVariableCommunicationStepSize",
                    cs.can_handle_variable_communication_step_size,
                ),
                ("canInterpolateInputs", cs.can_interpolate_inputs),
                ("canRunAsynchronuously", cs.can_run_asynchronuously),
                ("canGetAndSetFMUstate", cs.can_get_and_set_fmu_state),
                ("canSerializeFMUstate", cs.can_serialize_fmu_state),
                (
                    "providesDirectionalDerivative",
                    cs.provides_directional_derivative,
                ),
                (
                    "canBeInstantiatedOnlyOncePerProcess",
                    cs.can_be_instantiated_only_once_per_process,
                ),
                ("needsExecutionTool", cs.needs_execution_tool),
            ] {
                let _ = writeln!(out, "  {name:<40} {}", yes_no(value));
            }
            let _ = writeln!(
                out,
                "  {:<40} {}",
                "maxOutputDerivativeOrder", cs.max_output_derivative_order
            );
        }
        None => field("Co-Simulation", "no"),
    }
    if let Some(de) = &md.default_experiment {
        let show = |v: Option<f64>| v.map_or("-".to_owned(), |v| v.to_string());
        let _ = writeln!(
            out,
            "{:<20} start {}, stop {}, step {}, tolerance {}",
            "Default experiment",
            show(de.start_time),
            show(de.stop_time),
            show(de.step_size),
            show(de.tolerance)
        );
    }
    let _ = writeln!(out, "\nVariables ({}):", md.model_variables.len());
    out.push_str(&variable_table(md));
    out
}

/// The unit of a variable: its own `unit` or that of its declared type.
fn unit(md: &ModelDescription, v: &ScalarVariable) -> String {
    let VariableType::Real(real) = &v.ty else {
        return String::new();
    };
    real.unit
        .clone()
        .or_else(|| {
            let declared = md.simple_type(real.declared_type.as_deref()?)?;
            match &declared.ty {
                SimpleTypeKind::Real(t) => t.unit.clone(),
                _ => None,
            }
        })
        .unwrap_or_default()
}

/// The start value, with the item name for enumerations.
fn start(md: &ModelDescription, v: &ScalarVariable) -> String {
    let Some(start) = v.start() else {
        return String::new();
    };
    if let (StartValue::Enumeration(value), VariableType::Enumeration(e)) = (&start, &v.ty) {
        if let Some(item) = md
            .enumeration_type(&e.declared_type)
            .and_then(|t| t.item_by_value(*value))
        {
            return format!("{value} ({})", item.name);
        }
    }
    start.to_string()
}

/// Aligned columns: name, value reference, type, causality, variability, initial, start,
/// unit, description.
fn variable_table(md: &ModelDescription) -> String {
    let header = [
        "name",
        "vr",
        "type",
        "causality",
        "variability",
        "initial",
        "start",
        "unit",
        "description",
    ];
    let rows: Vec<[String; 9]> = md
        .model_variables
        .iter()
        .map(|v| {
            [
                v.name.clone(),
                v.value_reference.to_string(),
                v.kind().to_string(),
                v.causality.to_string(),
                v.variability.to_string(),
                v.effective_initial()
                    .map_or(String::new(), |i| i.to_string()),
                start(md, v),
                unit(md, v),
                v.description.clone().unwrap_or_default(),
            ]
        })
        .collect();
    let mut widths = header.map(str::len);
    for row in &rows {
        for (w, cell) in widths.iter_mut().zip(row) {
            *w = (*w).max(cell.chars().count());
        }
    }
    let mut out = String::new();
    let mut line = |cells: &[&str]| {
        let mut text = String::from("  ");
        for (i, (cell, w)) in cells.iter().zip(widths).enumerate() {
            if i + 1 == cells.len() {
                text.push_str(cell);
            } else {
                let _ = write!(text, "{cell:<w$}  ");
            }
        }
        out.push_str(text.trim_end());
        out.push('\n');
    };
    line(&header);
    for row in &rows {
        line(&row.each_ref().map(String::as_str));
    }
    out
}
