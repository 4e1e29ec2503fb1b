//! The master's error type.

use slave_host::SlaveError;

/// Why a simulation or ILC experiment stopped with an error. Messages name the trial, step
/// and time where a slave call failed.
#[derive(Debug, thiserror::Error)]
pub enum MasterError {
    /// A slave call failed.
    #[error("{operation} failed at step {k} (t = {t} s){}", trial.map(|i| format!(" of trial {i}")).unwrap_or_default())]
    Slave {
        /// Trial number, for ILC experiments.
        trial: Option<u64>,
        /// Which call (`do_step`, `get_outputs`, ...).
        operation: &'static str,
        /// Communication step index.
        k: usize,
        /// Communication point t_k.
        t: f64,
        /// The slave's error.
        #[source]
        source: SlaveError,
    },
    /// Opening, setting up or initializing the FMU failed.
    #[error(transparent)]
    Fmu(#[from] fmi_import::ImportError),
    /// The controller, learning law or trial memory rejected something.
    #[error(transparent)]
    Controller(#[from] controller::ControllerError),
    /// The slave's inputs and outputs do not fit the controller.
    #[error("the slave has {inputs} inputs and {outputs} outputs, but an ILC over {joints} joints needs {joints} inputs (torques) and {} outputs (positions, then velocities)", 2 * joints)]
    Shape {
        /// The slave's inputs.
        inputs: usize,
        /// The slave's outputs.
        outputs: usize,
        /// The controller's joints.
        joints: usize,
    },
    /// A plant output read in an ILC trial is NaN or ±inf: the trial is neither learned from
    /// nor recorded, so the memory stays finite.
    #[error(
        "non-finite plant output {output} = {value} at step {k} (t = {t} s) of trial {trial}; \
         the trial is not learned from{}",
        if value.is_nan() {
            " (NaN is also what the master reads when the FMU returns fmi2OK from \
             fmi2GetReal without writing the value)"
        } else {
            ""
        }
    )]
    NonFiniteOutput {
        /// The trial.
        trial: u64,
        /// The output (`q<j>` or `dq<j>`).
        output: String,
        /// Communication step index.
        k: usize,
        /// Communication point t_k.
        t: f64,
        /// The value read.
        value: f64,
    },
    /// A simulation setting is invalid.
    #[error("invalid simulation setting {name} = {value:?}: {reason}")]
    Setting {
        /// The setting (`step`, `stop`, ...).
        name: &'static str,
        /// Its value.
        value: f64,
        /// Why it is invalid.
        reason: &'static str,
    },
    /// The model a learning law differentiates is unusable, or the law needs one and the
    /// experiment has none.
    #[error("sensitivity model: {reason}")]
    Model {
        /// What is wrong.
        reason: String,
    },
    /// The child process of an isolated model (`cosim ilc --isolate`) failed: it crashed,
    /// exited or exceeded the call timeout, or the model refused a request (its message).
    #[error(transparent)]
    Isolated(#[from] slave_host::isolate::IsolateError),
    /// Persisting the results of a completed trial failed.
    #[error("cannot save the results of trial {trial}")]
    Persist {
        /// The trial.
        trial: u64,
        /// What went wrong.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync + 'static>,
    },
}
