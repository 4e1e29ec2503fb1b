//! Setting up a sweep ([`SweepPlan`]) and running its sets in parallel ([`run_sweep`]).

use super::target::Target;
use crate::master::{
    arm_controller, arm_sensitivity_model, arm_slave, law_params, run_records, set_law_param,
    ArmIlcConfig, EndingSlave, FiniteDifference, FmuSlave, Friction, IlcExperiment, LawSpec, Laws,
    Linearise, MasterError, Restart, SensitivityModel,
};
use anyhow::Context;
use controller::{grid_steps, IlcSettings, PaperTrajectory, Trajectory};
use fmi_import::{Described, Fmu};
use param_sweep::SetOutcome;
use param_sweep::Shard;
use param_sweep::SweepSpec;
use param_sweep::{set_count, set_values, Design, SweptParam};
use param_sweep::{ParamSpec, SweepError};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::convert::Infallible;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// The experiment every set runs, apart from the swept parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRun {
    /// Friction model of the plant.
    pub friction: Friction,
    /// Learning law: a name registered in the [`Laws`] the sweep runs with (the paper's
    /// gains unless swept).
    pub law: String,
    /// The law's numeric parameters (`--law-param NAME=VALUE`).
    pub law_params: BTreeMap<String, f64>,
    /// Trials per set (≥ 1).
    pub trials: u64,
    /// Communication step h \[s\].
    pub step: f64,
    /// Largest error_l1(final)/error_l1(1) that counts as converged.
    pub converged_ratio: f64,
}

/// Where the FMU code of a set runs: its plant instance and, for a law that learns from a
/// model (norm-optimal ILC), the model instances of its sensitivity. [`InProcess`] makes
/// them in this process; `cosim sweep --isolate` in worker processes, so that a crash or a
/// hang of the FMU fails that set alone and no FMU code runs in the sweep's process.
pub trait SetHost: Sync {
    /// The initialized plant of set `index` ([`set_plant`], instance [`set_name`]) for the
    /// set's experiment `config`.
    fn plant(&self, index: u64, config: &ArmIlcConfig) -> anyhow::Result<Box<dyn EndingSlave>>;

    /// The model the law of set `index` learns from ([`set_model`]) for the set's
    /// experiment `config`.
    fn model(&self, index: u64, config: &ArmIlcConfig) -> anyhow::Result<Box<dyn Linearise>>;
}

/// The instance name of set `index`'s plant: `set<index>`.
pub fn set_name(index: u64) -> String {
    format!("set{index}")
}

/// The plant of a set: `fmu` instantiated as `name` and set up for `config` on the sweep's
/// trajectory (the paper's), as [`arm_slave`] sets up a plant; also what the worker of
/// `cosim sweep --isolate` builds.
pub fn set_plant(fmu: &Fmu, name: &str, config: &ArmIlcConfig) -> Result<FmuSlave, MasterError> {
    arm_slave(fmu, name, &PaperTrajectory::new(), config)
}

/// The model a set's law learns from: `fmu` set up as the set's plant (its swept
/// parameters too) on the sweep's trajectory, differenced by one pair of instances (the
/// sets already run in parallel); also what the model worker of `cosim sweep --isolate`
/// builds.
pub fn set_model(fmu: &Fmu, config: &ArmIlcConfig) -> Result<SensitivityModel, MasterError> {
    let method = FiniteDifference {
        workers: 1,
        ..FiniteDifference::default()
    };
    arm_sensitivity_model(fmu, Arc::new(PaperTrajectory::new()), config, &[], method)
}

/// The [`SetHost`] of instances of an FMU opened in this process.
#[derive(Debug, Clone, Copy)]
pub struct InProcess<'a>(pub &'a Fmu);

