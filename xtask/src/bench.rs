//! `cargo xtask bench [--quick] [--only ilc]`: the performance figures of issues 6 and 20 side
//! by side in one table.
//!
//! Runs, in order (figures go to `<target>/bench/`):
//!
//! 1. `cargo bench -p ilcosim-tests --bench fmi_overhead` (criterion): one ILC trial through
//!    TwoLinkArm.fmu and with the plant linked in-process, and one trivial communication step
//!    through FMI and in-process, and the default simulation with the FMU unpacked once and
//!    from the `.fmu` file (`fmi_overhead.txt`); then the two trials again, timed
//!    alternately in pairs, which gives ratio 1;
//! 2. `cargo bench -p ilcosim-tests --bench solver_work`: RHS evaluations per simulated second for
//!    1e-8 accuracy in q (`solver_work.txt`);
//! 3. `benches/python/fmpy_trial.py` with the venv's Python: the same ILC trial and step through
//!    FMPy, `fmpy.simulate_fmu` on the default experiment (unpacked, and from the file), and
//!    scipy's DOP853 on the same
//!    equations (`fmpy.txt`);
//! 4. `cosim sweep` (release build) on 1 worker and on all cores in alternating pairs, timed
//!    by the sweep itself (its `ran N sets in T s ...; peak RSS K kB` line) and checked to
//!    give the same `sweep.csv`; ratio 5 is the median of the pair ratios;
//! 5. `cosim ilc --friction stribeck --trials 1000` (release build, wall time of the process)
//!    and the same trials in process (`cargo bench -p ilcosim-tests --bench ilc_batch`, which
//!    times the trials alone), in alternating pairs, checked to end with the same error_l1
//!    bit for bit: ratio 8; and `cosim ilc --q-filter 50` with 1000 and 2000 trials in
//!    alternating pairs: ratio 9, the growth (the Q-filter keeps the law from diverging).
//!    `--only ilc` runs only these rows.
//!
//! Then prints the table of medians and ratios against the targets and writes it to
//! `<target>/bench/table.txt`. `--quick` shortens every measurement (criterion: 0.5 s warm-up,
//! 1.5 s measurement, 10 samples; fewer FMPy repetitions; the sweeps as in the full run) to
//! finish in well under a minute once everything is built; its figures are noisier.

use crate::demo::{parse_summary, TrialErrors};
use crate::fmu;
use crate::util::{self, Workspace};
use anyhow::{bail, Context, Result};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

/// Options of `cargo xtask bench`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Options {
    /// Short measurements.
    pub quick: bool,
    /// Which rows to run.
    pub rows: Rows,
}

/// The rows `cargo xtask bench` runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Rows {
    /// Every row.
    #[default]
    All,
    /// Only the rows of `cosim ilc` (8 and 9; `--only ilc`).
    Ilc,
}

/// Parses the arguments after `bench`.
pub fn parse(rest: &[String]) -> Result<Options> {
    let mut options = Options::default();
    let mut args = rest.iter();
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--quick" => options.quick = true,
            "--only" => match args.next().map(String::as_str) {
                Some("ilc") => options.rows = Rows::Ilc,
                other => bail!(
                    "bench: --only takes `ilc` (the rows of cosim ilc), got {}",
                    other.map_or("nothing".to_owned(), |o| format!("`{o}`"))
                ),
            },
            other => bail!("bench: unknown argument `{other}` (expected --quick or --only ilc)"),
        }
    }
    Ok(options)
}

/// `key value...` figures of one file.
struct Figures {
    file: PathBuf,
    values: HashMap<String, Vec<f64>>,
}

