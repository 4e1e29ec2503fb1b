//! Rows 1 to 7 (issue 6): the FMI overhead and the solver's work (criterion), FMPy and scipy
//! on the same computations, and `cosim sweep` on 1 worker and on all.

use super::stats::{median, pair_ratios, row, verdict, Figures};
use super::{captured, Options};
use crate::util::{self, Workspace};
use anyhow::{bail, Context, Result};
use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

/// One timed `cosim sweep` run.
struct SweepRun {
    seconds: f64,
    peak_kb: f64,
    csv: String,
}

/// Parameter sets of the timed sweep (the same in `--quick`: a shorter sweep's parallel map is
/// too short to show the scaling).
const SWEEP_SETS: usize = 16;
/// ILC trials per set of the timed sweep.
const SWEEP_TRIALS: usize = 40;
/// Timed pairs of sweeps (1 worker, then all), after one warm-up pair.
const SWEEP_PAIRS: usize = 7;

/// Runs `cosim sweep` on `jobs` workers into `out` and reads its timing line.
fn sweep(cosim: &Path, fmu: &Path, out: &Path, jobs: usize) -> Result<SweepRun> {
    let (samples, trials) = (SWEEP_SETS.to_string(), SWEEP_TRIALS.to_string());
    let mut cmd = Command::new(cosim);
    cmd.args(["sweep", "--fmu"])
        .arg(fmu)
        .args([
            "--param",
            "joint1.alpha0=±30%",
            "--param",
            "joint2.alpha0=±30%",
        ])
        .args(["--samples", &samples, "--seed", "1", "--trials", &trials])
        .args(["--jobs", &jobs.to_string(), "--out"])
        .arg(out);
    let stderr = captured(&mut cmd)?.stderr;
    let timing = stderr
        .lines()
        .find(|l| l.starts_with("sweep: ran "))
        .with_context(|| {
            let line = util::describe(&cmd);
            format!("`{line}` printed no `sweep: ran` line: {stderr}")
        })?;
    let number_after = |marker: &str| -> Result<f64> {
        timing
            .split(marker)
            .nth(1)
            .and_then(|rest| rest.split_whitespace().next())
            .and_then(|n| n.parse().ok())
            .with_context(|| format!("no number after `{marker}` in `{timing}`"))
    };
    let csv = out.join("sweep.csv");
    Ok(SweepRun {
        seconds: number_after(" sets in ")?,
        peak_kb: number_after("peak RSS ")?,
        csv: std::fs::read_to_string(&csv)
            .with_context(|| format!("cannot read {}", csv.display()))?,
    })
}

