//! `cargo xtask test`: set-up, formatting, lints, the test build with both FMUs, the Rust
//! tests, the Slurm tests and the FMPy tests, in that order, stopping at the first stage that
//! fails. `cargo xtask test --only STAGE` runs one stage alone.
//!
//! The Rust tests run in the `ci` profile ([`test_build::PROFILE`]): the release profile at
//! opt-level 0, with the learning laws and the linear algebra under them at 3 and the FMUs,
//! the FMI layers and the parsers every run goes through at 1, which
//! compiles in far less time than a full release build; the physics-heavy tests still run
//! many times faster than in a debug build, and see the numbers a release build computes.
//! Every stage after `fmt` builds with the same profile and the same features, so each
//! crate is compiled once:
//! - `clippy` runs in that profile: the build scripts (fmi-sys's bindgen run among them) and
//!   proc macros it compiles are the ones the test build reuses;
//! - `build` is `cargo test --workspace --profile ci --no-run` (without xtask, tested in
//!   debug by `cargo test -p xtask` with the dependencies `cargo xtask` itself was built
//!   with, and without the benchmarks' package, [`test_build::SCOPE`]), and both FMUs and the
//!   `cosim` binary of the FMPy tests are taken from its artifacts ([`test_build`]). A
//!   separate `cargo build -p plant-fmu` or `-p cosim` resolves the dependencies' features
//!   for that package alone, without the test dependencies', and so compiled most of the
//!   dependency tree a second time.
//!
//! The `slurm` stage starts a throwaway single-node Slurm cluster under `<target>/slurm`
//! (`scripts/slurm/start-local-cluster.sh`), runs cosim's `sweep_slurm` tests against it
//! with `ILCOSIM_SLURM=1` (so that they fail, not skip, when the cluster does not answer)
//! and stops the cluster again whether the tests passed or not.

use crate::util::{self, Workspace};
use crate::{controller_fmu, fmu, setup, test_build};
use anyhow::{bail, Context, Result};
use std::path::PathBuf;
use std::process::Command;
use std::time::{Duration, Instant};

/// What the tests are told through the environment.
#[derive(Clone, Debug, Default)]
struct TestEnv {
    /// `ILCOSIM_PYTHON`: the venv's interpreter.
    python: Option<PathBuf>,
    /// `ILCOSIM_FMU`: the packaged plant FMU.
    fmu: Option<PathBuf>,
    /// `ILCOSIM_CONTROLLER_FMU`: the packaged controller FMU.
    controller_fmu: Option<PathBuf>,
    /// `ILCOSIM_COSIM`: the test build's `cosim` binary.
    cosim: Option<PathBuf>,
}

impl TestEnv {
    fn apply(&self, cmd: &mut Command) {
        for (name, value) in [
            ("ILCOSIM_PYTHON", &self.python),
            ("ILCOSIM_FMU", &self.fmu),
            ("ILCOSIM_CONTROLLER_FMU", &self.controller_fmu),
            ("ILCOSIM_COSIM", &self.cosim),
        ] {
            if let Some(path) = value {
                cmd.env(name, path);
            }
        }
    }
}

