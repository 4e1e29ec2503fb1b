//! Rows 10 and 11 (issue 20): norm-optimal ILC's model, the sensitivity G, built on 1 worker
//! and on all; and what the law does with it on 1 and on 2 workers (its Gram matrix, ‖G‖²,
//! the Cholesky factor and the updates).

use super::experiment::fmu_default_step;
use super::stats::{listed, median, pair_ratios, row, verdict, Figures};
use super::{captured, Options};
use crate::util::{self, Workspace};
use anyhow::{bail, Context, Result};
use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

/// The worker count and the seconds of the pairs (1 worker, all workers) of the line
/// `g_build_s WORKERS ONE_1 ALL_1 ONE_2 ALL_2 ...` in `stdout`.
fn g_build_pairs(stdout: &str) -> Option<(f64, Vec<f64>, Vec<f64>)> {
    let figures = stdout
        .lines()
        .find_map(|l| l.strip_prefix("g_build_s "))?
        .split_whitespace()
        .map(|f| f.parse().ok())
        .collect::<Option<Vec<f64>>>()?;
    let (&workers, times) = figures.split_first()?;
    if times.is_empty() || times.len() % 2 != 0 {
        return None;
    }
    let one = times.iter().step_by(2).copied().collect();
    let all = times.iter().skip(1).step_by(2).copied().collect();
    Some((workers, one, all))
}

/// Row 10: one build of norm-optimal ILC's sensitivity G (1 s / 1 ms stribeck trial, forward
/// differences) on 1 worker and on all, 3 alternating pairs, by the `fd_sensitivity` example
/// (docs/learning.md), the ratio the median of the pair ratios; the target is the 2 s
/// on all workers.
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
    let stdout = captured(&mut cmd)?.stdout;
    let Some((workers, one, all)) = g_build_pairs(&stdout) else {
        bail!(
            "`{}` printed no `g_build_s WORKERS ONE_1 ALL_1 ...` line: {stdout}",
            util::describe(&cmd)
        );
    };
    let ratios = pair_ratios(&one, &all);
    let all_median = median(all.clone());
    row(
        t,
        &format!("10 G build (norm-optimal), 1 worker / {workers} workers"),
        format!("{all_median:.3} s"),
        format!("{:.3} s", median(one.clone())),
        median(ratios.clone()),
        "<= 2 s",
        verdict(all_median, 2.0, true),
    );
    let _ = writeln!(
        t,
        "  medians of {} pairs (1 worker, then {workers}), ratio = median of the pair ratios \
         ({}); the target is the build on {workers} workers",
        ratios.len(),
        listed(&ratios)
    );
    Ok(())
}

/// Timed pairs of row 11 (1 worker, then 2), after one warm-up pair; `--quick`: fewer.
const LAW_PAIRS: usize = 5;
/// The same for `--quick`.
const LAW_PAIRS_QUICK: usize = 3;
/// The duration of the reference experiment's trial (the paper's trajectory), in seconds.
const TRIAL_SECONDS: &str = "1";

/// Row 11: the norm-optimal law on a G of the reference experiment's size (1 s at the FMU's
/// default step, 2 joints), by the controller crate's `norm_optimal_cost` example: the
/// preparation of a new G (GᵀG and ‖G‖²) plus the first update (the Cholesky factor of
/// GᵀG + rI and the solve), on 1 worker and on 2 in alternating pairs, the ratio the median
/// of the pair ratios; the notes give each phase and a later update (Gᵀe and the solves).
pub(super) fn law_update_row(
    ws: &Workspace,
    options: Options,
    fmu: &Path,
    out: &Path,
    t: &mut String,
) -> Result<()> {
    let example = ["--example", "norm_optimal_cost"];
    util::run(
        &mut ws.cargo(
            ["build", "--release", "-p", "controller"]
                .into_iter()
                .chain(example),
        ),
    )?;
    let step = fmu_default_step(fmu)?;
    let pairs = if options.quick {
        LAW_PAIRS_QUICK
    } else {
        LAW_PAIRS
    };
    let figures = out.join("norm_optimal.txt");
    if figures.exists() {
        std::fs::remove_file(&figures)
            .with_context(|| format!("cannot remove {}", figures.display()))?;
    }
    let mut cmd = Command::new(ws.release_dir().join("examples").join("norm_optimal_cost"));
    cmd.args(["--duration", TRIAL_SECONDS, "--step", &step.to_string()])
        .args(["--pairs", &pairs.to_string(), "--out"])
        .arg(&figures);
    captured(&mut cmd)?;
    let f = Figures::read(&figures)?;
    let phase = |name: &str, workers: usize| f.all(&format!("norm_optimal.{name}_s.{workers}"));
    let per_g = |workers: usize| -> Result<Vec<f64>> {
        let (prepare, first) = (phase("prepare", workers)?, phase("first_update", workers)?);
        if prepare.len() != pairs || first.len() != pairs {
            bail!("{}: not {pairs} timings per phase", figures.display());
        }
        Ok(prepare.iter().zip(first).map(|(a, b)| a + b).collect())
    };
    let (one, two) = (per_g(1)?, per_g(2)?);
    let ratios = pair_ratios(&one, &two);
    row(
        t,
        "11 norm-optimal law per G: GᵀG, ‖G‖², Cholesky, 1 / 2 workers",
        format!("{:.3} s", median(two.clone())),
        format!("{:.3} s", median(one.clone())),
        median(ratios.clone()),
        "",
        "",
    );
    let mut notes = Vec::new();
    for (name, what) in [
        ("gram", "GᵀG alone"),
        ("prepare", "GᵀG + ‖G‖²"),
        ("first_update", "first update (Cholesky + solve)"),
        ("update", "later update (Gᵀe + 2 solves)"),
    ] {
        let (a, b) = (phase(name, 1)?, phase(name, 2)?);
        notes.push(format!(
            "{what} {:.1} / {:.1} ms ({:.2})",
            median(a.to_vec()) * 1e3,
            median(b.to_vec()) * 1e3,
            median(pair_ratios(a, b))
        ));
    }
    let size = f.get("norm_optimal.size")?;
    let _ = writeln!(
        t,
        "  {size} × {size} G ({TRIAL_SECONDS} s at h = {step} s, 2 joints), medians of {pairs} pairs (1 worker, \
         then 2), ratio = median of the pair ratios ({}); 1 / 2 workers: {}; both give the same \
         update bit for bit, which solves (GᵀG + r̂I) δ = Gᵀe (r̂ = {:.2e}) and leaves {:.1e} \
         of e in the linear model",
        listed(&ratios),
        notes.join(", "),
        f.get("norm_optimal.r_hat")?,
        f.get("norm_optimal.predicted_error_ratio")?,
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn g_build_pairs_are_read_in_order() {
        let stdout = "G build ...\ng_build_s 2 3.0 1.5 3.2 1.7\n";
        let (workers, one, all) = g_build_pairs(stdout).unwrap();
        assert_eq!((workers, one, all), (2.0, vec![3.0, 3.2], vec![1.5, 1.7]));
        for bad in [
            "g_build_s 2",
            "g_build_s 2 3.0",
            "g_build_s 2 3.0 x",
            "other 2 1 1",
        ] {
            assert!(g_build_pairs(bad).is_none(), "{bad}");
        }
    }
}
