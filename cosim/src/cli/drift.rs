//! `cosim ilc --drift NAME=ramp:RATE|NAME=walk:SIGMA --drift-seed S`: plant parameters that
//! change from trial to trial ([`cosim::master::drift`]), recorded in the memory and in a
//! column of summary.csv each.

use clap::Args;
use controller::IlcSettings;
use cosim::master::{arm_drift, DriftSpec, FmuSlave, ParameterDrift, Restart};
use fmi_import::Fmu;

/// The drift options of `cosim ilc`.
#[derive(Debug, Args)]
pub struct DriftArgs {
    /// A plant parameter that drifts from trial to trial (repeatable), relative to its value
    /// in trial 1: NAME=ramp:RATE adds RATE·p₁ per trial (ramp:1% or ramp:0.01; negative for a
    /// decrease), NAME=walk:SIGMA a seeded Gaussian random walk with steps of SIGMA·p₁ (e.g.
    /// --drift joint1.fc=ramp:1% --drift joint2.fc=ramp:1%). Each trial then restarts by
    /// fmi2Reset, the parameters and initialization (TwoLinkArm's parameters are fixed);
    /// summary.csv gets a column per parameter with its value in the trial.
    #[arg(long = "drift", value_name = "NAME=ramp:RATE|walk:SIGMA",
          value_parser = |s: &str| s.parse::<DriftSpec>())]
    drifts: Vec<DriftSpec>,
    /// Seed of the --drift random walks.
    #[arg(long = "drift-seed", value_name = "S", default_value = "1")]
    seed: u64,
}

impl DriftArgs {
    /// The drifting parameters, in the order given (the columns of summary.csv).
    pub fn names(&self) -> Vec<String> {
        self.drifts.iter().map(|d| d.name.clone()).collect()
    }

    /// Records the drifts and the seed in the memory settings (`drift.NAME`, `drift.seed`),
    /// so a resume with another drift is refused by name.
    pub fn record(&self, settings: &mut IlcSettings) {
        if self.drifts.is_empty() {
            return;
        }
        for d in &self.drifts {
            let key = format!("drift.{}", d.name);
            settings.extra.insert(key, d.kind.to_string());
        }
        settings
            .extra
            .insert("drift.seed".into(), self.seed.to_string());
    }

    /// The restart method: `chosen`, or by default restore, but reset with a drift (a fixed
    /// parameter can only change before initialization); restore with a drift is refused.
    pub fn restart(&self, chosen: Option<Restart>) -> anyhow::Result<Restart> {
        match (chosen, self.drifts.is_empty()) {
            (Some(Restart::RestoreState), false) => anyhow::bail!(
                "--drift needs --restart reset: a fixed parameter changes only before \
                 initialization (fmi2Reset, parameters, initialization), and restoring the \
                 state saved after the first initialization would bring its old value back"
            ),
            (Some(r), _) => Ok(r),
            (None, true) => Ok(Restart::RestoreState),
            (None, false) => Ok(Restart::ResetAndInitialize),
        }
    }

    /// `experiment` with the drifts, if any, each from its value in the plant instance.
    /// The drift of the plant `slave` of `fmu`, starting from its parameters' values, or
    /// `None` without `--drift`.
    pub fn build(&self, slave: &mut FmuSlave, fmu: &Fmu) -> anyhow::Result<Option<ParameterDrift>> {
        if self.drifts.is_empty() {
            return Ok(None);
        }
        Ok(Some(arm_drift(slave, fmu, &self.drifts, self.seed)?))
    }

    /// Whether `--drift` was given.
    pub fn is_empty(&self) -> bool {
        self.drifts.is_empty()
    }
}
