//! cosim's integration tests, one binary: the CLI, ILC experiments, systems, sweeps, reliability.

mod bounded_input;
mod cli_bad_input;
mod cli_commands;
mod cli_errors;
mod cosim_cli;
mod end_of_run;
mod ilc_crash_points;
mod ilc_loop;
mod ilc_resume;
mod importer_findings;
mod inspect_reads_only;
mod isolate_simulate;
mod kill_fixtures;
mod non_finite_outputs;
mod norm_optimal_cli;
mod reliability_kill;
mod reliability_multi_fmu;
mod reliability_threads;
mod sensitivity;
mod sweep_cli;
mod sweep_runs;
mod sweep_slurm;
mod system_checks;
mod system_cli;
mod system_fixtures;
mod system_twolinkarm;