impl Figures {
    /// Reads `file`; errors name the file and the line.
    fn read(file: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(file)
            .with_context(|| format!("the benchmark did not write {}", file.display()))?;
        let mut values = HashMap::new();
        for (n, line) in text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty())
        {
            let mut fields = line.split_whitespace();
            let key = fields.next().expect("a non-empty line has a field");
            let numbers = fields
                .map(|f| {
                    f.parse::<f64>().with_context(|| {
                        format!("{}:{}: `{f}` is not a number", file.display(), n + 1)
                    })
                })
                .collect::<Result<Vec<_>>>()?;
            values.insert(key.to_owned(), numbers);
        }
        Ok(Self {
            file: file.to_owned(),
            values,
        })
    }

    /// The first number of `key`.
    fn get(&self, key: &str) -> Result<f64> {
        self.all(key)?
            .first()
            .copied()
            .with_context(|| format!("{}: figure `{key}` has no number", self.file.display()))
    }

    /// All numbers of `key`.
    fn all(&self, key: &str) -> Result<&[f64]> {
        self.values
            .get(key)
            .map(Vec::as_slice)
            .with_context(|| format!("{} has no figure `{key}`", self.file.display()))
    }
}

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
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    let line = util::describe(&cmd);
    eprintln!("+ {line}");
    let output = cmd
        .output()
        .with_context(|| format!("cannot start `{line}`"))?;
    let stderr = String::from_utf8_lossy(&output.stderr);
    if !output.status.success() {
        bail!("`{line}` failed ({}): {stderr}", output.status);
    }
    let timing = stderr
        .lines()
        .find(|l| l.starts_with("sweep: ran "))
        .with_context(|| format!("`{line}` printed no `sweep: ran` line: {stderr}"))?;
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

/// The median of `values` (not empty).
/// The ratios `a[i] / b[i]` of measurements taken in pairs.
fn pair_ratios(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x / y).collect()
}

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}

/// The CPU model from /proc/cpuinfo.
fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|text| {
            text.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_owned())
        })
        .unwrap_or_else(|| "unknown CPU".into())
}

/// Whether `ratio` meets `target` with `at_most` (≤) or at least (≥).
fn verdict(ratio: f64, target: f64, at_most: bool) -> &'static str {
    if (at_most && ratio <= target) || (!at_most && ratio >= target) {
        "met"
    } else {
        "MISSED"
    }
}

/// Appends one line of the table.
fn row(t: &mut String, what: &str, a: String, b: String, ratio: f64, target: &str, verdict: &str) {
    let _ = writeln!(
        t,
        "{what:<58} {a:>13} {b:>13} {ratio:>9.3} {target:>8} {verdict}"
    );
}

/// Runs the benchmarks and prints the table.
pub fn run(ws: &Workspace, options: Options) -> Result<()> {
    let fmu = fmu::build(ws)?;
    let out = ws.target_dir.join("bench");
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    util::run(&mut ws.cargo(["build", "--release", "-p", "cosim", "--bin", "cosim"]))?;
    let cosim = ws.release_dir().join("cosim");
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let mut t = String::new();
    let _ = writeln!(
        t,
        "cargo xtask bench{}{}: {}, {cores} cores (nproc)",
        if options.quick { " --quick" } else { "" },
        if options.rows == Rows::Ilc {
            " --only ilc"
        } else {
            ""
        },
        cpu_model()
    );
    let _ = writeln!(
        t,
        "{:<58} {:>13} {:>13} {:>9} {:>8}",
        "measure", "cosim", "reference", "ratio", "target"
    );
    if options.rows == Rows::All {
        standard_rows(ws, options, &fmu, &cosim, &out, &mut t)?;
    }
    ilc_rows(ws, &cosim, &fmu, &out, &mut t)?;
    print!("{t}");
    util::write_atomic(&out.join("table.txt"), t.as_bytes())?;
    eprintln!(
        "bench: table written to {}",
        out.join("table.txt").display()
    );
    Ok(())
}

