//! `cargo xtask <command>`: set-up, packaging, tests and the demo of ilcosim.
//!
//! Depends on no workspace crate, so it builds before `setup` has installed libclang.

mod bench;
mod controller_fmu;
mod demo;
mod fmu;
mod fuzz;
mod setup;
mod test;
mod test_build;
mod util;

use anyhow::{bail, Context, Result};
use std::process::ExitCode;

/// The usage text; `{fuzz_targets}` is replaced by [`fuzz::names`], `{test_stages}` by
/// [`test::stage_names`].
const USAGE: &str = "\
usage: cargo xtask <command>

commands:
  setup            install what is missing: libclang-dev, fonts-dejavu-core, python3-venv,
                   libtbb12, pkg-config, libzstd-dev, slurm-wlm and munge through apt-get, and
                   the pinned Python venv .venv/ (tests/requirements.txt)
  fmu              build the release plant and controller libraries and write
                   <target>/fmu/TwoLinkArm.fmu and <target>/fmu/IlcController.fmu
  test [--only STAGE]
                   setup, cargo fmt --check, clippy -D warnings, the test build in the `ci`
                   profile (both FMUs are packaged from it), cargo test of it, the Slurm
                   tests on a local cluster, then the FMPy tests (pytest tests/python);
                   stops at the first failure; --only runs one stage:
                   {test_stages}
  demo [--trials N]
                   install what the build needs as setup does (libclang-dev, fonts-dejavu-core),
                   build the FMU and cosim, run ILC for the paper's two friction cases into
                   results/ and print the errors of trials 1, 10, 50, 100 (N defaults to 100)
  bench [--quick] [--only ilc|learning|isolate]
                   benchmarks (criterion, FMPy, scipy, cosim sweep, cosim ilc, norm-optimal
                   ILC's model and law, cosim simulate --isolate) and one table of the
                   performance ratios of docs/performance.md; --quick runs shorter
                   measurements; --only runs only the rows of cosim ilc (8, 9), of norm-optimal
                   ILC (learning: 10, 11) or of the isolated FMU (12)
  fuzz [--seconds S] [--runs N] [--target NAME]
                   run the cargo-fuzz targets of fuzz/ for S seconds each (default 60)
                   or N executions each, installing cargo-fuzz if missing; the targets:
                   {fuzz_targets}
";

fn usage() -> String {
    USAGE
        .replace("{fuzz_targets}", &fuzz::names())
        .replace("{test_stages}", &test::stage_names().join(", "))
}

/// A parsed command line.
#[derive(Debug, PartialEq, Eq)]
enum Task {
    Setup,
    Fmu,
    /// `test`, or `test --only STAGE`.
    Test(Option<String>),
    Demo(demo::Options),
    Fuzz(fuzz::Options),
    Bench(bench::Options),
    Help,
}

fn parse(args: &[String]) -> Result<Task> {
    let (command, rest) = match args.split_first() {
        Some((c, rest)) => (c.as_str(), rest),
        None => return Ok(Task::Help),
    };
    let no_options = |task: Task| match rest.first() {
        Some(extra) => bail!("`{command}` takes no arguments, got `{extra}`"),
        None => Ok(task),
    };
    match command {
        "setup" => no_options(Task::Setup),
        "fmu" => no_options(Task::Fmu),
        "test" => match rest {
            [] => Ok(Task::Test(None)),
            [flag, more @ ..] if flag == "--only" => match more {
                [] => bail!("--only needs a stage name"),
                [stage] => {
                    test::check_stage(stage)?;
                    Ok(Task::Test(Some(stage.clone())))
                }
                [_, extra, ..] => bail!("test: unknown argument `{extra}`"),
            },
            [extra, ..] => bail!("test: unknown argument `{extra}` (test takes --only STAGE)"),
        },
        "demo" => {
            let mut options = demo::Options::default();
            let mut it = rest.iter();
            while let Some(arg) = it.next() {
                match arg.as_str() {
                    "--trials" => {
                        let value = it.next().context("--trials needs a value")?;
                        options.trials =
                            value.parse().ok().filter(|n| *n > 0).with_context(|| {
                                format!("--trials {value}: expected a positive integer")
                            })?;
                    }
                    other => bail!("demo: unknown argument `{other}`"),
                }
            }
            Ok(Task::Demo(options))
        }
        "fuzz" => Ok(Task::Fuzz(fuzz::parse(rest)?)),
        "bench" => Ok(Task::Bench(bench::parse(rest)?)),
        "help" | "-h" | "--help" => Ok(Task::Help),
        other => bail!("unknown command `{other}`"),
    }
}

fn run(task: Task) -> Result<()> {
    let ws = util::Workspace::locate()?;
    match task {
        Task::Setup => {
            setup::run(&ws)?;
            eprintln!("setup: plots use the font {}", setup::FONT_PATH);
            Ok(())
        }
        Task::Fmu => fmu::build(&ws)
            .and_then(|_| controller_fmu::build(&ws))
            .map(drop),
        Task::Test(only) => test::run(&ws, only.as_deref()),
        Task::Demo(options) => demo::run(&ws, options),
        Task::Fuzz(options) => fuzz::run(&ws, &options),
        Task::Bench(options) => bench::run(&ws, options),
        Task::Help => {
            print!("{}", usage());
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let task = match parse(&args) {
        Ok(task) => task,
        Err(err) => {
            eprintln!("xtask: {err:#}\n\n{}", usage());
            return ExitCode::from(2);
        }
    };
    match run(task) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("xtask: error: {err:#}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(line: &str) -> Vec<String> {
        line.split_whitespace().map(String::from).collect()
    }

    #[test]
    fn the_usage_names_every_fuzz_target_and_test_stage() {
        let text = usage();
        assert!(!text.contains('{'), "a placeholder is left: {text}");
        for (name, _) in fuzz::TARGETS {
            assert!(text.contains(name), "{name} missing from the usage");
        }
        assert!(text.contains("setup, fmt, clippy, build, cargo test, slurm, pytest"));
    }

    #[test]
    fn commands_parse() {
        assert_eq!(parse(&args("")).unwrap(), Task::Help);
        assert_eq!(parse(&args("setup")).unwrap(), Task::Setup);
        assert_eq!(parse(&args("fmu")).unwrap(), Task::Fmu);
        assert_eq!(parse(&args("test")).unwrap(), Task::Test(None));
        assert_eq!(
            parse(&args("test --only slurm")).unwrap(),
            Task::Test(Some("slurm".into()))
        );
        assert_eq!(
            parse(&args("demo")).unwrap(),
            Task::Demo(demo::Options { trials: 100 })
        );
        assert_eq!(
            parse(&args("demo --trials 7")).unwrap(),
            Task::Demo(demo::Options { trials: 7 })
        );
    }

    #[test]
    fn bad_command_lines_are_named() {
        for (line, expected) in [
            ("benchmark", "unknown command `benchmark`"),
            ("test --fast", "test: unknown argument `--fast`"),
            ("test --only", "--only needs a stage name"),
            (
                "test --only lint",
                "--only lint: no such stage (the stages: setup, fmt,",
            ),
            ("test --only slurm x", "test: unknown argument `x`"),
            ("demo --trials", "--trials needs a value"),
            ("demo --trials 0", "--trials 0: expected a positive integer"),
            ("demo --trials x", "--trials x: expected a positive integer"),
            ("demo --out y", "unknown argument `--out`"),
        ] {
            let err = parse(&args(line)).unwrap_err().to_string();
            assert!(err.contains(expected), "{line}: {err}");
        }
    }
}
