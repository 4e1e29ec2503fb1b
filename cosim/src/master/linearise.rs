//! [`Linearise`]: what an ILC experiment needs of the model a model-based learning law
//! (norm-optimal ILC) learns from: the sensitivity G about a feedforward. In process that is
//! a [`SensitivityModel`] (finite differences on FMU instances of this process); with
//! `cosim ilc --isolate` the same model in a child process, behind a proxy of the CLI.

use super::error::MasterError;
use super::sensitivity::{Linearisation, SensitivityModel};

/// A model that gives the sensitivity G = ∂q/∂v of the closed-loop trial.
pub trait Linearise {
    /// G about the feedforward `about` (per joint, N + 1 samples), with the wall time of
    /// its build.
    fn linearise(&mut self, about: &[Vec<f64>]) -> Result<Linearisation, MasterError>;
}

impl Linearise for SensitivityModel {
    fn linearise(&mut self, about: &[Vec<f64>]) -> Result<Linearisation, MasterError> {
        SensitivityModel::linearise(self, about)
    }
}

impl<L: Linearise + ?Sized> Linearise for Box<L> {
    fn linearise(&mut self, about: &[Vec<f64>]) -> Result<Linearisation, MasterError> {
        (**self).linearise(about)
    }
}
