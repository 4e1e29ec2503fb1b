//! Helpers shared by the cross-crate tests: locating the built FMU and the Python venv (from
//! the environment `cargo xtask test` sets), and the in-process plant as a co-simulation
//! [`Slave`], so that the master can drive the plant library with and without FMI.

use controller::{IlcController, IlcSettings, PaperTrajectory, Trajectory};
use cosim::master::{IlcExperiment, Slave, SlaveError};
use plant_fmu::physics::{FrictionModel, Plant, PlantConfig, Stiction};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
pub use test_support::artifacts::{
    controller_fmu_or_skip, fmu_or_skip, python_or_skip, workspace_root,
};

/// The paper's arm with `friction` and stick-slip, starting at the paper's q_d(0),
/// q̇_d(0) (evaluated from [`PaperTrajectory`], signed zeros included), as `cosim ilc` sets
/// the FMU up.
pub fn paper_plant(friction: FrictionModel) -> PlantConfig {
    let (mut q, mut dq, mut ddq) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    PaperTrajectory::new().eval(0.0, &mut q, &mut dq, &mut ddq);
    PlantConfig {
        friction,
        stiction: Stiction::StickSlip,
        q0: q,
        dq0: dq,
        ..PlantConfig::default()
    }
}

/// The plant library as a [`Slave`] with the TwoLinkArm signals: inputs τ1, τ2; outputs q1,
/// q2, q̇1, q̇2. Torques are held over each step; restart returns to the configured initial
/// state.
#[derive(Debug, Clone)]
pub struct PlantSlave {
    plant: Plant,
    tau: [f64; 2],
}

impl PlantSlave {
    /// A plant built from `config` (rejected parameters are an error naming them).
    pub fn new(config: PlantConfig) -> Result<Self, SlaveError> {
        Ok(Self {
            plant: Plant::new(config)?,
            tau: [0.0; 2],
        })
    }

    /// The plant.
    pub fn plant(&self) -> &Plant {
        &self.plant
    }
}

impl Slave for PlantSlave {
    fn n_inputs(&self) -> usize {
        2
    }

    fn n_outputs(&self) -> usize {
        4
    }

    fn set_inputs(&mut self, u: &[f64]) -> Result<(), SlaveError> {
        self.tau = [u[0], u[1]];
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), SlaveError> {
        self.plant.step(self.tau, h)?;
        Ok(())
    }

    fn get_outputs(&mut self, y: &mut [f64]) -> Result<(), SlaveError> {
        let state = self.plant.state();
        y[..2].copy_from_slice(&state.q);
        y[2..4].copy_from_slice(&state.dq);
        Ok(())
    }

    fn restart(&mut self) -> Result<(), SlaveError> {
        self.plant.reset();
        self.tau = [0.0; 2];
        Ok(())
    }
}

/// error_l1 of each of `trials` trials of the paper's experiment (its law, gains and
/// trajectory, h = 1 ms) on the in-process arm with `friction`.
pub fn paper_error_l1(friction: FrictionModel, trials: u64) -> Vec<f64> {
    let slave = PlantSlave::new(paper_plant(friction)).expect("the paper's arm is valid");
    let controller = IlcController::new(
        Arc::new(PaperTrajectory::new()),
        &IlcSettings::paper(),
        1e-3,
    )
    .expect("the paper's settings are valid");
    let mut experiment = IlcExperiment::new(slave, controller).expect("signals match");
    let mut errors = Vec::new();
    let run = experiment.run(trials, &AtomicBool::new(false), |outcome| {
        errors.push(outcome.metrics.error_l1);
        Ok::<(), std::io::Error>(())
    });
    assert_eq!(run.expect("every trial runs").total, trials);
    errors
}