/// A stage's name and what it runs.
type Stage = (&'static str, fn(&Workspace, &mut TestEnv) -> Result<()>);

const STAGES: [Stage; 7] = [
    ("setup", |ws, env| {
        env.python = Some(setup::run(ws)?.python);
        Ok(())
    }),
    ("fmt", |ws, _| {
        util::run(&mut ws.cargo(["fmt", "--all", "--", "--check"]))
    }),
    ("clippy", |ws, _| {
        util::run(&mut test_build::cargo(
            ws,
            [
                "clippy",
                "--workspace",
                "--all-targets",
                "--profile",
                test_build::PROFILE,
                "--",
                "-D",
                "warnings",
            ],
        ))
    }),
    ("build", |ws, env| {
        let built = test_build::build(ws)?;
        env.cosim = Some(built.binary("cosim")?.to_path_buf());
        env.fmu = Some(fmu::package_built(
            ws,
            &fmu::TWO_LINK_ARM,
            &built,
            Vec::new(),
        )?);
        env.controller_fmu = Some(controller_fmu::package_built(ws, &built)?);
        Ok(())
    }),
    ("cargo test", |ws, env| {
        let mut cmd = test_build::cargo(ws, ["test"]);
        cmd.args(test_build::SCOPE);
        env.apply(&mut cmd);
        util::run(&mut cmd)?;
        util::run(&mut ws.cargo(["test", "-p", "xtask"]))
    }),
    ("slurm", |ws, env| {
        // The build stage's scope resolves the same features, so nothing is rebuilt.
        let mut cmd = test_build::cargo(ws, ["test"]);
        cmd.args(test_build::SCOPE)
            .args(["--test", "cosim", "sweep_slurm::"]);
        env.apply(&mut cmd);
        with_local_cluster(ws, &mut cmd)
    }),
    ("pytest", |ws, env| {
        let python = env
            .python
            .as_ref()
            .context("the setup stage made no venv")?;
        let mut cmd = Command::new(python);
        cmd.args(["-m", "pytest", "tests/python", "-q"])
            .current_dir(&ws.root);
        env.apply(&mut cmd);
        util::run(&mut cmd)
    }),
];

/// The start and stop scripts of the local Slurm cluster, relative to the workspace root.
const START_CLUSTER: &str = "scripts/slurm/start-local-cluster.sh";
const STOP_CLUSTER: &str = "scripts/slurm/stop-local-cluster.sh";

/// Runs `tests` against a local Slurm cluster started for it under `<target>/slurm`, with
/// `SLURM_CONF` and `ILCOSIM_SLURM=1` set; the cluster is stopped afterwards in every case.
/// The tests' failure comes first, then a failure to stop.
fn with_local_cluster(ws: &Workspace, tests: &mut Command) -> Result<()> {
    let dir = ws.target_dir.join("slurm");
    let script = |name: &str| {
        let mut cmd = Command::new(ws.root.join(name));
        cmd.arg(&dir).current_dir(&ws.root);
        cmd
    };
    let started = util::run(&mut script(START_CLUSTER));
    let tested = started.and_then(|()| {
        tests
            .env("SLURM_CONF", dir.join("slurm.conf"))
            .env("ILCOSIM_SLURM", "1");
        util::run(tests)
    });
    let stopped = util::run(&mut script(STOP_CLUSTER));
    tested.and(stopped)
}

/// The stages to run: all, or only the one named `only`.
fn selected(only: Option<&str>) -> Result<Vec<Stage>> {
    match only {
        None => Ok(STAGES.to_vec()),
        Some(name) => match STAGES.iter().find(|(stage, _)| *stage == name) {
            Some(stage) => Ok(vec![*stage]),
            None => bail!(
                "--only {name}: no such stage (the stages: {})",
                stage_names().join(", ")
            ),
        },
    }
}

/// The names of the stages, in the order they run.
pub fn stage_names() -> Vec<&'static str> {
    STAGES.iter().map(|(name, _)| *name).collect()
}

/// Checks `--only NAME` when the command line is parsed.
pub fn check_stage(name: &str) -> Result<()> {
    selected(Some(name)).map(drop)
}

/// Runs the stages (every one, or only `only`); prints one summary line per stage and fails
/// at the first failing stage.
pub fn run(ws: &Workspace, only: Option<&str>) -> Result<()> {
    let stages = selected(only)?;
    let mut env = TestEnv::default();
    let mut done: Vec<(&str, Duration)> = Vec::new();
    let started = Instant::now();
    for &(name, stage) in &stages {
        eprintln!("==> xtask test: {name}");
        let t0 = Instant::now();
        let result = stage(ws, &mut env);
        let took = t0.elapsed();
        if let Err(err) = result {
            print_summary(&stages, &done, Some((name, took)), started.elapsed());
            return Err(err.context(format!("stage `{name}` FAILED")));
        }
        done.push((name, took));
    }
    print_summary(&stages, &done, None, started.elapsed());
    Ok(())
}

fn print_summary(
    stages: &[Stage],
    passed: &[(&str, Duration)],
    failed: Option<(&str, Duration)>,
    total: Duration,
) {
    eprintln!("==> xtask test summary");
    for (name, took) in passed {
        eprintln!("  {name:<14} ok      {:>7.1} s", took.as_secs_f64());
    }
    if let Some((name, took)) = failed {
        eprintln!("  {name:<14} FAILED  {:>7.1} s", took.as_secs_f64());
    }
    let skipped = stages
        .iter()
        .skip(passed.len() + usize::from(failed.is_some()));
    for (name, _) in skipped.clone() {
        eprintln!("  {name:<14} skipped");
    }
    eprintln!("  {:<14}         {:>7.1} s", "total", total.as_secs_f64());
    let skipped = skipped.count();
    let tail = if skipped > 0 {
        format!(", {skipped} skipped")
    } else {
        String::new()
    };
    eprintln!(
        "stages: {} passed, {} failed{tail}",
        passed.len(),
        usize::from(failed.is_some())
    );
}
