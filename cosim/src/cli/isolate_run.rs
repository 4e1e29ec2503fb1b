//! `--isolate` of `cosim run` and `cosim sweep`: what their workers build and how the master
//! starts them (the protocol and the processes are [`slave_host::isolate`]'s, the options
//! [`super::isolate::IsolateArgs`]).
//!
//! - `cosim run SYSTEM --isolate`: each component's instance lives in a worker of its own,
//!   `cosim __fmu-worker run ARGS --component INDEX [--input-fd FD]`, which reads and plans
//!   the system again from the same arguments (the model descriptions of the other
//!   components read without loading their libraries, their findings not logged again) and
//!   the `--input` table the master read and passed (`passed_input`), and serves a
//!   [`ComponentSlave`] of that component alone; the master reads the model descriptions the
//!   same way, logging their findings once, and loads no FMU library at all.
//! - `cosim sweep --isolate`: each set's plant lives in a worker,
//!   `cosim __fmu-worker sweep ARGS --set INDEX`, which plans the sweep again from the same
//!   arguments and sets the set's instance up as [`set_plant`] does in process.

use super::isolate::{worker_args, IsolateArgs, WORKER_COMMAND};
use super::passed_input::{receive, InputFdArg, PassedInput};
use super::run::RunArgs;
use super::sweep::SweepSetArgs;
use anyhow::Context;
use clap::Args;
use cosim::master::{ArmIlcConfig, EndingSlave, FmuSlave, Laws, Linearise};
use cosim::sweep::{set_name, set_plant, SetHost};
use cosim::system::{ComponentSlave, RunOptions, SystemSetup, SystemSlave};
use fmi_import::{inspect, Fmu, Inspection, OpenOptions};
use model_description::ModelDescription;
use slave_host::isolate::{IsolatedSlave, Isolation};
use ssp::Ssp;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// `cosim __fmu-worker run ARGS --component INDEX`.
#[derive(Debug, Args)]
pub struct RunWorkerArgs {
    #[command(flatten)]
    run: RunArgs,
    /// The component this worker hosts (0-based, in the order of the system's elements).
    #[arg(long = "component", value_name = "INDEX")]
    component: usize,
    #[command(flatten)]
    input: InputFdArg,
}

/// The model description of every component of `ssp`, each FMU read once with `options`,
/// without loading any library (but refused, naming the component, when its library could
/// not be loaded); `own` is the FMU of one component, opened already, whose description is
/// taken from it.
fn descriptions(
    ssp: &Ssp,
    own: Option<&Fmu>,
    options: &OpenOptions,
) -> anyhow::Result<Vec<ModelDescription>> {
    let mut read: HashMap<&Path, ModelDescription> = HashMap::new();
    if let Some(fmu) = own {
        read.insert(fmu.path(), fmu.model_description().clone());
    }
    let mut all = Vec::new();
    for component in &ssp.structure.system.components {
        let path = component.path.as_path();
        if !read.contains_key(path) {
            // Its library checked as Fmu::open checks it before loading: a component that
            // cannot run is refused before any worker starts.
            let described = inspect(path, options)
                .and_then(Inspection::into_described)
                .with_context(|| format!("component '{}' ({})", component.name, path.display()))?;
            read.insert(path, described.into_model_description());
        }
        all.push(read[path].clone());
    }
    Ok(all)
}

/// Plans the system of `ssp` with the model descriptions `descriptions`.
fn plan(
    ssp: &Ssp,
    descriptions: &[ModelDescription],
    options: &RunOptions,
) -> anyhow::Result<SystemSetup> {
    let descriptions: Vec<&ModelDescription> = descriptions.iter().collect();
    Ok(SystemSetup::new(ssp, &descriptions, options)?)
}

