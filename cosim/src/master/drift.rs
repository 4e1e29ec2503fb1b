//! [`ParameterDrift`]: plant parameters that change from trial to trial, as a joint's
//! friction does when it warms up, so that a learning law's tracking of a slowly changing
//! plant can be shown.
//!
//! A drift is relative to the parameter's value p₁ in trial 1 (its start value or `--param`):
//!
//! - `ramp:RATE`: p_i = p₁ (1 + RATE (i − 1)), e.g. `ramp:1%` (or `ramp:0.01`) adds 1 % of
//!   p₁ per trial;
//! - `walk:SIGMA`: p_i = p₁ (1 + SIGMA Σ_{m=2..i} z_m), a Gaussian random walk whose steps
//!   have a standard deviation of SIGMA · p₁ (`walk:0.5%`).
//!
//! z_m of drift d (0-based, in the order given) is the standard normal number of index
//! m · D + d (D drifts) drawn from a [`SplitMix64`] of the seed as the measurement noise draws
//! its numbers (Box–Muller, [`super::noise`]): a trial's values depend only on the seed, the
//! drifts and the trial number, so a resumed run drifts as an uninterrupted one.
//!
//! Under FMI 2.0 a parameter can be set only before initialization (variability `fixed`)
//! or, `tunable`, also at communication points; TwoLinkArm's are `fixed`. So the new values
//! take effect through
//! [`Slave::set_restart_parameters`](super::Slave::set_restart_parameters): the instance is
//! reset (`fmi2Reset`), set up with its parameters and the drifted values, and initialized
//! at the start of each trial, which is correct for either variability.

use super::error::MasterError;
use super::noise::standard_normal;
use fmi_import::Fmu;
use model_description::{Causality, VariableType};
use param_sweep::SplitMix64;
use std::fmt;
use std::str::FromStr;

/// How one parameter drifts (relative to its value in trial 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DriftKind {
    /// p_i = p₁ (1 + rate (i − 1)).
    Ramp {
        /// Change per trial, a fraction of p₁.
        rate: f64,
    },
    /// p_i = p₁ (1 + sigma Σ z_m), z_m standard normal.
    Walk {
        /// Standard deviation of a step, a fraction of p₁.
        sigma: f64,
    },
}

/// A drifting parameter as `--drift NAME=ramp:RATE` or `NAME=walk:SIGMA` names it.
#[derive(Debug, Clone, PartialEq)]
pub struct DriftSpec {
    /// The FMU variable.
    pub name: String,
    /// How it drifts.
    pub kind: DriftKind,
}

impl fmt::Display for DriftKind {
    /// `ramp:RATE` or `walk:SIGMA` with the fraction in its shortest exact form.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Ramp { rate } => write!(f, "ramp:{rate:?}"),
            Self::Walk { sigma } => write!(f, "walk:{sigma:?}"),
        }
    }
}

impl FromStr for DriftSpec {
    type Err = String;

    /// Parses `NAME=ramp:RATE` or `NAME=walk:SIGMA`; RATE and SIGMA are fractions of the
    /// parameter's value in trial 1, or percentages with `%` (`ramp:1%` = `ramp:0.01`).
    /// RATE is finite (negative for a decrease), SIGMA finite and ≥ 0.
    fn from_str(text: &str) -> Result<Self, String> {
        let usage = "expected NAME=ramp:RATE or NAME=walk:SIGMA (RATE, SIGMA a fraction of \
                     the value in trial 1, or a percentage: ramp:1%)";
        let (name, law) = text
            .split_once('=')
            .ok_or_else(|| format!("drift `{text}`: {usage}"))?;
        let (kind, amount) = law
            .split_once(':')
            .ok_or_else(|| format!("drift `{text}`: {usage}"))?;
        let (number, scale) = match amount.strip_suffix('%') {
            Some(n) => (n, 0.01),
            None => (amount, 1.0),
        };
        let value = number
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .map(|v| v * scale)
            .ok_or_else(|| format!("drift `{text}`: `{amount}` is not a finite number"))?;
        let kind = match kind.trim() {
            "ramp" => DriftKind::Ramp { rate: value },
            "walk" if value >= 0.0 => DriftKind::Walk { sigma: value },
            "walk" => return Err(format!("drift `{text}`: a walk's SIGMA must be >= 0")),
            other => return Err(format!("drift `{text}`: unknown drift `{other}`; {usage}")),
        };
        let name = name.trim();
        if name.is_empty() {
            return Err(format!("drift `{text}`: no parameter name; {usage}"));
        }
        Ok(Self {
            name: name.to_owned(),
            kind,
        })
    }
}

/// The drifts of an experiment, with each parameter's value in trial 1.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterDrift {
    drifts: Vec<(DriftSpec, f64)>,
    rng: SplitMix64,
}