/// Rows 1 to 7 (issue 6), appended to the table `t`.
pub(super) fn standard_rows(
    ws: &Workspace,
    options: Options,
    fmu: &Path,
    cosim: &Path,
    out: &Path,
    t: &mut String,
) -> Result<()> {
    let python = super::venv_python(ws)?;
    let criterion: &[&str] = if options.quick {
        &[
            "--warm-up-time",
            "0.5",
            "--measurement-time",
            "1.5",
            "--sample-size",
            "10",
        ]
    } else {
        &[
            "--warm-up-time",
            "2",
            "--measurement-time",
            "6",
            "--sample-size",
            "40",
        ]
    };
    let rust_bench = |name: &str, args: &[&str]| -> Result<()> {
        let mut cmd = ws.cargo(["bench", "-p", "ilcosim-benches", "--bench", name, "--"]);
        cmd.args(args)
            .env("ILCOSIM_FMU", fmu)
            .env("ILCOSIM_BENCH_OUT", out);
        util::run(&mut cmd)
    };
    rust_bench("fmi_overhead", criterion)?;
    rust_bench("solver_work", &[])?;
    let mut py = Command::new(&python);
    py.arg(ws.root.join("benches/python/fmpy_trial.py"))
        .arg("--fmu")
        .arg(fmu)
        .arg("--out")
        .arg(out.join("fmpy.txt"))
        .arg("--rust-solver")
        .arg(out.join("solver_work.txt"))
        // One BLAS thread: numpy's tiny solves must not spin up a thread pool.
        .env("OPENBLAS_NUM_THREADS", "1")
        .current_dir(&ws.root);
    if options.quick {
        py.arg("--quick");
    }
    util::run(&mut py)?;

    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    // Pairs of runs, 1 worker then all: the host's speed drifts within minutes (one run per
    // worker count can read above the core count), but hardly within a pair, so ratio 5 is
    // the median of the pair ratios. The first pair (page cache, CPU frequency) is not
    // counted; every pair's results are compared.
    let mut one = Vec::new();
    let mut all = Vec::new();
    for r in 0..=SWEEP_PAIRS {
        one.push(sweep(cosim, fmu, &out.join(format!("sweep-1-{r}")), 1)?);
        all.push(sweep(cosim, fmu, &out.join(format!("sweep-n-{r}")), cores)?);
    }
    if let Some(r) = one.iter().chain(&all).find(|r| r.csv != one[0].csv) {
        bail!(
            "cosim sweep gave different results on 1 and {cores} workers:\n{}\n{}",
            one[0].csv,
            r.csv
        );
    }
    let sets = SWEEP_SETS as f64;
    let (one, all) = (&one[1..], &all[1..]);
    let seconds = |runs: &[SweepRun]| runs.iter().map(|r| r.seconds).collect::<Vec<_>>();
    let (s_one, s_all) = (seconds(one), seconds(all));
    let sweep_ratios = pair_ratios(&s_one, &s_all);
    let (t_one, t_all) = (median(s_one), median(s_all));
    let r5 = median(sweep_ratios.clone());
    let kb_one = median(one.iter().map(|r| r.peak_kb).collect());
    let kb_all = median(all.iter().map(|r| r.peak_kb).collect());

    let o = Figures::read(&out.join("fmi_overhead.txt"))?;
    let s = Figures::read(&out.join("solver_work.txt"))?;
    let p = Figures::read(&out.join("fmpy.txt"))?;
    // Ratio 1 from the interleaved pairs (the host's speed drifts between criterion's runs).
    let pair_fmu = o.all("ilc_trial.interleaved.fmu_ns")?;
    let pair_lib = o.all("ilc_trial.interleaved.in_process_ns")?;
    if pair_fmu.is_empty() || pair_fmu.len() != pair_lib.len() {
        bail!(
            "fmi_overhead.txt: {} FMU and {} in-process trials, not equal non-zero counts",
            pair_fmu.len(),
            pair_lib.len()
        );
    }
    let pairs = pair_fmu.len();
    let trial_fmu = median(pair_fmu.to_vec()) * 1e-6;
    let trial_lib = median(pair_lib.to_vec()) * 1e-6;
    let r1 = median(pair_ratios(pair_fmu, pair_lib));
    let (criterion_fmu, criterion_lib) = (
        o.get("ilc_trial.fmu.median_ns")? * 1e-6,
        o.get("ilc_trial.in_process.median_ns")? * 1e-6,
    );
    let step_fmu = o.get("fmi_step.fmu.median_ns")?;
    let step_lib = o.get("fmi_step.in_process.median_ns")?;
    let calls = o.get("fmi_step.calls_only.median_ns")?;
    let trial_py = p.get("fmpy.trial_s")? * 1e3;
    let step_py = p.get("fmpy.step_ns")?;
    let (e_cosim, e_py) = (o.get("ilc_trial.error_l1")?, p.get("fmpy.trial_error_l1")?);
    let simulate_cosim = o.get("simulate.fmu.median_ns")? * 1e-6;
    let simulate_py = p.get("fmpy.simulate_s")? * 1e3;
    let file_cosim = o.get("simulate.fmu_file.median_ns")? * 1e-6;
    let file_py = p.get("fmpy.simulate_file_s")? * 1e3;
    if p.all("fmpy.simulate_file_last_row")? != p.all("fmpy.simulate_last_row")? {
        bail!("fmpy.simulate_fmu gave another last row from the .fmu file than unpacked");
    }
    let (rows_cosim, rows_py) = (o.get("simulate.rows")?, p.get("fmpy.simulate_rows")?);
    let (last_cosim, last_py) = (
        o.all("simulate.last_row")?,
        p.all("fmpy.simulate_last_row")?,
    );
    if rows_cosim != rows_py || last_cosim.len() != last_py.len() {
        bail!(
            "cosim and fmpy.simulate_fmu did not record the same simulation: {rows_cosim} and \
             {rows_py} rows of {} and {} columns",
            last_cosim.len(),
            last_py.len()
        );
    }
    // The largest difference in the last row, relative to the value (absolute below 1).
    let simulate_diff = last_cosim
        .iter()
        .zip(last_py)
        .map(|(a, b)| (a - b).abs() / a.abs().max(1.0))
        .fold(0.0, f64::max);

    row(
        t,
        "1 ILC trial via FMU / in-process plant (stribeck, 1000 h)",
        format!("{trial_fmu:.3} ms"),
        format!("{trial_lib:.3} ms"),
        r1,
        "<= 1.10",
        verdict(r1, 1.10, true),
    );
    let _ = writeln!(
        t,
        "  medians of {pairs} interleaved pairs, ratio = median of the pair ratios; criterion, \
         one side after the other: {criterion_fmu:.3} / {criterion_lib:.3} ms = {:.3}",
        criterion_fmu / criterion_lib
    );
    row(
        t,
        "2 one trivial step: set+do_step+get via FMI / Plant::step",
        format!("{step_fmu:.0} ns"),
        format!("{step_lib:.0} ns"),
        step_fmu / step_lib,
        "",
        "",
    );
    let _ = writeln!(
        t,
        "  FMI overhead of a step {:.0} ns (set_reals + get_reals alone {calls:.0} ns); \
         the trivial step does {} RHS evaluations the first time",
        step_fmu - step_lib,
        o.get("fmi_step.rhs_evals")?
    );
    let r3 = trial_py / trial_fmu;
    row(
        t,
        "3 ILC trial via FMPy FMU2Slave / via cosim",
        format!("{trial_fmu:.3} ms"),
        format!("{trial_py:.3} ms"),
        r3,
        ">= 50",
        verdict(r3, 50.0, false),
    );
    let _ = writeln!(
        t,
        "  per step: FMPy {step_py:.0} ns, cosim {step_fmu:.0} ns ({:.1}x); trial-1 error_l1 \
         cosim {e_cosim:.12e}, FMPy {e_py:.12e} (relative difference {:.1e})",
        step_py / step_fmu,
        ((e_py - e_cosim) / e_cosim).abs()
    );
    for (case, case_label) in [
        ("frictionless", "frictionless"),
        ("coulomb_viscous", "Coulomb+viscous"),
    ] {
        for (method, scipy_method) in [("dop853", "DOP853"), ("dopri5", "RK45")] {
            let plant = |figure: &str| s.get(&format!("{case}.{method}.{figure}"));
            let scipy = |figure: &str| p.get(&format!("scipy.{case}.{method}.{figure}"));
            let (rust, reference) = (plant("rhs_per_s")?, scipy("rhs_per_s")?);
            let ratio = rust / reference;
            row(
                t,
                &format!("4 RHS evals/s, 1e-8 in q, {case_label}: {method} / scipy {scipy_method}"),
                format!("{rust:.0}"),
                format!("{reference:.0}"),
                ratio,
                "<= 1.0",
                verdict(ratio, 1.0, true),
            );
            let _ = writeln!(
                t,
                "  rtol plant {:.2e} / scipy {:.2e}; without checkpoint output {:.0} / {:.0} \
                 ({:.3})",
                plant("rtol")?,
                scipy("rtol")?,
                plant("rhs_per_s_no_output")?,
                scipy("rhs_per_s_no_output")?,
                plant("rhs_per_s_no_output")? / scipy("rhs_per_s_no_output")?,
            );
        }
        let _ = writeln!(
            t,
            "  {case_label}: the Rust and scipy references differ by {:.1e} rad",
            p.get(&format!("scipy.{case}.reference_diff"))?
        );
    }
    row(
        t,
        &format!("5 cosim sweep sets/s, {cores} workers / 1 worker"),
        format!("{:.2}/s", sets / t_all),
        format!("{:.2}/s", sets / t_one),
        r5,
        ">= 1.8",
        verdict(r5, 1.8, false),
    );
    let _ = writeln!(
        t,
        "  medians of {SWEEP_PAIRS} pairs of runs (1 worker, then {cores}), ratio = median of the \
         pair ratios ({}); peak RSS {:.1} MiB on 1 worker, {:.1} MiB on {cores}: {:.2} MiB per \
         extra worker; results identical",
        sweep_ratios
            .iter()
            .map(|r| format!("{r:.2}"))
            .collect::<Vec<_>>()
            .join(" "),
        kb_one / 1024.0,
        kb_all / 1024.0,
        (kb_all - kb_one) / 1024.0 / (cores.max(2) - 1) as f64
    );
    let r6 = simulate_py / simulate_cosim;
    row(
        t,
        "6 1 s simulate: fmpy.simulate_fmu / cosim's simulate",
        format!("{simulate_cosim:.3} ms"),
        format!("{simulate_py:.3} ms"),
        r6,
        "",
        "",
    );
    let _ = writeln!(
        t,
        "  default experiment, all {} outputs recorded at {rows_cosim} points, in process, FMU \
         unpacked once; last rows differ by {simulate_diff:.1e} (relative)",
        last_cosim.len() - 1
    );
    row(
        t,
        "7 the same from the .fmu file: fmpy.simulate_fmu / cosim",
        format!("{file_cosim:.3} ms"),
        format!("{file_py:.3} ms"),
        file_py / file_cosim,
        "",
        "",
    );
    let _ = writeln!(
        t,
        "  each run unzips, parses modelDescription.xml, loads the library and removes its \
         files: {:.3} ms of cosim's, {:.3} ms of FMPy's",
        file_cosim - simulate_cosim,
        file_py - simulate_py
    );
    Ok(())
}