impl SetHost for InProcess<'_> {
    fn plant(&self, index: u64, config: &ArmIlcConfig) -> anyhow::Result<Box<dyn EndingSlave>> {
        Ok(Box::new(set_plant(self.0, &set_name(index), config)?))
    }

    fn model(&self, _index: u64, config: &ArmIlcConfig) -> anyhow::Result<Box<dyn Linearise>> {
        Ok(Box::new(set_model(self.0, config)?))
    }
}

/// A checked sweep: the spec with every parameter resolved against the plant's model
/// description and the controller, ready to run any of its sets.
pub struct SweepPlan {
    spec: SweepSpec,
    run: SweepRun,
    targets: Vec<Target>,
    sets: u64,
    trajectory: Arc<dyn Trajectory>,
}

impl SweepPlan {
    /// Resolves `params` for `design` on the plant `plant` describes (paper trajectory,
    /// paper gains and the law of `run`, looked up in `laws`); the plant's library need not
    /// be loaded ([`Fmu::described`], or [`fmi_import::inspect`]). Errors name the parameter or option: an unknown or
    /// non-Real parameter, a form that does not fit the design, a parameter given twice, an
    /// empty design, a step that does not divide the trajectory, or a law that `laws` cannot
    /// build with these settings.
    pub fn new(
        plant: &Described,
        run: &SweepRun,
        params: &[ParamSpec],
        design: Design,
        laws: &Laws,
    ) -> Result<Self, SweepError> {
        let option = |option: String, reason: String| SweepError::Option { option, reason };
        if run.trials == 0 {
            return Err(option(
                "--trials 0".into(),
                "at least 1 trial is needed".into(),
            ));
        }
        if !(run.converged_ratio > 0.0 && run.converged_ratio.is_finite()) {
            return Err(option(
                format!("--converged-ratio {}", run.converged_ratio),
                "must be a positive number".into(),
            ));
        }
        let trajectory: Arc<dyn Trajectory> = Arc::new(PaperTrajectory::new());
        grid_steps(trajectory.duration(), run.step)
            .map_err(|e| option(format!("--step {:?}", run.step), e.to_string()))?;
        let defaults = base_settings(run);
        let mut targets = Vec::with_capacity(params.len());
        let mut swept = Vec::with_capacity(params.len());
        for (i, spec) in params.iter().enumerate() {
            if params[..i].iter().any(|p| p.name == spec.name) {
                return Err(spec.error(format!("`{}` is swept twice", spec.name)));
            }
            let target = Target::resolve(&spec.name, plant, trajectory.n_joints())
                .map_err(|reason| spec.error(reason))?;
            swept.push(SweptParam::resolve(spec, design, || {
                target.default_value(plant, &defaults)
            })?);
            targets.push(target);
        }
        let sets = set_count(&swept, design)?;
        let description = plant.model_description();
        let spec = SweepSpec {
            model: description.model_name.clone(),
            guid: description.guid.clone(),
            friction: run.friction.name(),
            law: run.law.clone(),
            law_params: run.law_params.clone(),
            trajectory: trajectory.id(),
            trials: run.trials,
            step: run.step,
            converged_ratio: run.converged_ratio,
            params: swept,
            design,
        };
        let plan = Self {
            spec,
            run: run.clone(),
            targets,
            sets,
            trajectory,
        };
        // A law that builds for neither the first nor the last set is refused now (an
        // unknown law, a parameter it lacks or does not take); one that fails only for some
        // sets' values fails those sets, as a plant parameter out of range does.
        let builds = |index| build_law(laws, run, &plan.config(&plan.values(index)).settings);
        if let (Err(e), Err(_)) = (builds(0), builds(plan.sets - 1)) {
            return Err(option(format!("--law {}", run.law), e));
        }
        Ok(plan)
    }

    /// The resolved spec.
    pub fn spec(&self) -> &SweepSpec {
        &self.spec
    }

    /// Number of sets of the whole sweep.
    pub fn sets(&self) -> u64 {
        self.sets
    }

