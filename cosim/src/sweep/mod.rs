//! Parameter sweeps: one ILC experiment per parameter set, run in parallel, with the
//! results in one CSV row per set. The designs of parameter sets (values, grids, Monte
//! Carlo, shards) and the results files are the `param-sweep` crate's.
//!
//! # Parameters
//!
//! A sweep varies any number of parameters ([`ParamSpec`](param_sweep::ParamSpec), parsed from `NAME=VALUES`):
//!
//! - plant parameters: any Real parameter of the FMU by its variable name (`m1`,
//!   `joint2.fc`, `joint1.beta1`, `solver.rtol`, ...), applied after the friction model
//!   and the initial state, like `cosim ilc --param` (see [`crate::master::arm`]);
//! - controller parameters in the `ilc.` namespace ([`Target`]): `ilc.learning_gain`,
//!   `ilc.lambda`, `ilc.kp`, `ilc.kv` set the gain of every joint, `ilc.learning_gain1`,
//!   `ilc.kp2`, ... the gain of one joint (1-based), and `ilc.q_filter_hz` the Q-filter's
//!   cut-off frequency.
//!
//! # Running
//!
//! [`run_sweep`] opens nothing itself: one [`Fmu`](fmi_import::Fmu) is shared by all
//! workers and every set gets its own fresh instance (`set<i>`) for all its trials, which is
//! dropped when the set is done, so at most `jobs` instances live at once. The workers are
//! `jobs` threads, but never more than the sets to run ([`worker_count`]): `--jobs 64` on a
//! 2-set sweep starts 2. Sets are independent computations, so the results do not depend on
//! `jobs` or on the order in which workers pick sets; rows are ordered by set index.
//! [`run_sweep_on`] takes the instances from a [`SetHost`] instead: `cosim sweep --isolate`
//! puts each set's plant ([`set_plant`]) and, for norm-optimal ILC, its model
//! ([`set_model`]) in worker processes of their own, so that a crash or a hang of the FMU
//! fails that set alone; the results are the same bit for bit. A [`SweepPlan`] needs only
//! the plant's model description ([`fmi_import::Described`]), so an isolated sweep's
//! process loads no FMU library at all.

mod run;
mod target;

pub use run::{
    run_sweep, run_sweep_on, set_model, set_name, set_plant, worker_count, InProcess, SetHost,
    SweepPlan, SweepRun,
};
pub use target::{Gain, Target};