impl ParameterDrift {
    /// `specs` from `seed`, each parameter starting from its value in trial 1, which `read`
    /// returns (e.g. from the initialized plant instance). Each must be a Real parameter of
    /// `fmu` (causality parameter), named once; they are checked before any is read.
    pub fn new(
        fmu: &Fmu,
        specs: &[DriftSpec],
        seed: u64,
        mut read: impl FnMut(&str) -> Result<f64, fmi_import::ImportError>,
    ) -> Result<Self, MasterError> {
        for (i, spec) in specs.iter().enumerate() {
            let variable = fmu.variable(&spec.name)?;
            let problem = if !matches!(variable.ty, VariableType::Real(_)) {
                "is not a Real variable"
            } else if variable.causality != Causality::Parameter {
                "is not a parameter (causality parameter)"
            } else if specs[..i].iter().any(|s| s.name == spec.name) {
                "drifts twice"
            } else {
                continue;
            };
            return Err(MasterError::Model {
                reason: format!("--drift {}: the FMU's variable {problem}", spec.name),
            });
        }
        let mut drifts = Vec::with_capacity(specs.len());
        for spec in specs {
            drifts.push((spec.clone(), read(&spec.name)?));
        }
        Ok(Self {
            drifts,
            rng: SplitMix64::new(seed),
        })
    }

    /// The drifting parameters' names.
    pub fn names(&self) -> Vec<String> {
        self.drifts.iter().map(|(s, _)| s.name.clone()).collect()
    }

    /// Each parameter's value in `trial` (1-based), in the order of the specs.
    pub fn values(&self, trial: u64) -> Vec<f64> {
        let count = self.drifts.len() as u64;
        self.drifts
            .iter()
            .enumerate()
            .map(|(d, (spec, base))| {
                let change = match spec.kind {
                    DriftKind::Ramp { rate } => rate * trial.saturating_sub(1) as f64,
                    DriftKind::Walk { sigma } => {
                        let steps =
                            (2..=trial).map(|m| standard_normal(&self.rng, m * count + d as u64));
                        sigma * steps.sum::<f64>()
                    }
                };
                base * (1.0 + change)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_parse_fractions_and_percentages_and_refuse_the_rest() {
        let spec: DriftSpec = "joint1.fc=ramp:1%".parse().unwrap();
        assert_eq!(spec.name, "joint1.fc");
        assert_eq!(spec.kind, DriftKind::Ramp { rate: 0.01 });
        assert_eq!(spec.kind.to_string(), "ramp:0.01");
        let walk: DriftSpec = "joint2.alpha0=walk:0.002".parse().unwrap();
        assert_eq!(walk.kind, DriftKind::Walk { sigma: 0.002 });
        let down: DriftSpec = "m1=ramp:-0.5%".parse().unwrap();
        assert_eq!(down.kind, DriftKind::Ramp { rate: -0.005 });
        for (bad, want) in [
            ("joint1.fc", "expected NAME=ramp:RATE"),
            ("joint1.fc=ramp", "expected NAME=ramp:RATE"),
            ("joint1.fc=ramp:x", "`x` is not a finite number"),
            ("joint1.fc=ramp:inf", "not a finite number"),
            ("joint1.fc=walk:-1%", "SIGMA must be >= 0"),
            ("joint1.fc=sine:1", "unknown drift `sine`"),
            ("=ramp:1", "no parameter name"),
        ] {
            let err = bad.parse::<DriftSpec>().unwrap_err();
            assert!(err.contains(want), "{bad}: {err}");
        }
    }

    fn drift(specs: &[&str], base: &[f64], seed: u64) -> ParameterDrift {
        ParameterDrift {
            drifts: specs
                .iter()
                .map(|s| s.parse().unwrap())
                .zip(base.iter().copied())
                .collect(),
            rng: SplitMix64::new(seed),
        }
    }

    #[test]
    fn a_ramp_adds_its_rate_per_trial_and_a_walk_has_the_deviation_of_its_steps() {
        let d = drift(&["a=ramp:1%", "b=walk:0.01"], &[2.0, 3.0], 5);
        assert_eq!(
            d.values(1),
            vec![2.0, 3.0],
            "trial 1 runs with the base values"
        );
        assert_eq!(d.values(101)[0], 2.0 * (1.0 + 0.01 * 100.0));
        // The walk's increments from trial to trial are independent steps of sd 0.01 · p₁.
        let trials = 4000;
        let walk: Vec<f64> = (1..=trials).map(|i| d.values(i)[1] / 3.0 - 1.0).collect();
        let steps: Vec<f64> = walk.windows(2).map(|w| (w[1] - w[0]) / 0.01).collect();
        let n = steps.len() as f64;
        let mean = steps.iter().sum::<f64>() / n;
        let sd = (steps.iter().map(|s| s * s).sum::<f64>() / n).sqrt();
        // Standard errors of 3999 standard normal draws: 1/√n for the mean, 1/√(2n) for sd.
        assert!(mean.abs() < 4.0 / n.sqrt(), "mean {mean}");
        assert!((sd - 1.0).abs() < 4.0 / (2.0 * n).sqrt(), "sd {sd}");
        let lag1 = steps.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / n;
        assert!(lag1.abs() < 4.0 / n.sqrt(), "steps correlated: {lag1}");
        // Reproducible by seed, another seed another walk.
        let again = |seed| drift(&["a=ramp:1%", "b=walk:0.01"], &[2.0, 3.0], seed).values(7);
        assert_eq!(again(5), d.values(7));
        assert_ne!(again(6), d.values(7));
    }
}
