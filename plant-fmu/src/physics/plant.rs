//! The plant: configuration plus mutable state, advanced over communication intervals.

use super::config::{FrictionModel, ParamError, PlantConfig};
use super::integrator;
use super::lugre::LuGreModel;
use super::modes::{Solved, StaticModel};
use super::state::{Outputs, PlantState, StepError, StepStats};

/// A two-link arm with joint friction.
#[derive(Clone, Debug)]
pub struct Plant {
    config: PlantConfig,
    state: PlantState,
}

impl Plant {
    /// Validates `config` and builds a plant at its initial state.
    pub fn new(config: PlantConfig) -> Result<Self, ParamError> {
        config.validate()?;
        Ok(Self {
            state: PlantState::initial(&config),
            config,
        })
    }

    /// The configuration this plant was built with.
    pub fn config(&self) -> &PlantConfig {
        &self.config
    }

    /// The current state.
    pub fn state(&self) -> &PlantState {
        &self.state
    }

    /// Replaces the current state (e.g. restoring an FMU state).
    pub fn set_state(&mut self, state: PlantState) {
        self.state = state;
    }

    /// Returns to the initial state of the configuration.
    pub fn reset(&mut self) {
        self.state = PlantState::initial(&self.config);
    }

    /// Outputs at the current state when torque `tau` is applied (the friction torque of a
    /// stuck joint is the holding torque, which depends on `tau`; a joint at rest that `tau`
    /// breaks loose shows its breakaway torque).
    pub fn outputs(&self, tau: [f64; 2]) -> Outputs {
        Outputs {
            q: self.state.q,
            dq: self.state.dq,
            tau_f: self.solve(tau).tau_f,
        }
    }

    /// Joint accelerations q̈ \[rad/s²\] at the current state under torque `tau` (exactly 0 for a
    /// joint that friction holds at rest).
    pub fn accelerations(&self, tau: [f64; 2]) -> [f64; 2] {
        self.solve(tau).ddq
    }

    /// Equations of motion at the current state under `tau`, with the stick/slip modes the
    /// integrator would start from.
    fn solve(&self, tau: [f64; 2]) -> Solved {
        let s = &self.state;
        if self.config.friction == FrictionModel::LuGre {
            let model = LuGreModel::new(&self.config, tau);
            let d = model.rhs(&[s.q[0], s.q[1], s.dq[0], s.dq[1], s.z[0], s.z[1]]);
            return Solved {
                ddq: [d[2], d[3]],
                tau_f: model.friction(s.dq, s.z),
            };
        }
        let model = StaticModel::new(&self.config, tau);
        let point = model.point(&[s.q[0], s.q[1], s.dq[0], s.dq[1]]);
        let modes = integrator::modes_at(&model, &self.config, &point);
        model.solve_at(&point, modes)
    }

    /// Advances the state by `h` seconds with torque `tau` held constant. On error the state is
    /// unchanged.
    pub fn step(&mut self, tau: [f64; 2], h: f64) -> Result<StepStats, StepError> {
        if !(h > 0.0 && h.is_finite()) {
            return Err(StepError::BadStepSize(h));
        }
        for (i, &value) in tau.iter().enumerate() {
            if !value.is_finite() {
                return Err(StepError::BadInput {
                    joint: i + 1,
                    value,
                });
            }
        }
        let (next, stats) =
            integrator::advance(&self.config, &self.state, tau, h).map_err(|e| match e {
                StepError::Solver(problem) => {
                    let s = &self.config.solver;
                    StepError::Solver(format!(
                        "{problem} (solver.rtol = {:e}, solver.atol = {:e}, solver.max_step = \
                         {:e} s; inputs tau1 = {:e}, tau2 = {:e} N.m)",
                        s.rtol, s.atol, s.max_step, tau[0], tau[1]
                    ))
                }
                other => other,
            })?;
        self.state = next;
        Ok(stats)
    }
}
