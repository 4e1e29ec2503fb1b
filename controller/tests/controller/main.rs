//! The controller's integration tests, one binary: laws, convergence, trial memory, Q-filter, trajectories.

mod convergence;
mod ilc;
mod laws;
mod memory;
mod qfilter;
mod trajectory;
