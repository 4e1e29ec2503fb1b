//! `cargo xtask test`: set-up, formatting, lints, the FMU, the Rust tests and the FMPy tests,
//! in that order, stopping at the first stage that fails.
//!
//! The Rust tests run with `--release`: the FMU and the `cosim` binary are release builds
//! anyway, and the physics-heavy tests run many times faster than in a debug build. The
//! `cosim` binary the FMPy tests use is the one `cargo test` builds for the integration
//! tests (`build` stage, `--no-run`): a separate `cargo build -p cosim` resolves the
//! dependencies' features for cosim alone, without the test dependencies', and so compiled
//! most of the dependency tree a second time.

use crate::util::{self, Workspace};
use crate::{controller_fmu, fmu, setup};
use anyhow::{Context, Result};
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
    /// `ILCOSIM_COSIM`: the release `cosim` binary.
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
        util::run(&mut ws.cargo([
            "clippy",
            "--workspace",
            "--all-targets",
            "--",
            "-D",
            "warnings",
        ]))
    }),
    ("fmu", |ws, env| {
        env.fmu = Some(fmu::build(ws)?);
        env.controller_fmu = Some(controller_fmu::build(ws)?);
        Ok(())
    }),
    ("build", |ws, env| {
        util::run(&mut ws.cargo(["test", "--workspace", "--release", "--no-run"]))?;
        let cosim = ws.release_dir().join("cosim");
        anyhow::ensure!(
            cosim.is_file(),
            "cargo test --no-run built no {} (cosim's integration tests need it)",
            cosim.display()
        );
        env.cosim = Some(cosim);
        Ok(())
    }),
    ("cargo test", |ws, env| {
        let mut cmd = ws.cargo(["test", "--workspace", "--release"]);
        env.apply(&mut cmd);
        util::run(&mut cmd)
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

/// Runs every stage; prints one summary line per stage and fails at the first failing stage.
pub fn run(ws: &Workspace) -> Result<()> {
    let mut env = TestEnv::default();
    let mut done: Vec<(&str, Duration)> = Vec::new();
    let started = Instant::now();
    for (name, stage) in STAGES {
        eprintln!("==> xtask test: {name}");
        let t0 = Instant::now();
        let result = stage(ws, &mut env);
        let took = t0.elapsed();
        if let Err(err) = result {
            print_summary(&done, Some((name, took)), started.elapsed());
            return Err(err.context(format!("stage `{name}` FAILED")));
        }
        done.push((name, took));
    }
    print_summary(&done, None, started.elapsed());
    Ok(())
}

fn print_summary(passed: &[(&str, Duration)], failed: Option<(&str, Duration)>, total: Duration) {
    eprintln!("==> xtask test summary");
    for (name, took) in passed {
        eprintln!("  {name:<14} ok      {:>7.1} s", took.as_secs_f64());
    }
    if let Some((name, took)) = failed {
        eprintln!("  {name:<14} FAILED  {:>7.1} s", took.as_secs_f64());
    }
    let skipped = STAGES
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
