//! The registry of learning laws that `cosim ilc --law NAME` and `cosim sweep --law NAME`
//! select from: the extension point for user-written laws.
//!
//! A [`Laws`] maps law names to factories. Each factory builds a `Box<dyn LearningLaw>` from
//! a [`LawSpec`]: the run's controller settings (L, Λ, Kp, Kv, Q-filter cutoff), the
//! communication step and the numeric `--law-param NAME=VALUE` values. [`Laws::builtin`]
//! holds the four [`LawKind`]s and norm-optimal ILC; a user's own binary registers more and runs the whole CLI
//! with them through [`crate::cli::main`]:
//!
//! ```no_run
//! use controller::{LearningLaw, Result, TrialMemory, TrialRecord, Trajectory};
//! use cosim::master::Laws;
//!
//! struct Frozen; // learns nothing: v stays 0
//! impl LearningLaw for Frozen {
//!     fn name(&self) -> &str { "frozen" }
//!     fn update(&self, m: &mut TrialMemory, r: &TrialRecord, _: &dyn Trajectory) -> Result<()> {
//!         m.check_record(r)
//!     }
//! }
//!
//! fn main() -> std::process::ExitCode {
//!     cosim::cli::main(&Laws::builtin().register("frozen", |spec| {
//!         spec.accept_only(&[])?;
//!         Ok(Box::new(Frozen))
//!     }))
//! }
//! ```
//!
//! The memory records the law's name and, as `law.NAME` settings, its parameters, so a
//! resume (`--memory`) with another law or other parameters is refused by name.

use controller::{
    ControllerError, IlcSettings, LawKind, LearningLaw, NormOptimalLaw, NormOptimalSchedule,
    QFilter, LAW_SETTING_PREFIX, NORM_OPTIMAL,
};
use std::collections::BTreeMap;
use std::fmt;

/// Why a learning law could not be built.
#[derive(Debug, thiserror::Error)]
pub enum LawError {
    /// No law of that name is registered.
    #[error("unknown learning law `{name}` (known: {known})")]
    Unknown {
        /// The name asked for.
        name: String,
        /// The registered names, comma-separated.
        known: String,
    },
    /// A `--law-param` the law does not take.
    #[error("learning law `{law}` has no parameter `{param}` (it takes: {takes})")]
    UnknownParameter {
        /// The law.
        law: String,
        /// The parameter given.
        param: String,
        /// The parameters the law takes, comma-separated, or `none`.
        takes: String,
    },
    /// A factory rejected the run's settings or built a law of another name.
    #[error("learning law `{law}`: {reason}")]
    Invalid {
        /// The law.
        law: String,
        /// What is wrong.
        reason: String,
    },
    /// The controller crate rejected a gain or the Q-filter.
    #[error(transparent)]
    Controller(#[from] ControllerError),
}

/// What a law factory builds from.
#[derive(Debug, Clone, Copy)]
pub struct LawSpec<'a> {
    /// The law's registered name.
    pub name: &'a str,
    /// The run's controller settings (`settings.law` is meaningless for a user law).
    pub settings: &'a IlcSettings,
    /// Communication step h \[s\].
    pub step: f64,
    /// The `--law-param NAME=VALUE` values.
    pub params: &'a BTreeMap<String, f64>,
}

impl LawSpec<'_> {
    /// Errors, naming it, on a parameter that is not in `takes`.
    pub fn accept_only(&self, takes: &[&str]) -> Result<(), LawError> {
        match self.params.keys().find(|p| !takes.contains(&p.as_str())) {
            None => Ok(()),
            Some(param) => Err(LawError::UnknownParameter {
                law: self.name.into(),
                param: param.clone(),
                takes: if takes.is_empty() {
                    "none".into()
                } else {
                    takes.join(", ")
                },
            }),
        }
    }

    /// The value of the parameter `param`; errors if it was not given.
    pub fn param(&self, param: &str) -> Result<f64, LawError> {
        self.params
            .get(param)
            .copied()
            .ok_or_else(|| self.invalid(format!("needs --law-param {param}=VALUE")))
    }

    /// An [`LawError::Invalid`] for this law.
    pub fn invalid(&self, reason: impl Into<String>) -> LawError {
        LawError::Invalid {
            law: self.name.into(),
            reason: reason.into(),
        }
    }
}

