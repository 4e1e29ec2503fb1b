//! The system master: runs an SSP system of FMU components with a fixed communication step.
//!
//! ```no_run
//! use cosim::system::{run, Algorithm, RunOptions};
//!
//! # fn main() -> Result<(), cosim::system::SystemError> {
//! let options = RunOptions {
//!     stop: Some(0.5),
//!     algorithm: Algorithm::GaussSeidel,
//!     ..RunOptions::default()
//! };
//! let result = run("examples/two_arms/SystemStructure.ssd", &options)?;
//! println!("{:?}", result.names); // ["time", "A.q1", ..., "B.tau_f2"]
//! # Ok(())
//! # }
//! ```
//!
//! # Checks before running
//!
//! [`SystemPlan::new`] (`ssp::plan`) checks the SSP against the FMUs' model descriptions before
//! anything is instantiated, each problem a [`PlanError`] naming the elements: every declared
//! connector names an FMU variable whose causality matches the connector's kind and whose type
//! (and unit) match a declared type; every connection names existing elements and declared connectors; no
//! connection appears twice (also with start and end swapped); between components a connection
//! joins an output to an input (the standard's other case, calculatedParameter → parameter, is
//! reported as not implemented), between the system and a component the two kinds are equal
//! (a system parameter or input gives its bound value to the component variable before
//! initialization; a system output merely exposes a component output); both ends have the same
//! type (enumerations: the same items); Real units measure the same quantity (different scales
//! are converted linearly, unless `suppressUnitConversion`); no input is driven twice; and under
//! Gauss-Seidel the dependency graph has no cycle ([`PlanError::AlgebraicLoop`] names it,
//! `A.y -> B.u -> B.y -> A.u -> A.y`).
//!
//! # Parameters
//!
//! Values are applied after instantiation, before `fmi2SetupExperiment` (SSP 1.0: before
//! initialization mode), to variables with variability other than constant and initial exact
//! or approx (and inputs). Precedence: the component's bindings in file order, then the
//! system's (`Component.variable` names, after the binding's prefix), then values of system
//! connectors connected to component variables. Names matching no variable are ignored, as SSP
//! 1.0 specifies, with a warning each. Units of Real values are converted to the variable's.
//!
//! # External inputs
//!
//! [`RunOptions::input`] (`cosim run --input CSV`) gives system input connectors values over
//! time: a `time` column and one column per connector, read and interpolated as
//! `cosim simulate --input` reads a single FMU's (see [`crate::master::InputTable`]). At each
//! communication point t_k, before the components step, each value is converted from the
//! connector's unit and set on every component input the connector is connected to. The row
//! of t_k (k ≥ 1) is recorded before that, at the end of the previous step, as
//! [`crate::master::simulate()`] records a single FMU: there, outputs with direct
//! feedthrough from an external input show the value held over the step that ended at t_k;
//! row 0 is recorded after the values of t_0 are set. Each
//! column must name an input connector of the system that drives at least one component input,
//! all of them Real; anything else is a [`PlanError::ExternalInput`] naming the column and
//! listing the system's input connectors. Such a connector needs no bound value; one bound all
//! the same applies before initialization.
//!
//! # Algorithms
//!
//! Communication points t_k = start + k·h (as [`crate::master::simulate()`] makes them); inputs
//! are held over each step. At each t_k the coupling equations u = y(u) are solved by one
//! sweep:
//!
//! - [`Algorithm::Jacobi`]: every output is read as the FMUs have it after the previous step
//!   (computed with the previous inputs), then every input is set from those values, then
//!   every component steps. An output with direct feedthrough from its component's inputs thus
//!   reaches its consumers one step late: u_k = y(x_k, u_{k−1}). Algebraic loops are allowed.
//!   This is what FMPy's `simulate_ssp` does (except that FMPy starts its connections at 0.0
//!   instead of the initial outputs).
//! - [`Algorithm::GaussSeidel`]: the inputs are set and the outputs read in a topological
//!   order of the graph "output → the inputs it is connected to → the outputs of that
//!   component that depend on them" (ModelStructure/Outputs; an output without a
//!   `dependencies` attribute depends on all inputs, with an empty one on none), so every
//!   input at t_k is its source's output at t_k, computed with the inputs at t_k: no delay,
//!   as in a hand-written loop that evaluates a controller before stepping its plant. The order
//!   is over variables, not components: a component whose outputs do not depend on the inputs
//!   it receives may be evaluated before or after its sources; only the edges through direct
//!   feedthrough constrain it, and the components then all step from t_k, each independently,
//!   so their step order does not matter. A cycle through direct feedthrough has no such order
//!   and is an error.
//!
//! Outputs are recorded at every t_k after this evaluation (for Gauss-Seidel they include the
//! effect of the connections' inputs at t_k through direct feedthrough; external inputs are
//! set later, see above).
//!
//! # Components
//!
//! [`SystemSlave`] drives each component through a slave of its own with the component's
//! [`ComponentPorts`]: a [`ComponentSlave`] (its instance in this process) or, for
//! `cosim run --isolate`, a `slave_host::isolate::IsolatedSlave` whose worker process
//! serves the same `ComponentSlave` ([`SystemSlave::with_components`]; [`SystemSetup`] plans
//! a system from model descriptions alone), with the same results bit for bit. Values pass
//! between components as numbers (Integers and Booleans as exact `f64`s): a String
//! connection between components is refused.
//!
//! # Component steps
//!
//! A component may step with h_c = h/N for a whole N (from the `org.ilcosim` annotation
//! `<ComponentStep stepSize="…"/>` on the Component, or [`RunOptions::component_steps`],
//! `--component-step NAME=H` on the command line): it makes N `fmi2DoStep` calls per
//! communication step, its inputs held; its outputs are exchanged at the t_k only.

mod component;
mod error;
mod master;
mod run;

pub use component::{ComponentPorts, ComponentSlave, UNSET};
pub use error::SystemError;
pub use master::SystemSlave;
pub use model_description::units::Conversion;
pub use run::{open_fmus, run, RunOptions, SystemRun, SystemSetup};
pub use ssp::plan::{
    Algorithm, ComponentPlan, ExternalInput, InputTarget, Link, Node, OutputPlan, PlanError,
    PlanOptions, SystemPlan,
};
