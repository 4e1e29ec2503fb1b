//! Row 10 (issue 20): norm-optimal ILC's model, the sensitivity G, built on 1 worker and
//! on all.

use super::stats::{row, verdict};
use crate::util::{self, Workspace};
use anyhow::{bail, Context, Result};
use std::path::Path;
use std::process::Command;

/// Row 10: one build of norm-optimal ILC's sensitivity G (1 s / 1 ms stribeck trial, forward
/// differences) on 1 worker and on all, 3 alternating pairs, by the `fd_sensitivity` example
/// (docs/learning.md); the target is the 2 s on all workers.
pub(super) fn g_build_row(ws: &Workspace, fmu: &Path, t: &mut String) -> Result<()> {
    util::run(&mut ws.cargo([
        "build",
        "--release",
        "-p",
        "cosim",
        "--example",
        "fd_sensitivity",
    ]))?;
    let example = ws.release_dir().join("examples").join("fd_sensitivity");
    let mut cmd = Command::new(&example);
    cmd.arg(fmu).args(["stribeck", "--timing"]);
    let line = util::describe(&cmd);
    eprintln!("+ {line}");
    let output = cmd
        .output()
        .with_context(|| format!("cannot start `{line}`"))?;
    if !output.status.success() {
        bail!(
            "`{line}` failed: {}",
            String::from_utf8_lossy(&output.stderr)
        );
    }
    let stdout = String::from_utf8_lossy(&output.stdout);
    let figures: Vec<f64> = stdout
        .lines()
        .find_map(|l| l.strip_prefix("g_build_s "))
        .map(|rest| {
            rest.split_whitespace()
                .filter_map(|f| f.parse().ok())
                .collect()
        })
        .unwrap_or_default();
    let [one, all, workers] = figures[..] else {
        bail!("`{line}` printed no `g_build_s ONE ALL WORKERS` line: {stdout}");
    };
    row(
        t,
        &format!("10 G build (norm-optimal), 1 worker / {workers} workers"),
        format!("{all:.3} s"),
        format!("{one:.3} s"),
        one / all,
        "<= 2 s",
        verdict(all, 2.0, true),
    );
    Ok(())
}