/// Starts a worker per component of `ssp` (this process's `cosim run` arguments,
/// `--component INDEX` and, with an `--input` whose text the master read, `--input-fd FD`)
/// and returns the plan and the system on them.
pub(super) fn spawn_system(
    isolation: &IsolateArgs,
    ssp: &Ssp,
    options: &RunOptions,
    input: Option<&str>,
) -> anyhow::Result<(SystemSetup, SystemSlave)> {
    let setup = plan(
        ssp,
        &descriptions(ssp, None, &OpenOptions::default())?,
        options,
    )?;
    let isolation = isolation.isolation()?;
    // Open until every worker has greeted, that is, has read it.
    let passed = input
        .map(|text| PassedInput::new(text.as_bytes()))
        .transpose()?;
    let mut components: Vec<Box<dyn EndingSlave>> = Vec::new();
    for (c, component) in setup.plan.components.iter().enumerate() {
        let mut args = worker_args();
        args.extend(["--component".into(), c.to_string().into()]);
        args.extend(passed.iter().flat_map(PassedInput::args));
        let (slave, name): (IsolatedSlave, String) =
            IsolatedSlave::spawn(&isolation, &args, &component.path).with_context(|| {
                format!(
                    "component '{}' ({})",
                    component.name,
                    component.path.display()
                )
            })?;
        anyhow::ensure!(
            name == component.name,
            "the worker of component {c} hosts '{name}', not '{}'",
            component.name
        );
        components.push(Box::new(slave));
    }
    drop(passed);
    let slave = SystemSlave::with_components(setup.plan.clone(), components, setup.spec.start)?;
    Ok((setup, slave))
}

/// The worker's slave of `cosim run ... --component INDEX`: the system planned as the
/// master planned it (with the input table the master passed), and that component
/// instantiated, its parameters applied and initialized as in process; with the component's
/// name for the greeting. The master logged the model descriptions' findings: they are not
/// logged here again.
pub(super) fn component_worker(args: &RunWorkerArgs) -> anyhow::Result<(ComponentSlave, String)> {
    let options = args
        .run
        .options(receive(args.run.input.as_deref(), &args.input)?);
    let ssp = ssp::read(&args.run.system)?;
    let components = &ssp.structure.system.components;
    let c = args.component;
    let component = components.get(c).ok_or_else(|| {
        anyhow::anyhow!(
            "--component {c}: the system has {} components",
            components.len()
        )
    })?;
    // The master names the component and its FMU around what fails here.
    let quiet = OpenOptions::quiet();
    let fmu = Fmu::open_with(&component.path, &quiet)?;
    let setup = plan(&ssp, &descriptions(&ssp, Some(&fmu), &quiet)?, &options)?;
    let slave = ComponentSlave::new(&setup.plan, c, &fmu, setup.spec.start, setup.spec.stop)?;
    Ok((slave, component.name.clone()))
}

/// The worker's slave of `cosim __fmu-worker sweep ARGS --set INDEX`: the set's plant as
/// [`set_plant`] sets it up in process, the sweep's law looked up in `laws` when the sweep is
/// planned again.
pub(super) fn sweep_plant_worker(args: &SweepSetArgs, laws: &Laws) -> anyhow::Result<FmuSlave> {
    let (fmu, config) = args.set(laws)?;
    Ok(set_plant(&fmu, &set_name(args.index()), &config)?)
}

/// The [`SetHost`] of `cosim sweep --isolate`: each set's plant in a worker of its own
/// (`cosim __fmu-worker sweep ARGS --set INDEX`), and the model of a model-based law in
/// another (`cosim __model-worker sweep ARGS --set INDEX`, [`super::isolate_model`]); both
/// plan the sweep again from its arguments and take the set's experiment from the plan.
pub(super) struct IsolatedSets {
    isolation: Isolation,
    fmu: PathBuf,
}

impl IsolatedSets {
    /// The host of the sets of a sweep of the plant FMU `fmu`, isolated as `isolation` says.
    pub(super) fn new(isolation: &IsolateArgs, fmu: &Path) -> anyhow::Result<Self> {
        Ok(Self {
            isolation: isolation.isolation()?,
            fmu: fmu.to_owned(),
        })
    }
}

impl SetHost for IsolatedSets {
    fn plant(&self, index: u64, _config: &ArmIlcConfig) -> anyhow::Result<Box<dyn EndingSlave>> {
        let args = SweepSetArgs::worker_args(WORKER_COMMAND, index);
        let (slave, ()): (IsolatedSlave, ()) =
            IsolatedSlave::spawn(&self.isolation, &args, &self.fmu)?;
        Ok(Box::new(slave))
    }

    fn model(&self, index: u64, _config: &ArmIlcConfig) -> anyhow::Result<Box<dyn Linearise>> {
        let model = super::isolate_model::spawn_sweep_model(&self.isolation, &self.fmu, index)?;
        Ok(Box::new(model))
    }
}