/// Rows 1 to 7 (issue 6), appended to the table `t`.
fn standard_rows(
    ws: &Workspace,
    options: Options,
    fmu: &Path,
    cosim: &Path,
    out: &Path,
    t: &mut String,
) -> Result<()> {
    let python = ws.root.join(".venv/bin/python");
    if !python.is_file() {
        bail!(
            "{} does not exist: run `cargo xtask setup` first",
            python.display()
        );
    }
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
        let mut cmd = ws.cargo(["bench", "-p", "ilcosim-tests", "--bench", name, "--"]);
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
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    let line = util::describe(&cmd);
    eprintln!("+ {line}");
    let start = Instant::now();
    let output = cmd
        .output()
        .with_context(|| format!("cannot start `{line}`"))?;
    let seconds = start.elapsed().as_secs_f64();
    if !output.status.success() {
        bail!(
            "`{line}` failed ({}): {}",
            output.status,
            String::from_utf8_lossy(&output.stderr)
        );
    }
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
/// (`tests/benches/ilc_batch.rs`); returns their time in seconds and the last trial's
/// error_l1.
fn in_process_trials(ws: &Workspace, fmu: &Path, out: &Path, trials: u64) -> Result<(f64, f64)> {
    let figures = out.join("ilc_batch.txt");
    if figures.exists() {
        std::fs::remove_file(&figures)
            .with_context(|| format!("cannot remove {}", figures.display()))?;
    }
    let count = trials.to_string();
    let bench = ["bench", "-p", "ilcosim-tests", "--bench", "ilc_batch", "--"];
    let mut cmd = ws.cargo(bench.into_iter().chain(["--trials", &count]));
    cmd.env("ILCOSIM_FMU", fmu).env("ILCOSIM_BENCH_OUT", out);
    util::run(&mut cmd)?;
    let f = Figures::read(&figures)?;
    Ok((f.get("ilc_batch.seconds")?, f.get("ilc_batch.error_l1")?))
}

/// The pair ratios as the table's notes list them.
fn listed(ratios: &[f64]) -> String {
    ratios
        .iter()
        .map(|r| format!("{r:.3}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Rows 8 and 9 (issue 20), appended to the table `t`: what a user of `cosim ilc` waits for,
/// against the computation alone and against a run of half the trials. Both are taken from
/// pairs of runs, as ratio 5: the host's speed drifts between minutes, hardly within a pair.
fn ilc_rows(ws: &Workspace, cosim: &Path, fmu: &Path, out: &Path, t: &mut String) -> Result<()> {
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
         process, tests/benches/ilc_batch.rs), ratio = median of the pair ratios ({}); \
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
    // Rows 10 and 11 (issue 20) go here, with the norm-optimal law that another branch
    // builds: its model build and update on 1 and on all workers (in pairs, as row 5), and
    // the isolated FMU's cost per step.
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::util::testutil::Scratch;

    #[test]
    fn options_parse() {
        assert_eq!(parse(&[]).unwrap(), Options::default());
        let quick = Options {
            quick: true,
            rows: Rows::All,
        };
        assert_eq!(parse(&["--quick".into()]).unwrap(), quick);
        let ilc = parse(&["--only".into(), "ilc".into()]).unwrap();
        assert_eq!(ilc.rows, Rows::Ilc);
        let err = parse(&["--fast".into()]).unwrap_err().to_string();
        assert!(err.contains("unknown argument `--fast`"), "{err}");
        for rest in [&["--only"][..], &["--only", "sweep"]] {
            let rest: Vec<String> = rest.iter().map(|s| s.to_string()).collect();
            let err = parse(&rest).unwrap_err().to_string();
            assert!(err.contains("--only takes `ilc`"), "{err}");
        }
    }

    #[test]
    fn figures_are_read_by_key_and_errors_name_file_and_line() {
        let dir = Scratch::new();
        let file = dir.path().join("f.txt");
        std::fs::write(&file, "a.b 1.5 2\n\nc 1e-9\n").unwrap();
        let f = Figures::read(&file).unwrap();
        assert_eq!(f.get("a.b").unwrap(), 1.5);
        assert_eq!(f.values["a.b"], [1.5, 2.0]);
        assert_eq!(f.get("c").unwrap(), 1e-9);
        assert!(f
            .get("d")
            .unwrap_err()
            .to_string()
            .contains("no figure `d`"));
        std::fs::write(&file, "a 1\nb x\n").unwrap();
        let err = Figures::read(&file).err().unwrap().to_string();
        assert!(err.contains("f.txt:2: `x` is not a number"), "{err}");
    }

    #[test]
    fn medians_and_verdicts() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(vec![4.0, 1.0, 2.0, 3.0]), 2.5);
        assert_eq!(pair_ratios(&[2.0, 9.0], &[1.0, 3.0]), [2.0, 3.0]);
        assert_eq!(verdict(1.05, 1.10, true), "met");
        assert_eq!(verdict(1.2, 1.10, true), "MISSED");
        assert_eq!(verdict(60.0, 50.0, false), "met");
    }
}
