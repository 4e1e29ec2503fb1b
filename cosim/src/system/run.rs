//! [`run`]: read an SSP, open its FMUs, check and plan, simulate, terminate.

use std::collections::HashMap;
use std::path::Path;

use crate::master::{column_kind, simulate, InputTable, SimulationSpec};
use fmi_import::Fmu;
use model_description::ModelDescription;
use result_files::ColumnKind;
use ssp::Ssp;

use super::error::SystemError;
use super::master::{check_numeric_links, SystemSlave};
use ssp::plan::{Algorithm, PlanOptions, SystemPlan};

/// The settings of [`run`]; `None` takes the default.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// Start time (default: the SSD's DefaultExperiment, else 0).
    pub start: Option<f64>,
    /// Stop time (default: the SSD's DefaultExperiment, else start + 1).
    pub stop: Option<f64>,
    /// Communication step (default: the smallest DefaultExperiment stepSize of the FMUs,
    /// else (stop − start)/500).
    pub step: Option<f64>,
    /// The algorithm.
    pub algorithm: Algorithm,
    /// Component steps `(component, h_c)`, overriding the SSD's annotations.
    pub component_steps: Vec<(String, f64)>,
    /// Values of system input connectors, one column each (named like the connector),
    /// applied at every communication point as [`simulate()`] applies a single FMU's.
    pub input: Option<InputTable>,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            start: None,
            stop: None,
            step: None,
            algorithm: Algorithm::Jacobi,
            component_steps: Vec::new(),
            input: None,
        }
    }
}

/// The result of [`run`].
#[derive(Debug, Clone, PartialEq)]
pub struct SystemRun {
    /// Column names: `time`, then `component.variable` for every output of every component
    /// (String outputs excepted).
    pub names: Vec<String>,
    /// How each column is written (the time a Real; an Integer or Enumeration output a whole
    /// number, a Boolean `True`/`False`, as FMPy writes them).
    pub kinds: Vec<ColumnKind>,
    /// One row per communication point, the time first.
    pub rows: Vec<Vec<f64>>,
    /// What was read or accepted but not applied, one message each.
    pub warnings: Vec<String>,
    /// The start time used.
    pub start: f64,
    /// The stop time used.
    pub stop: f64,
    /// The communication step used.
    pub step: f64,
}

/// A system read and planned, before any FMU is instantiated: what [`run`] runs, and what
/// `cosim run --isolate` runs on components in worker processes.
#[derive(Debug, Clone, PartialEq)]
pub struct SystemSetup {
    /// The checked plan.
    pub plan: SystemPlan,
    /// Start, stop and step (a shorter last step if every FMU can vary its step).
    pub spec: SimulationSpec,
    /// What was read or accepted but not applied, one message each.
    pub warnings: Vec<String>,
}

impl SystemSetup {
    /// Plans `ssp` (all checks of [`SystemPlan::new`], and no String connection between
    /// components) with the model descriptions of its
    /// components' FMUs (one per component, in order) and the settings of `options`.
    pub fn new(
        ssp: &Ssp,
        descriptions: &[&ModelDescription],
        options: &RunOptions,
    ) -> Result<Self, SystemError> {
        let structure = &ssp.structure;
        let start = options.start.or(structure.start_time).unwrap_or(0.0);
        let stop = options.stop.or(structure.stop_time).unwrap_or(start + 1.0);
        let step = options
            .step
            .or_else(|| {
                descriptions
                    .iter()
                    .filter_map(|md| md.default_experiment.as_ref()?.step_size)
                    .min_by(f64::total_cmp)
            })
            .unwrap_or((stop - start) / 500.0);
        let spec = SimulationSpec {
            start,
            stop,
            step,
            variable_step: descriptions.iter().all(|md| {
                md.co_simulation()
                    .is_some_and(|cs| cs.can_handle_variable_communication_step_size)
            }),
        };
        spec.validate()?;
        let plan = SystemPlan::new(
            structure,
            descriptions,
            &PlanOptions {
                algorithm: options.algorithm,
                step,
                component_steps: options.component_steps.clone(),
                external_inputs: options
                    .input
                    .as_ref()
                    .map(|t| t.names().to_vec())
                    .unwrap_or_default(),
            },
        )?;
        check_numeric_links(&plan)?;
        let mut warnings = ssp.warnings.clone();
        warnings.extend(plan.warnings.iter().cloned());
        for o in 0..plan.outputs.len() {
            if column_kind(plan.outputs[o].value_type).is_none() {
                warnings.push(format!(
                    "output {} is a String and is not recorded",
                    plan.output_name(o)
                ));
            }
        }
        Ok(Self {
            plan,
            spec,
            warnings,
        })
    }
}

/// Opens the FMU of every component of `ssp` (each file once), in component order.
pub fn open_fmus(ssp: &Ssp) -> Result<Vec<Fmu>, SystemError> {
    let mut opened: HashMap<&Path, Fmu> = HashMap::new();
    let mut fmus = Vec::new();
    for component in &ssp.structure.system.components {
        let fmu = match opened.get(component.path.as_path()) {
            Some(fmu) => fmu.clone(),
            None => {
                let fmu = Fmu::open(&component.path).map_err(|source| SystemError::Import {
                    component: component.name.clone(),
                    path: component.path.clone(),
                    source: Box::new(source),
                })?;
                opened.insert(&component.path, fmu.clone());
                fmu
            }
        };
        fmus.push(fmu);
    }
    Ok(fmus)
}

/// Runs the system at `path` (an `.ssp` or `.ssd`): all checks of [`SystemPlan::new`] happen
/// before any FMU is instantiated; the communication grid is that of
/// [`crate::master::simulate()`] (t_n = start + n·h, a shorter last step if every FMU can
/// vary its step, outputs recorded at start and after every step).
pub fn run(path: impl AsRef<Path>, options: &RunOptions) -> Result<SystemRun, SystemError> {
    let ssp = ssp::read(path)?;
    let fmus = open_fmus(&ssp)?;
    let descriptions: Vec<_> = fmus.iter().map(Fmu::model_description).collect();
    let SystemSetup {
        plan,
        spec,
        warnings,
    } = SystemSetup::new(&ssp, &descriptions, options)?;
    let mut slave = SystemSlave::new(plan, &fmus, spec.start, spec.stop)?;
    let rows = simulate(&mut slave, options.input.as_ref(), &spec)?;
    slave.terminate()?;
    let names = std::iter::once("time".to_owned())
        .chain(slave.output_names())
        .collect();
    let kinds = std::iter::once(ColumnKind::Real)
        .chain(slave.output_kinds())
        .collect();
    Ok(SystemRun {
        names,
        kinds,
        rows,
        warnings,
        start: spec.start,
        stop: spec.stop,
        step: spec.step,
    })
}