    /// The parameter values of set `index`.
    pub fn values(&self, index: u64) -> Vec<f64> {
        set_values(&self.spec.params, self.spec.design, index)
    }

    /// The experiment of set `index`, or an error when the sweep has no such set.
    pub fn set_config(&self, index: u64) -> Result<ArmIlcConfig, String> {
        if index >= self.sets {
            return Err(format!(
                "set {index} does not exist (the sweep has sets 0..{})",
                self.sets
            ));
        }
        Ok(self.config(&self.values(index)))
    }

    /// The experiment of a set with these parameter `values`.
    fn config(&self, values: &[f64]) -> ArmIlcConfig {
        let mut settings = base_settings(&self.run);
        let mut parameters = Vec::new();
        for (target, &value) in self.targets.iter().zip(values) {
            target.apply(value, &mut settings, &mut parameters);
        }
        ArmIlcConfig {
            friction: self.run.friction.clone(),
            parameters,
            settings,
            step: self.run.step,
            restart: Restart::RestoreState,
        }
    }

    /// Runs set `index` on a fresh instance of `fmu` named `set<index>`, with the law built
    /// from `laws`: all trials, or until set-up or a trial fails (recorded in the outcome,
    /// not returned as an error).
    pub fn run_set(&self, fmu: &Fmu, laws: &Laws, index: u64) -> SetOutcome {
        self.run_set_on(fmu.described(), laws, index, &InProcess(fmu))
    }

    /// [`SweepPlan::run_set`] with the plant (and a model-based law's model) from `host`;
    /// `plant` describes the plant FMU, for the run settings the memory records. The plant
    /// is ended (fmi2Terminate) after the last trial; a failure there fails the set, its
    /// trials kept.
    pub fn run_set_on(
        &self,
        plant: &Described,
        laws: &Laws,
        index: u64,
        host: &dyn SetHost,
    ) -> SetOutcome {
        let values = self.values(index);
        // Grown as trials complete: `--trials` is the user's word (10^15 is accepted).
        let mut error_l1 = Vec::new();
        let failure = self
            .try_run_set(plant, laws, index, &values, host, &mut error_l1)
            .err()
            .map(|e| format!("{e:#}").replace(['\n', '\r'], " "));
        SetOutcome {
            index,
            values,
            all_trials: error_l1.len() as u64 == self.spec.trials,
            error_l1,
            failure,
        }
    }

    /// [`SweepPlan::run_set`], pushing each trial's error_l1 as it completes; a trial whose
    /// error_l1 is not finite fails the set.
    fn try_run_set(
        &self,
        plant: &Described,
        laws: &Laws,
        index: u64,
        values: &[f64],
        host: &dyn SetHost,
        error_l1: &mut Vec<f64>,
    ) -> anyhow::Result<()> {
        let config = self.config(values);
        let law = build_law(laws, &self.run, &config.settings).map_err(anyhow::Error::msg)?;
        let needs_model = law.needs_sensitivity();
        let records = run_records(plant, &config)?;
        let controller = arm_controller(self.trajectory.clone(), &config, records, law, None)?;
        let mut experiment = IlcExperiment::new(host.plant(index, &config)?, controller)?;
        if needs_model {
            experiment = experiment.with_model(host.model(index, &config)?);
        }
        // A non-finite error (a diverged plant) ends the set as a failure: the table holds
        // finite numbers only, which is what lets `sweep-merge` refuse an edited `NaN`.
        let stop = AtomicBool::new(false);
        let mut non_finite = None;
        experiment.run(self.spec.trials, &stop, |outcome| {
            let e = outcome.metrics.error_l1;
            if e.is_finite() {
                error_l1.push(e);
            } else {
                non_finite = Some((outcome.trial, e));
                stop.store(true, Ordering::SeqCst);
            }
            Ok::<(), Infallible>(())
        })?;
        if let Some((trial, e)) = non_finite {
            anyhow::bail!("trial {trial}: error_l1 is {e}");
        }
        experiment
            .slave_mut()
            .end()
            .map_err(|e| anyhow::anyhow!(e))
            .context("the trials completed, but ending the plant failed")
    }
}

