//! `--isolate` of `cosim run` and `cosim sweep`: what their workers build and how the master
//! starts them (the protocol and the processes are [`slave_host::isolate`]'s, the options
//! [`super::isolate::IsolateArgs`]).
//!
//! - `cosim run SYSTEM --isolate`: each component's instance lives in a worker of its own,
//!   `cosim __fmu-worker run ARGS --component INDEX`, which reads and plans the system again
//!   from the same arguments (the model descriptions of the other components read without
//!   loading their libraries) and serves a [`ComponentSlave`] of that component alone; the
//!   master reads the model descriptions the same way and loads no FMU library at all.
//! - `cosim sweep --isolate`: each set's plant lives in a worker, the plant worker of
//!   `cosim ilc` (`cosim __fmu-worker ilc --fmu F --friction M --step H --param ...` with
//!   the set's plant parameters), which sets the instance up as
//!   [`cosim::master::arm_slave`] does here.

use super::isolate::{worker_args, IsolateArgs, WORKER_COMMAND};
use super::run::RunArgs;
use anyhow::Context;
use clap::Args;
use cosim::master::{ArmIlcConfig, EndingSlave};
use cosim::system::{ComponentSlave, RunOptions, SystemSetup, SystemSlave};
use fmi_import::{inspect, Fmu, OpenOptions};
use model_description::ModelDescription;
use slave_host::isolate::IsolatedSlave;
use ssp::Ssp;
use std::collections::HashMap;
use std::ffi::OsString;
use std::path::{Path, PathBuf};

/// `cosim __fmu-worker run ARGS --component INDEX`.
#[derive(Debug, Args)]
pub struct RunWorkerArgs {
    #[command(flatten)]
    run: RunArgs,
    /// The component this worker hosts (0-based, in the order of the system's elements).
    #[arg(long = "component", value_name = "INDEX")]
    component: usize,
}

/// The model description of every component of `ssp`, each FMU read once, without loading
/// any library; `own` is the FMU of one component, opened already, whose description is
/// taken from it.
fn descriptions(ssp: &Ssp, own: Option<&Fmu>) -> anyhow::Result<Vec<ModelDescription>> {
    let mut read: HashMap<&Path, ModelDescription> = HashMap::new();
    if let Some(fmu) = own {
        read.insert(fmu.path(), fmu.model_description().clone());
    }
    let mut all = Vec::new();
    for component in &ssp.structure.system.components {
        let path = component.path.as_path();
        if !read.contains_key(path) {
            let inspection = inspect(path, &OpenOptions::default())
                .with_context(|| format!("component '{}' ({})", component.name, path.display()))?;
            read.insert(path, inspection.description);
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

/// Starts a worker per component of `ssp` (this process's `cosim run` arguments and
/// `--component INDEX`) and returns the plan and the system on them.
pub(super) fn spawn_system(
    isolation: &IsolateArgs,
    ssp: &Ssp,
    options: &RunOptions,
) -> anyhow::Result<(SystemSetup, SystemSlave)> {
    let setup = plan(ssp, &descriptions(ssp, None)?, options)?;
    let isolation = isolation.isolation()?;
    let mut components: Vec<Box<dyn EndingSlave>> = Vec::new();
    for (c, component) in setup.plan.components.iter().enumerate() {
        let mut args = worker_args();
        args.extend(["--component".into(), c.to_string().into()]);
        let (slave, name): (IsolatedSlave, String) =
            IsolatedSlave::spawn(&isolation, &args, &component.path).with_context(|| {
                format!(
                    "cannot set up component '{}' ({})",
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
    let slave = SystemSlave::with_components(setup.plan.clone(), components, setup.spec.start)?;
    Ok((setup, slave))
}

/// The worker's slave of `cosim run ... --component INDEX`: the system planned as the
/// master planned it, and that component instantiated, its parameters applied and
/// initialized as in process; with the component's name for the greeting.
pub(super) fn component_worker(args: &RunWorkerArgs) -> anyhow::Result<(ComponentSlave, String)> {
    let options = args.run.options()?;
    let ssp = ssp::read(&args.run.system)?;
    let components = &ssp.structure.system.components;
    let c = args.component;
    let component = components.get(c).ok_or_else(|| {
        anyhow::anyhow!(
            "--component {c}: the system has {} components",
            components.len()
        )
    })?;
    let failed = || {
        format!(
            "component '{}' ({})",
            component.name,
            component.path.display()
        )
    };
    let fmu = Fmu::open(&component.path).with_context(failed)?;
    let setup = plan(&ssp, &descriptions(&ssp, Some(&fmu))?, &options)?;
    let slave = ComponentSlave::new(&setup.plan, c, &fmu, setup.spec.start, setup.spec.stop)
        .with_context(failed)?;
    Ok((slave, component.name.clone()))
}

/// The [`cosim::sweep::PlantHost`] of `cosim sweep --isolate`: each set's plant in a worker started with
/// `isolation`, set up from `fmu` as [`cosim::master::arm_slave`] sets it up in process (the paper's
/// trajectory, the set's friction model, step, restart and plant parameters).
pub(super) fn sweep_plants(
    isolation: &IsolateArgs,
    fmu: PathBuf,
) -> anyhow::Result<impl Fn(&str, &ArmIlcConfig) -> anyhow::Result<Box<dyn EndingSlave>> + Sync> {
    let isolation = isolation.isolation()?;
    Ok(move |_name: &str, config: &ArmIlcConfig| {
        let mut args: Vec<OsString> = [WORKER_COMMAND, "ilc", "--fmu"]
            .into_iter()
            .map(OsString::from)
            .collect();
        args.push(fmu.clone().into());
        for (option, value) in [
            ("--friction", config.friction.name()),
            ("--step", format!("{:?}", config.step)),
            ("--restart", config.restart.name().to_owned()),
        ] {
            args.extend([option.into(), value.into()]);
        }
        for parameter in &config.parameters {
            args.extend(["--param".into(), parameter.into()]);
        }
        let (slave, _records): (IsolatedSlave, Vec<(String, String)>) =
            IsolatedSlave::spawn(&isolation, &args, &fmu)?;
        Ok(Box::new(slave) as Box<dyn EndingSlave>)
    })
}
