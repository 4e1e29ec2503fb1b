//! Rows 8 and 9 (issue 20): `cosim ilc` against its trials in process, and 2000 against
//! 1000 trials.

use super::captured;
use super::stats::{listed, median, pair_ratios, row, verdict, Figures};
use crate::demo::{parse_summary, TrialErrors};
use crate::util::{self, Workspace};
use anyhow::{bail, Context, Result};
use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

/// Trials of row 8: issue 20's `cosim ilc --friction stribeck --trials 1000`.
const ILC_TRIALS: u64 = 1000;
/// Timed pairs of row 8 and of row 9, each after one warm-up pair.
const ILC_PAIRS: usize = 5;
/// Row 9's Q-filter cut-off in Hz. Without one the paper's law diverges from about trial
/// 450 on (`cosim/src/master/ilc.rs`), and its trials get slower as the error grows, which
/// is not what row 9 is after: whether cosim's own cost per trial grows with the trials done.
const GROWTH_Q_FILTER: &str = "50";

/// One timed `cosim ilc` run: the wall time of the process and its summary.
struct IlcRun {
    seconds: f64,
    rows: Vec<TrialErrors>,
}

impl IlcRun {
    /// error_l1 of trial `trial` (1-based; the run has it).
    fn error_l1(&self, trial: u64) -> f64 {
        self.rows[trial as usize - 1].error_l1
    }
}

/// Runs `cosim ilc --friction stribeck --trials TRIALS` with `extra` arguments into `out`
/// (emptied first, so each run is a new experiment) and times the process as a user waits
/// for it: start-up, trials, saving, syncing and plots.
fn cosim_ilc(cosim: &Path, fmu: &Path, out: &Path, trials: u64, extra: &[&str]) -> Result<IlcRun> {
    if out.exists() {
        std::fs::remove_dir_all(out).with_context(|| format!("cannot remove {}", out.display()))?;
    }
    let count = trials.to_string();
    let mut cmd = Command::new(cosim);
    cmd.args(["ilc", "--friction", "stribeck", "--trials", &count, "--fmu"])
        .arg(fmu)
        .args(extra)
        .arg("--out")
        .arg(out);
    let seconds = captured(&mut cmd)?.seconds;
    let line = util::describe(&cmd);
    let path = out.join("summary.csv");
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("`{line}` wrote no {}", path.display()))?;
    let rows = parse_summary(&text, &path)?;
    if rows.len() as u64 != trials {
        bail!("{} has {} rows, not {trials}", path.display(), rows.len());
    }
    Ok(IlcRun { seconds, rows })
}

/// Runs the trials of `cosim ilc --friction stribeck --trials TRIALS` in process
/// (`benches/rust/ilc_batch.rs`); returns their time in seconds and the last trial's
/// error_l1.
fn in_process_trials(ws: &Workspace, fmu: &Path, out: &Path, trials: u64) -> Result<(f64, f64)> {
    let figures = out.join("ilc_batch.txt");
    if figures.exists() {
        std::fs::remove_file(&figures)
            .with_context(|| format!("cannot remove {}", figures.display()))?;
    }
    let count = trials.to_string();
    let bench = [
        "bench",
        "-p",
        "ilcosim-benches",
        "--bench",
        "ilc_batch",
        "--",
    ];
    let mut cmd = ws.cargo(bench.into_iter().chain(["--trials", &count]));
    cmd.env("ILCOSIM_FMU", fmu).env("ILCOSIM_BENCH_OUT", out);
    util::run(&mut cmd)?;
    let f = Figures::read(&figures)?;
    Ok((f.get("ilc_batch.seconds")?, f.get("ilc_batch.error_l1")?))
}

/// Rows 8 and 9 (issue 20), appended to the table `t`: what a user of `cosim ilc` waits for,
/// against the computation alone and against a run of half the trials. Both are taken from
/// pairs of runs, as ratio 5: the host's speed drifts between minutes, hardly within a pair.
pub(super) fn ilc_rows(
    ws: &Workspace,
    cosim: &Path,
    fmu: &Path,
    out: &Path,
    t: &mut String,
) -> Result<()> {
    let dir = out.join("ilc");
    let (mut wall, mut inner) = (Vec::new(), Vec::new());
    for pair in 0..=ILC_PAIRS {
        let run = cosim_ilc(cosim, fmu, &dir.join("run"), ILC_TRIALS, &[])?;
        let (seconds, error_l1) = in_process_trials(ws, fmu, out, ILC_TRIALS)?;
        let last = run.error_l1(ILC_TRIALS);
        if last.to_bits() != error_l1.to_bits() {
            bail!(
                "cosim ilc's trial {ILC_TRIALS} has error_l1 {last:e}, the same trial in \
                 process {error_l1:e}: not the same computation"
            );
        }
        // The first pair warms up the page cache and the CPU's frequency.
        if pair > 0 {
            wall.push(run.seconds);
            inner.push(seconds);
        }
    }
    let ratios = pair_ratios(&wall, &inner);
    let r8 = median(ratios.clone());
    let (wall, inner) = (median(wall), median(inner));
    let per_trial = |seconds: f64| seconds * 1e3 / ILC_TRIALS as f64;
    row(
        t,
        "8 cosim ilc, 1000 trials: wall time / trials in process",
        format!("{wall:.3} s"),
        format!("{inner:.3} s"),
        r8,
        "<= 1.3",
        verdict(r8, 1.3, true),
    );
    let _ = writeln!(
        t,
        "  medians of {ILC_PAIRS} pairs (a cosim ilc process, then the same trials in \
         process, benches/rust/ilc_batch.rs), ratio = median of the pair ratios ({}); \
         {:.3} / {:.3} ms per trial; the last trial's error_l1 agrees bit for bit",
        listed(&ratios),
        per_trial(wall),
        per_trial(inner)
    );

    let filter = ["--q-filter", GROWTH_Q_FILTER];
    let (mut short, mut long) = (Vec::new(), Vec::new());
    let mut errors = (0.0, 0.0);
    for pair in 0..=ILC_PAIRS {
        let a = cosim_ilc(cosim, fmu, &dir.join("short"), ILC_TRIALS, &filter)?;
        let b = cosim_ilc(cosim, fmu, &dir.join("long"), 2 * ILC_TRIALS, &filter)?;
        if a.error_l1(ILC_TRIALS).to_bits() != b.error_l1(ILC_TRIALS).to_bits() {
            bail!("cosim ilc gave trial {ILC_TRIALS} two error_l1 in runs of 1000 and 2000 trials");
        }
        errors = (b.error_l1(ILC_TRIALS), b.error_l1(2 * ILC_TRIALS));
        if pair > 0 {
            short.push(a.seconds);
            long.push(b.seconds);
        }
    }
    let ratios = pair_ratios(&long, &short);
    let r9 = median(ratios.clone());
    let (short, long) = (median(short), median(long));
    row(
        t,
        &format!("9 cosim ilc --q-filter {GROWTH_Q_FILTER}: 2000 / 1000 trials, wall time"),
        format!("{long:.3} s"),
        format!("{short:.3} s"),
        r9,
        "<= 2.1",
        verdict(r9, 2.1, true),
    );
    let _ = writeln!(
        t,
        "  medians of {ILC_PAIRS} pairs (1000 trials, then 2000), ratio = median of the pair \
         ratios ({}); error_l1 {:.3e} at trial 1000, {:.3e} at trial 2000",
        listed(&ratios),
        errors.0,
        errors.1
    );
    Ok(())
}