/// The paper's controller settings, with the law parameters of `run` recorded as
/// `law.NAME` (as `cosim ilc` records them).
fn base_settings(run: &SweepRun) -> IlcSettings {
    let mut settings = IlcSettings::paper();
    for (name, &value) in &run.law_params {
        set_law_param(&mut settings, name, value);
    }
    settings
}

/// The law of `run` built from `laws` for a set's `settings`: its swept controller gains
/// applied, and its law parameters the `law.NAME` entries (`--law-param`s and swept ones).
fn build_law(
    laws: &Laws,
    run: &SweepRun,
    settings: &IlcSettings,
) -> Result<Box<dyn controller::LearningLaw>, String> {
    laws.build(&LawSpec {
        name: &run.law,
        settings,
        step: run.step,
        params: &law_params(settings),
    })
    .map_err(|e| e.to_string())
}

/// The number of worker threads a sweep of `sets` sets asked to run on `jobs` uses: `jobs`,
/// but no more than there are sets (a worker without a set would only cost a thread), and at
/// least 1.
pub fn worker_count(jobs: usize, sets: u64) -> usize {
    let sets = usize::try_from(sets).unwrap_or(usize::MAX);
    jobs.min(sets).max(1)
}

/// Runs the sets of `shard` of `plan` on `jobs` worker threads, capped at the shard's number
/// of sets ([`worker_count`]), each set on its own instance of `fmu`, its law built from
/// `laws`; calls `done` after each set (from the worker that ran it). Returns the outcomes
/// ordered by set index; they do not depend on `jobs`.
pub fn run_sweep(
    fmu: &Fmu,
    plan: &SweepPlan,
    laws: &Laws,
    shard: Shard,
    jobs: usize,
    done: &(dyn Fn(&SetOutcome) + Sync),
) -> Result<Vec<SetOutcome>, SweepError> {
    run_sweep_on(
        fmu.described(),
        plan,
        laws,
        shard,
        jobs,
        &InProcess(fmu),
        done,
    )
}

/// [`run_sweep`] with each set's FMU instances from `host` ([`SweepPlan::run_set_on`]);
/// `plant` describes the plant FMU.
pub fn run_sweep_on(
    plant: &Described,
    plan: &SweepPlan,
    laws: &Laws,
    shard: Shard,
    jobs: usize,
    host: &dyn SetHost,
    done: &(dyn Fn(&SetOutcome) + Sync),
) -> Result<Vec<SetOutcome>, SweepError> {
    if jobs == 0 {
        return Err(SweepError::Option {
            option: "--jobs 0".into(),
            reason: "at least 1 worker is needed".into(),
        });
    }
    let indices: Vec<u64> = shard.indices(plan.sets()).collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(worker_count(jobs, indices.len() as u64))
        .thread_name(|i| format!("sweep-{i}"))
        .build()
        .map_err(|e| SweepError::Option {
            option: format!("--jobs {jobs}"),
            reason: e.to_string(),
        })?;
    Ok(pool.install(|| {
        indices
            .par_iter()
            .with_max_len(1)
            .map(|&i| {
                let outcome = plan.run_set_on(plant, laws, i, host);
                done(&outcome);
                outcome
            })
            .collect()
    }))
}

#[cfg(test)]
mod tests {
    use super::worker_count;

    #[test]
    fn workers_are_capped_at_the_sets_and_at_least_one() {
        assert_eq!(worker_count(100_000, 2), 2);
        assert_eq!(worker_count(3, 10), 3);
        assert_eq!(worker_count(4, 4), 4);
        assert_eq!(worker_count(8, 0), 1);
        assert_eq!(worker_count(usize::MAX, u64::MAX), usize::MAX);
    }
}
