//! Row 12's ILC lines (issue 17: "an isolated ILC trial should still be several times faster
//! than FMPy's in-process loop"): `cosim ilc --friction stribeck` with the plant in a child
//! process (`--isolate`), the same run in process, and FMPy's in-process ILC trial
//! (`benches/python/fmpy_trial.py --trial-only`, the loop of row 2), run as triples one after
//! the other, each with the load average it started at (the machine is shared).

use super::stats::{listed, median, pair_ratios, row, verdict, Figures};
use super::{captured, venv_python, Options};
use crate::demo::parse_summary;
use crate::util::Workspace;
use anyhow::{bail, Context, Result};
use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

/// Trials of each `cosim ilc` run: its "ms per trial" is their mean.
const TRIALS: &str = "200";
/// Timed triples after one warm-up triple; `--quick`: fewer.
const TRIPLES: usize = 5;
/// The same for `--quick`.
const TRIPLES_QUICK: usize = 3;
/// What FMPy's trial 1 and cosim's may differ by, relative: the same arithmetic but for the
/// controller's order of operations (docs/performance.md: 2.3e-15).
const TRIAL_AGREEMENT: f64 = 1e-12;
/// The "several times faster", as the goal of session 11.
const TARGET: f64 = 4.0;

/// One `cosim ilc` run: its mean time per trial and its summary.csv.
struct IlcRun {
    ms_per_trial: f64,
    summary: String,
}

/// Runs `cosim ilc --friction stribeck --trials TRIALS [--isolate]` into `dir` (emptied
/// first).
fn cosim_ilc(cosim: &Path, fmu: &Path, dir: &Path, isolate: bool) -> Result<IlcRun> {
    if dir.exists() {
        std::fs::remove_dir_all(dir).with_context(|| format!("cannot remove {}", dir.display()))?;
    }
    let mut cmd = Command::new(cosim);
    cmd.args(["ilc", "--friction", "stribeck", "--trials", TRIALS, "--fmu"])
        .arg(fmu)
        .arg("--out")
        .arg(dir);
    if isolate {
        cmd.arg("--isolate");
    }
    let run = captured(&mut cmd)?;
    let ms_per_trial = ms_per_trial(&run.stderr)
        .with_context(|| format!("cosim ilc printed no \"ms per trial\": {}", run.stderr))?;
    let path = dir.join("summary.csv");
    let summary = std::fs::read_to_string(&path)
        .with_context(|| format!("cosim ilc wrote no {}", path.display()))?;
    Ok(IlcRun {
        ms_per_trial,
        summary,
    })
}

/// The figure of cosim ilc's closing line `ilc: ran N trials in T s (X ms per trial)`.
fn ms_per_trial(stderr: &str) -> Option<f64> {
    let line = stderr.lines().rev().find(|l| l.starts_with("ilc: ran "))?;
    let (before, _) = line.rsplit_once(" ms per trial)")?;
    before.rsplit_once('(')?.1.parse().ok()
}

/// FMPy's ILC trial: its median time in ms and its error_l1.
fn fmpy_trial(
    python: &Path,
    ws: &Workspace,
    fmu: &Path,
    out: &Path,
    quick: bool,
) -> Result<(f64, f64)> {
    let figures = out.join("fmpy_trial.txt");
    let mut py = Command::new(python);
    py.arg(ws.root.join("benches/python/fmpy_trial.py"))
        .arg("--trial-only")
        .arg("--fmu")
        .arg(fmu)
        .arg("--out")
        .arg(&figures)
        .env("OPENBLAS_NUM_THREADS", "1")
        .current_dir(&ws.root);
    if quick {
        py.arg("--quick");
    }
    captured(&mut py)?;
    let f = Figures::read(&figures)?;
    Ok((f.get("fmpy.trial_s")? * 1e3, f.get("fmpy.trial_error_l1")?))
}

/// The 1-minute load average (`/proc/loadavg`).
fn load_average() -> Result<f64> {
    let text = std::fs::read_to_string("/proc/loadavg").context("cannot read /proc/loadavg")?;
    text.split_whitespace()
        .next()
        .and_then(|v| v.parse().ok())
        .with_context(|| format!("cannot read /proc/loadavg: `{text}`"))
}

