//! The [`Slave`] abstraction the master algorithms drive: a co-simulation unit with real
//! inputs and outputs that advances over communication steps and can be put back to its
//! initial state. Implemented for FMU instances ([`super::FmuSlave`]) and, in the test crate,
//! for the in-process plant library.

/// Error of a slave operation, boxed so that FMUs, in-process models and test doubles can
/// report their own error types.
pub type SlaveError = Box<dyn std::error::Error + Send + Sync + 'static>;

/// A co-simulation slave with a fixed list of real inputs u and outputs y.
///
/// The master's loop for one communication step from t_k to t_k + h is
/// `get_outputs(y_k)`, compute u_k, `set_inputs(u_k)`, `do_step(t_k, h)`: the inputs are
/// held constant over the step (zero-order hold).
pub trait Slave {
    /// Number of real inputs (length of the slice [`Slave::set_inputs`] takes).
    fn n_inputs(&self) -> usize;

    /// Number of real outputs (length of the slice [`Slave::get_outputs`] fills).
    fn n_outputs(&self) -> usize;

    /// Sets the inputs u (length [`Slave::n_inputs`]) for the next step.
    fn set_inputs(&mut self, u: &[f64]) -> Result<(), SlaveError>;

    /// Advances from communication point `t` by `h`.
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), SlaveError>;

    /// Reads the outputs y (length [`Slave::n_outputs`]) at the current communication point.
    fn get_outputs(&mut self, y: &mut [f64]) -> Result<(), SlaveError>;

    /// Returns to the state right after initialization (the start of a trial), with the
    /// same parameters (and those of [`Slave::set_restart_parameters`]).
    fn restart(&mut self) -> Result<(), SlaveError>;

    /// Sets Real parameters by name, to take effect from the next [`Slave::restart`] on
    /// (plant parameters that drift between trials). A slave that cannot change its
    /// parameters refuses, as by default.
    fn set_restart_parameters(&mut self, parameters: &[(String, f64)]) -> Result<(), SlaveError> {
        let names: Vec<&str> = parameters.iter().map(|(n, _)| n.as_str()).collect();
        Err(format!(
            "this slave cannot change its parameters between trials ({})",
            names.join(", ")
        )
        .into())
    }
}

/// A slave whose simulation is ended explicitly (fmi2Terminate; for an isolated slave also
/// the end of its process), with the outcome reported: a failure there comes after every
/// result was computed, and the caller keeps them.
pub trait EndingSlave: Slave {
    /// Ends the simulation; the slave is not stepped afterwards.
    fn end(&mut self) -> Result<(), SlaveError>;
}

impl<S: Slave + ?Sized> Slave for Box<S> {
    fn n_inputs(&self) -> usize {
        (**self).n_inputs()
    }

    fn n_outputs(&self) -> usize {
        (**self).n_outputs()
    }

    fn set_inputs(&mut self, u: &[f64]) -> Result<(), SlaveError> {
        (**self).set_inputs(u)
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), SlaveError> {
        (**self).do_step(t, h)
    }

    fn get_outputs(&mut self, y: &mut [f64]) -> Result<(), SlaveError> {
        (**self).get_outputs(y)
    }

    fn restart(&mut self) -> Result<(), SlaveError> {
        (**self).restart()
    }

    fn set_restart_parameters(&mut self, parameters: &[(String, f64)]) -> Result<(), SlaveError> {
        (**self).set_restart_parameters(parameters)
    }
}

impl<S: EndingSlave + ?Sized> EndingSlave for Box<S> {
    fn end(&mut self) -> Result<(), SlaveError> {
        (**self).end()
    }
}
