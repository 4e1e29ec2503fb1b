//! What a step of the plant starts from and gives back: the plant's whole mutable state, its
//! outputs, the work of a step and why a step failed. Shared by the plant and the integrator.

use super::config::PlantConfig;

/// All mutable state of a plant. Restoring a `PlantState` and stepping again must reproduce
/// the same trajectory bit for bit, so everything the integrator remembers lives here.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantState {
    /// Joint angles \[rad\].
    pub q: [f64; 2],
    /// Joint velocities \[rad/s\].
    pub dq: [f64; 2],
    /// LuGre bristle deflections \[rad\] (0 for other models).
    pub z: [f64; 2],
    /// Which joints were stuck at the end of the last step (stick-slip mode with a static
    /// friction model only; informational: whether a joint at rest sticks is decided anew from
    /// the torque at the start of every step).
    pub stuck: [bool; 2],
    /// The integrator's proposal for its next internal step \[s\]; 0 lets the integrator
    /// choose an initial step.
    pub h_next: f64,
}

impl PlantState {
    /// The state a plant built from `config` starts in.
    pub fn initial(config: &PlantConfig) -> Self {
        Self {
            q: config.q0,
            dq: config.dq0,
            z: [0.0; 2],
            stuck: [false; 2],
            h_next: 0.0,
        }
    }
}

/// Measured outputs of the plant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outputs {
    /// Joint angles \[rad\].
    pub q: [f64; 2],
    /// Joint velocities \[rad/s\].
    pub dq: [f64; 2],
    /// Friction torque at each joint \[N·m\], acting against the motion.
    pub tau_f: [f64; 2],
}

/// Work done by one call of [`Plant::step`](crate::physics::Plant::step).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepStats {
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Accepted internal steps.
    pub steps: u64,
    /// Rejected internal steps.
    pub rejected: u64,
    /// Stick/slip or velocity-reversal events located.
    pub events: u64,
}

/// Why a step could not be taken. The plant state is unchanged when a step fails.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StepError {
    /// The communication interval is not a positive finite number.
    #[error("step size h = {0} must be positive and finite")]
    BadStepSize(f64),
    /// An input torque is NaN or infinite.
    #[error("input torque tau{joint} = {value} is not finite")]
    BadInput {
        /// 1-based joint index.
        joint: usize,
        /// The rejected value.
        value: f64,
    },
    /// The integrator could not meet its tolerance or produced a non-finite state.
    #[error("integrator failed: {0}")]
    Solver(String),
}
