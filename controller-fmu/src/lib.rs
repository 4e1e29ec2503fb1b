//! `IlcController.fmu`: the iterative learning controller of the `controller` crate as an
//! FMI 2.0 Co-Simulation FMU, on the shared framework [`fmi_export`].
//!
//! Inputs `q1` `q2` (rad), `dq1` `dq2` (rad/s); outputs `tau1` `tau2` (N.m), with direct
//! feedthrough; parameters `kp1` `kp2` `kv1` `kv2` (feedback gains), `h` (step of the
//! learned table) and `trajectory` (the reference q_d: `paper`, built in, or `csv`). The
//! learned feedforward v is read at instantiation from `resources/memory.json` (a
//! [`controller::TrialMemory`] as the controller crate saves it); without that file v = 0,
//! i.e. pure PD + q̈_d. A sampled q_d is read from `resources/trajectory.csv` (columns
//! `time,q1,q2`, interpolated as [`controller::CsvTrajectory`] does for `cosim ilc
//! --trajectory`); an FMU with that file starts with `trajectory = csv`.
//!
//! # Output at time t
//!
//! After `fmi2DoStep` to t (and at the start time), with the inputs y = (q, q̇) last set:
//! k = round(t / h) (t must lie within 1e-9 · max(1, |t|) of k h, and k ≤ N where the
//! table has N + 1 samples), t_k = k · h computed as `k as f64 * h`, and
//! τ = [`controller::Controller::step`] of [`controller::IlcController`]`(k, t_k, q, q̇)` =
//! v(t_k) + q̈_d(t_k) + Kp (q_d(t_k) − q) + Kv (q̇_d(t_k) − q̇): the same call, with the same
//! k and t_k, that `cosim ilc` makes at step k, so a trial of the FMU reproduces the `cosim
//! ilc` trial that used this memory bit for bit. Communication steps must each end at such
//! a t, so the FMU declares `canHandleVariableCommunicationStepSize="false"` (steps of
//! several h still work): `fmi2DoStep` refuses a step that ends off the grid or past t_N
//! with fmi2Error, naming the time, and leaves the instance as it was, so a master's cleanup
//! (fmi2Terminate, fmi2FreeInstance) succeeds after the failed step.
//!
//! - [`variables`]: the variable table; [`description`]: modelDescription.xml and GUID;
//! - [`resources`]: the `fmuResourceLocation` URI, the memory and trajectory files;
//! - [`model`]: the [`fmi_export::Model`] glue, which exports the 34 C functions.

pub mod description;
pub mod model;
pub mod resources;
pub mod variables;
