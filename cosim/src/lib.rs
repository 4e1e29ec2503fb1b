//! Co-simulation master algorithms and ILC experiments ([`master`]) on the FMI 2.0 importer
//! `fmi-import`, parameter sweeps ([`sweep`]), SSP systems read by the `ssp` crate
//! ([`system`]), and the export of a learned controller as an FMU ([`export`]); slaves are
//! hosted in a child process by the `slave-host` crate, and the result files are the
//! `result-files` crate's. The
//! `cosim` binary is the CLI ([`cli`]); a user's own binary can run the same CLI with further
//! learning laws ([`master::laws`]).

// The CLI modules name this crate `cosim::`, as they did when they lived in the binary.
extern crate self as cosim;

pub mod cli;
pub mod export;
pub mod master;
pub mod sweep;
pub mod system;
