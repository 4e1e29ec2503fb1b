//! What a swept parameter sets: a Real parameter of the plant FMU, a controller setting in
//! the `ilc.` namespace, or a parameter of the learning law in the `law.` namespace
//! ([`Target`]).

use crate::master::arm::arm_signals;
use crate::master::{law_params, set_law_param, LAW_PARAM_PREFIX};
use controller::IlcSettings;
use fmi_import::Described;
use model_description::Causality;

/// The prefix of controller parameters.
const PREFIX: &str = "ilc.";

/// A per-joint controller gain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gain {
    /// Learning gain L.
    LearningGain,
    /// Error weight Λ.
    Lambda,
    /// Proportional feedback gain Kp.
    Kp,
    /// Derivative feedback gain Kv.
    Kv,
}

impl Gain {
    /// All gains, with their names after `ilc.`.
    const ALL: [(Gain, &'static str); 4] = [
        (Self::LearningGain, "learning_gain"),
        (Self::Lambda, "lambda"),
        (Self::Kp, "kp"),
        (Self::Kv, "kv"),
    ];

    /// The gain's values per joint in `settings`.
    fn values(self, settings: &mut IlcSettings) -> &mut Vec<f64> {
        match self {
            Self::LearningGain => &mut settings.learning_gain,
            Self::Lambda => &mut settings.lambda,
            Self::Kp => &mut settings.kp,
            Self::Kv => &mut settings.kv,
        }
    }
}

/// What a swept parameter sets.
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    /// A Real parameter of the plant FMU, by variable name.
    Plant(String),
    /// `ilc.<gain>` (every joint) or `ilc.<gain><j>` (joint j, 1-based).
    Gain {
        /// Which gain.
        gain: Gain,
        /// 0-based joint, or `None` for all joints.
        joint: Option<usize>,
    },
    /// `ilc.q_filter_hz`: the Q-filter's cut-off frequency \[Hz\].
    QFilter,
    /// `law.<name>`: a parameter of the learning law (its `--law-param <name>`), which the
    /// law's factory checks.
    Law(String),
}

/// The names of the controller parameters, for messages.
fn known_controller_names() -> String {
    let mut names: Vec<String> = Gain::ALL
        .iter()
        .flat_map(|(_, g)| [format!("{PREFIX}{g}"), format!("{PREFIX}{g}<joint>")])
        .collect();
    names.push(format!("{PREFIX}q_filter_hz"));
    names.join(", ")
}

impl Target {
    /// The target of parameter `name` for a controller of `joints` joints on the plant
    /// `plant` describes; a plant name must be a Real parameter of the FMU (causality
    /// parameter, or an input the controller does not drive). The error says why the name is
    /// not usable.
    pub fn resolve(name: &str, plant: &Described, joints: usize) -> Result<Self, String> {
        if let Some(param) = name.strip_prefix(LAW_PARAM_PREFIX) {
            if param.is_empty() {
                return Err(format!("`{name}` names no law parameter"));
            }
            return Ok(Self::Law(param.to_owned()));
        }
        let Some(controller) = name.strip_prefix(PREFIX) else {
            let variable = plant.variable(name).map_err(|e| e.to_string())?;
            if variable.as_real().is_none() {
                return Err(format!("`{name}` is not a Real variable"));
            }
            if !matches!(variable.causality, Causality::Parameter | Causality::Input) {
                return Err(format!(
                    "`{name}` is not a parameter (its causality is {:?})",
                    variable.causality
                ));
            }
            if arm_signals(joints).0.iter().any(|u| u == name) {
                return Err(format!(
                    "`{name}` is an input the controller sets at every communication point"
                ));
            }
            return Ok(Self::Plant(name.to_owned()));
        };
        Self::resolve_controller(controller, joints)
    }

    /// The target of the controller parameter `rest` (a name after `ilc.`, as `cosim ilc
    /// --gain` takes it) for a controller of `joints` joints.
    pub fn resolve_controller(rest: &str, joints: usize) -> Result<Self, String> {
        let name = format!("{PREFIX}{rest}");
        if rest == "q_filter_hz" {
            return Ok(Self::QFilter);
        }
        let unknown = || {
            format!(
                "unknown controller parameter `{name}` (known: {})",
                known_controller_names()
            )
        };
        let (gain, digits) = Gain::ALL
            .iter()
            .find_map(|&(gain, g)| rest.strip_prefix(g).map(|d| (gain, d)))
            .ok_or_else(unknown)?;
        if digits.is_empty() {
            return Ok(Self::Gain { gain, joint: None });
        }
        let j: usize = digits.parse().map_err(|_| unknown())?;
        if j == 0 || j > joints {
            return Err(format!(
                "`{name}`: joint {digits} does not exist (joints 1..={joints})"
            ));
        }
        Ok(Self::Gain {
            gain,
            joint: Some(j - 1),
        })
    }

    /// The default value around which a relative range `±P%` is taken: the FMU's start value
    /// or the gain of `settings` (which must be the same for all joints when no joint is
    /// named).
    pub fn default_value(&self, plant: &Described, settings: &IlcSettings) -> Result<f64, String> {
        match self {
            Self::Plant(name) => plant
                .variable(name)
                .ok()
                .and_then(|v| v.as_real()?.start)
                .ok_or_else(|| format!("`{name}` has no start value to take a range around")),
            Self::Gain { gain, joint } => {
                let mut settings = settings.clone();
                let values = gain.values(&mut settings);
                match joint {
                    Some(j) => Ok(values[*j]),
                    None if values.windows(2).all(|w| w[0] == w[1]) => Ok(values[0]),
                    None => Err(format!(
                        "the default differs between joints ({values:?}); give a range for \
                         each joint"
                    )),
                }
            }
            Self::QFilter => Err("there is no Q-filter by default to take a range around".into()),
            Self::Law(param) => law_params(settings).get(param).copied().ok_or_else(|| {
                format!("give --law-param {param}=VALUE to take a range around, or a range")
            }),
        }
    }

    /// Sets `value`: appends `NAME=VALUE` (formatted to round-trip exactly) to the plant
    /// parameters, or changes `settings`.
    pub fn apply(&self, value: f64, settings: &mut IlcSettings, plant: &mut Vec<String>) {
        match self {
            Self::Plant(name) => plant.push(format!("{name}={value:?}")),
            Self::Gain { gain, joint } => {
                let values = gain.values(settings);
                match joint {
                    Some(j) => values[*j] = value,
                    None => values.iter_mut().for_each(|v| *v = value),
                }
            }
            Self::QFilter => settings.q_filter_hz = Some(value),
            Self::Law(param) => set_law_param(settings, param, value),
        }
    }
}
