//! Physics of the planar two-link arm: rigid-body dynamics, joint friction models and a
//! stick-slip-aware integrator. Nothing here knows about FMI.
//!
//! - [`ArmParams`] carries the rigid-body model (inertia matrix, Coriolis and gravity torques,
//!   inverse dynamics, energies) in the energy-consistent form M q̈ + C q̇ + G + τ_f = τ; the
//!   reference paper prints these equations with garbled velocity terms (see `dynamics.rs`).
//! - [`JointFriction`] holds one joint's friction parameters and evaluates the models of
//!   [`FrictionModel`]: none, Coulomb + viscous, the paper's five-parameter Stribeck map
//!   (optionally asymmetric) and LuGre (one bristle state per joint).
//! - [`Plant`] integrates the arm over communication intervals with the torque held constant.
//!   Static friction models use an explicit Runge-Kutta pair ([`SolverMethod`]: DOPRI5 by
//!   default, DOP853 for long intervals) whose steps end at located events: a sliding joint's
//!   velocity reaching zero, a stuck joint's holding torque reaching its breakaway torque. At such an event the joints stick (velocity exactly 0),
//!   reverse or break away as the coupled equations of motion decide ([`Stiction::StickSlip`]),
//!   or keep the paper's plain map ([`Stiction::Map`]). LuGre friction is smooth but stiff and
//!   uses a 4th-order L-stable Rosenbrock method (RODAS4).
//!
//! Equal configuration, state and inputs give bit-identical results; everything the integrator
//! remembers between communication steps is in [`PlantState`].

mod config;
mod dop853;
mod dopri5;
mod dynamics;
mod events;
mod friction;
mod integrator;
mod lugre;
mod modes;
mod plant;
mod rk;
mod rosenbrock;
mod state;

pub use config::{
    ArmParams, FrictionModel, JointFriction, ParamError, PlantConfig, SolverMethod, SolverSettings,
    Stiction,
};
pub use plant::Plant;
pub use state::{Outputs, PlantState, StepError, StepStats};