/// Trial 1's error_l1 of a summary.csv.
fn first_error_l1(summary: &str, dir: &Path) -> Result<f64> {
    let rows = parse_summary(summary, &dir.join("summary.csv"))?;
    match rows.first() {
        Some(first) if first.trial == 1 => Ok(first.error_l1),
        _ => bail!("{}/summary.csv does not start with trial 1", dir.display()),
    }
}

/// Row 12's ILC lines, appended to `t`.
pub(super) fn isolated_ilc_row(
    ws: &Workspace,
    options: Options,
    cosim: &Path,
    fmu: &Path,
    out: &Path,
    t: &mut String,
) -> Result<()> {
    let python = venv_python(ws)?;
    let dir = out.join("isolate-ilc");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let triples = if options.quick {
        TRIPLES_QUICK
    } else {
        TRIPLES
    };
    let (mut isolated, mut in_process, mut fmpy, mut loads) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut agreement = 0.0f64;
    for triple in 0..=triples {
        let load = load_average()?;
        let iso = cosim_ilc(cosim, fmu, &dir.join("isolated"), true)?;
        let inp = cosim_ilc(cosim, fmu, &dir.join("in-process"), false)?;
        let (py_ms, py_error) = fmpy_trial(&python, ws, fmu, &dir, options.quick)?;
        if iso.summary != inp.summary {
            bail!("cosim ilc --isolate wrote another summary.csv than cosim ilc in process");
        }
        let cosim_error = first_error_l1(&inp.summary, &dir.join("in-process"))?;
        let relative = ((py_error - cosim_error) / cosim_error).abs();
        if relative.is_nan() || relative > TRIAL_AGREEMENT {
            bail!(
                "FMPy's trial has error_l1 {py_error:e}, cosim's trial 1 {cosim_error:e}: not \
                 the same computation"
            );
        }
        agreement = agreement.max(relative);
        // The first triple warms up the page cache and the CPU's frequency.
        if triple > 0 {
            isolated.push(iso.ms_per_trial);
            in_process.push(inp.ms_per_trial);
            fmpy.push(py_ms);
            loads.push(load);
        }
    }
    let ratios = pair_ratios(&fmpy, &isolated);
    let ratio = median(ratios.clone());
    row(
        t,
        "12 FMPy's ILC trial / cosim ilc --isolate's",
        format!("{:.3} ms", median(isolated.clone())),
        format!("{:.3} ms", median(fmpy.clone())),
        ratio,
        &format!(">= {TARGET}"),
        verdict(ratio, TARGET, false),
    );
    let cost = pair_ratios(&isolated, &in_process);
    let loads: Vec<String> = loads.iter().map(|l| format!("{l:.2}")).collect();
    let _ = writeln!(
        t,
        "  {triples} triples after a warm-up one (cosim ilc --friction stribeck --trials \
         {TRIALS} --isolate, the same in process, each its \"ms per trial\"; FMPy: the median \
         of its trials 1, fmpy_trial.py --trial-only), ratio = median of the triple ratios ({}); \
         in process {:.3} ms per trial, isolated / in process {:.3} ({}); load average (1 \
         min) at each triple's start: {}; summary.csv identical, trial 1's error_l1 agrees \
         with FMPy's to {agreement:.1e}",
        listed(&ratios),
        median(in_process),
        median(cost.clone()),
        listed(&cost),
        loads.join(" "),
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_time_per_trial_is_read_from_the_closing_line() {
        let stderr =
            "resuming after trial 3\nilc: ran 200 trials in 0.417 s (2.084 ms per trial)\n";
        assert_eq!(ms_per_trial(stderr), Some(2.084));
        assert_eq!(ms_per_trial("ilc: ran 1 trial in 1.5 ms\n"), None);
        assert_eq!(
            ms_per_trial("ilc: ran 2 trials in 1 s (x ms per trial)"),
            None
        );
    }
}
