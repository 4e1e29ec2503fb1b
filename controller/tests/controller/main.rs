//! The controller's integration tests, one binary: laws, convergence, trial memory, Q-filter, trajectories.

mod convergence;
mod ilc;
mod laws;
mod memory;
mod norm_optimal;
mod qfilter;
mod trajectory;
