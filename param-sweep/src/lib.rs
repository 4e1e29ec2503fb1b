//! Parameter sweeps: grid and Monte Carlo designs of parameter sets, shards of a design,
//! and the results of a sweep (one CSV row per set, a manifest, a plot), independent of what
//! a set computes. `cosim sweep` runs one ILC experiment per set on an FMU (see cosim's
//! `sweep` module for the parameters it understands); this crate holds the rest.
//!
//! # Values
//!
//! - `NAME=V` — a constant;
//! - `NAME=V1,V2,...` — a list of values: an axis of a grid, or with `--samples` each set
//!   draws one of the values, each with probability 1/len (so a set may repeat a value, and
//!   a few samples may all draw the same one);
//! - `NAME=LO..HI:N` — N ≥ 2 equally spaced values from LO to HI (both included), grid only;
//! - `NAME=LO..HI` — uniform in [LO, HI), Monte Carlo only;
//! - `NAME=±P%` (or `+-P%`), optionally `:N` — the range base·(1 − P/100)..base·(1 + P/100)
//!   around the parameter's default (the FMU's start value, or the paper's gain), resolved
//!   to an absolute range when the sweep is set up.
//!
//! # Designs
//!
//! - Grid ([`Design::Grid`]): the cartesian product of every parameter's values, the first
//!   `--param` varying slowest (nested loops in the order given). A list is one axis.
//! - Monte Carlo ([`Design::MonteCarlo`], `--samples S --seed X`): S sets; set i draws
//!   parameter j (in `--param` order) from the `d`-th output of SplitMix64 seeded with X,
//!   d = i·P + j (P parameters, constants included), see [`SplitMix64`]. A range takes
//!   LO + (HI − LO)·u with u = (output >> 11)·2⁻⁵³ ∈ [0, 1); a list takes the value at
//!   ⌊u·len⌋. Integer arithmetic and one rounding per value make the sets identical on every
//!   machine, and any set can be computed without the others (shards).
//!
//! # Shards
//!
//! `--shard K/N` ([`Shard`]) runs the sets whose index i satisfies i mod N = K − 1 (round
//! robin, so that in a grid neighbouring — similarly expensive — sets go to different
//! shards). `cosim sweep-merge` ([`merge_shards`]) joins the shard directories after
//! checking that their `sweep.json` records the same spec hash, that the shards are
//! disjoint and complete, and that each holds exactly its sets, each row with the parameter
//! values the spec gives its set and finite numbers ([`read_sweep_csv`]).
//!
//! # Results
//!
//! `DIR/sweep.csv` ([`SweepRow`]), `DIR/sweep.json` ([`Manifest`]: the spec, its hash, the
//! shard) and `DIR/sweep.png` ([`plot_sweep`]), each written atomically when the sweep
//! completes. When its sets start to run ([`start_results`]), `DIR` is created and checked,
//! an earlier sweep's files in it are removed, and each set's row goes to
//! `DIR/sweep.csv.partial` ([`PartialTable`]) as it completes, so a sweep that is killed
//! keeps what it computed under a name that says so. A set is *converged* when
//! error_l1(final)/error_l1(1) ≤ the threshold (default 1/500) and error_l1 does not increase
//! from one trial to the next over the tail, the last ⌈trials/10⌉ trials (at least 2); see
//! [`converged`].

mod design;
mod manifest;
mod merge;
mod outcome;
mod plot;
mod prng;
mod results;
mod shard;
mod spec;
mod summary;
mod table;

pub use design::{set_count, set_values, Axis, Design, SweptParam, MAX_SETS};
pub use manifest::{spec_hash, Manifest, SweepSpec, SWEEP_JSON};
pub use merge::merge_shards;
pub use outcome::{converged, tail_length, SetOutcome, SweepRow};
pub use plot::plot_sweep;
pub use prng::SplitMix64;
pub use results::{prepare_results_dir, read_results, start_results, write_results, SWEEP_PNG};
pub use shard::Shard;
pub use spec::{ParamSpec, ParamValues, SweepError};
pub use summary::SweepSummary;
pub use table::{read_sweep_csv, write_sweep_csv, PartialTable, SWEEP_CSV, SWEEP_CSV_PARTIAL};
