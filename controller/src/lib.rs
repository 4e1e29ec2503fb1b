//! Iterative learning control: controllers, learning laws, reference trajectories and trial
//! memory, free of any FMI types.
//!
//! A co-simulation master drives a [`Controller`] once per communication step
//! (t_k = k h, k = 0..N; see [`grid_steps`]), records the trial in a [`TrialRecord`], and
//! after the trial lets the learning law update the [`TrialMemory`]
//! ([`IlcController::learn`], or any [`LearningLaw`]). The paper's controller is
//! [`IlcController`] with [`IlcSettings::paper`] on the [`PaperTrajectory`].

#![warn(missing_docs)]

pub mod control;
pub mod error;
pub mod grid;
pub mod ilc;
pub mod law;
pub mod lifted;
pub mod memory;
pub mod noise_floor;
pub mod norm_optimal;
pub mod qfilter;
pub mod record;
pub mod trajectory;

pub use control::Controller;
pub use error::{ControllerError, Result};
pub use grid::{grid_steps, MAX_STEPS};
pub use ilc::{IlcController, IlcSettings};
pub use law::{ArimotoLaw, LawKind, LearningLaw, LAW_SETTING_PREFIX};
pub use memory::{MemorySettings, TrialMemory};
pub use norm_optimal::{NormOptimalLaw, NormOptimalSchedule, Sensitivity, NORM_OPTIMAL};
pub use qfilter::QFilter;
pub use record::{TrialMetrics, TrialRecord};
pub use trajectory::{CsvTrajectory, CubicSpline, PaperTrajectory, Trajectory};