/// The prefix under which a law's parameters are recorded in [`IlcSettings::extra`], and so
/// in the trial memory: `law.NAME`. `cosim sweep` also takes it for a swept law parameter.
pub const LAW_PARAM_PREFIX: &str = LAW_SETTING_PREFIX;

/// Records the law parameter `name` = `value` in `settings` (as `law.NAME`, in shortest
/// round-trip form).
pub fn set_law_param(settings: &mut IlcSettings, name: &str, value: f64) {
    settings
        .extra
        .insert(format!("{LAW_PARAM_PREFIX}{name}"), value.to_string());
}

/// The law parameters recorded in `settings` by [`set_law_param`].
pub fn law_params(settings: &IlcSettings) -> BTreeMap<String, f64> {
    settings
        .extra
        .iter()
        .filter_map(|(key, value)| {
            let name = key.strip_prefix(LAW_PARAM_PREFIX)?;
            Some((name.to_owned(), value.parse().ok()?))
        })
        .collect()
}

/// A law factory: builds the law from the run's [`LawSpec`].
pub type LawFactory = dyn Fn(&LawSpec<'_>) -> Result<Box<dyn LearningLaw>, LawError> + Send + Sync;

/// Learning laws by name, in registration order.
pub struct Laws {
    factories: Vec<(String, Box<LawFactory>)>,
}

impl Laws {
    /// No laws.
    pub fn empty() -> Self {
        Self {
            factories: Vec::new(),
        }
    }

    /// The built-in laws `pd`, `p`, `d` and `current-iteration` ([`LawKind`]), with the
    /// settings' L, Λ and Q-filter (they take no parameters), and `norm-optimal`.
    pub fn builtin() -> Self {
        LawKind::ALL
            .into_iter()
            .fold(Self::empty(), |laws, kind| {
                laws.register(kind.name(), move |spec| {
                    spec.accept_only(&[])?;
                    let settings = IlcSettings {
                        law: kind,
                        ..spec.settings.clone()
                    };
                    Ok(Box::new(settings.arimoto_law(spec.step)?))
                })
            })
            .with_norm_optimal()
    }

    /// [`Laws::builtin`] plus `norm-optimal` ([`NormOptimalLaw`]), which takes the
    /// parameters `r`, `r_late`, `lower_at`, `rebuild`, `rebuild2`, `decay` and
    /// `noise_decay` of its
    /// [`NormOptimalSchedule`] (defaults: [`NormOptimalSchedule::default`]) and the
    /// settings' Q-filter. The master computes its sensitivity from a model FMU
    /// ([`super::sensitivity`]).
    fn with_norm_optimal(self) -> Self {
        self.register(NORM_OPTIMAL, |spec| {
            spec.accept_only(&[
                "r",
                "r_late",
                "lower_at",
                "rebuild",
                "rebuild2",
                "decay",
                "noise_decay",
            ])?;
            let defaults = NormOptimalSchedule::default();
            let value =
                |name: &str, default: f64| spec.params.get(name).copied().unwrap_or(default);
            let trial = |name: &str, default: u64| {
                let v = value(name, default as f64);
                if v >= 0.0 && v.fract() == 0.0 && v < 1e15 {
                    Ok(v as u64)
                } else {
                    Err(spec.invalid(format!(
                        "`{name}` = {v} is not a trial number (0, 1, 2, ...)"
                    )))
                }
            };
            let schedule = NormOptimalSchedule {
                r: value("r", defaults.r),
                r_late: value("r_late", defaults.r_late),
                lower_at: trial("lower_at", defaults.lower_at)?,
                rebuild: trial("rebuild", defaults.rebuild)?,
                rebuild2: trial("rebuild2", defaults.rebuild2)?,
                decay: value("decay", defaults.decay),
                noise_decay: value("noise_decay", defaults.noise_decay),
            };
            let q_filter = spec
                .settings
                .q_filter_hz
                .map(|f| QFilter::new(f, spec.step))
                .transpose()?;
            Ok(Box::new(NormOptimalLaw::new(schedule, q_filter)?))
        })
    }

    /// Adds the law `name` built by `factory`, replacing a law of the same name.
    pub fn register(
        mut self,
        name: impl Into<String>,
        factory: impl Fn(&LawSpec<'_>) -> Result<Box<dyn LearningLaw>, LawError> + Send + Sync + 'static,
    ) -> Self {
        let name = name.into();
        self.factories.retain(|(n, _)| *n != name);
        self.factories.push((name, Box::new(factory)));
        self
    }

    /// The registered names, in registration order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.factories.iter().map(|(n, _)| n.as_str())
    }

    /// Builds the law `spec.name`. Errors if no such law is registered (listing the known
    /// ones), if its factory fails, or if the built law's [`LearningLaw::name`] is not
    /// `spec.name` (the memory records that name, and a resume looks it up again).
    pub fn build(&self, spec: &LawSpec<'_>) -> Result<Box<dyn LearningLaw>, LawError> {
        let Some((_, factory)) = self.factories.iter().find(|(n, _)| n == spec.name) else {
            return Err(LawError::Unknown {
                name: spec.name.into(),
                known: self.names().collect::<Vec<_>>().join(", "),
            });
        };
        let law = factory(spec)?;
        if law.name() != spec.name {
            return Err(spec.invalid(format!("its factory built a law named `{}`", law.name())));
        }
        Ok(law)
    }
}

impl Default for Laws {
    /// [`Laws::builtin`].
    fn default() -> Self {
        Self::builtin()
    }
}

impl fmt::Debug for Laws {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_set().entries(self.names()).finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec<'a>(name: &'a str, params: &'a BTreeMap<String, f64>) -> LawSpec<'a> {
        static SETTINGS: std::sync::OnceLock<IlcSettings> = std::sync::OnceLock::new();
        LawSpec {
            name,
            settings: SETTINGS.get_or_init(IlcSettings::paper),
            step: 1e-3,
            params,
        }
    }

    /// The error of building `spec` (the law itself has no `Debug` for `unwrap_err`).
    fn error(laws: &Laws, spec: &LawSpec<'_>) -> String {
        match laws.build(spec) {
            Ok(law) => panic!("built `{}`", law.name()),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn builtins_build_their_kind_and_unknown_names_list_the_registered() {
        let laws = Laws::builtin();
        let none = BTreeMap::new();
        for kind in LawKind::ALL {
            assert_eq!(
                laws.build(&spec(kind.name(), &none)).unwrap().name(),
                kind.name()
            );
        }
        let err = error(&laws, &spec("pid", &none));
        assert_eq!(
            err,
            "unknown learning law `pid` (known: pd, p, d, current-iteration, norm-optimal)"
        );
        let gamma = BTreeMap::from([("gamma".to_owned(), 0.1)]);
        let err = error(&laws, &spec("pd", &gamma));
        assert_eq!(
            err,
            "learning law `pd` has no parameter `gamma` (it takes: none)"
        );
    }

    #[test]
    fn a_factory_must_build_a_law_of_its_registered_name() {
        let laws = Laws::builtin().register("mine", |spec| {
            let pd = IlcSettings::paper().arimoto_law(spec.step)?;
            Ok(Box::new(pd))
        });
        assert_eq!(
            laws.names().collect::<Vec<_>>(),
            ["pd", "p", "d", "current-iteration", "norm-optimal", "mine"]
        );
        assert_eq!(
            error(&laws, &spec("mine", &BTreeMap::new())),
            "learning law `mine`: its factory built a law named `pd`"
        );
    }
}
