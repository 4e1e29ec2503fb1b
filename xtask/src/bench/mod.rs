//! `cargo xtask bench [--quick] [--only ilc|learning|isolate]`: the performance figures of
//! issues 6 and 20 side by side in one table.
//!
//! Runs, in order (figures go to `<target>/bench/`):
//!
//! 1. `cargo bench -p ilcosim-benches --bench fmi_overhead` (criterion): one ILC trial through
//!    TwoLinkArm.fmu and with the plant linked in-process, and one trivial communication step
//!    through FMI and in-process, and the default simulation with the FMU unpacked once and
//!    from the `.fmu` file (`fmi_overhead.txt`); then the two trials again, timed
//!    alternately in pairs, which gives ratio 1;
//! 2. `cargo bench -p ilcosim-benches --bench solver_work`: RHS evaluations per simulated second for
//!    1e-8 accuracy in q (`solver_work.txt`);
//! 3. `benches/python/fmpy_trial.py` with the venv's Python: the same ILC trial and step through
//!    FMPy, `fmpy.simulate_fmu` on the default experiment (unpacked, and from the file), and
//!    scipy's DOP853 on the same
//!    equations (`fmpy.txt`);
//! 4. `cosim sweep` (release build) on 1 worker and on all cores in alternating pairs, timed
//!    by the sweep itself (its `ran N sets in T s ...; peak RSS K kB` line) and checked to
//!    give the same `sweep.csv`; ratio 5 is the median of the pair ratios
//!    ([`rows_standard`]: rows 1 to 7);
//! 5. `cosim ilc --friction stribeck --trials 1000` (release build, wall time of the process)
//!    and the same trials in process (`cargo bench -p ilcosim-benches --bench ilc_batch`, which
//!    times the trials alone), in alternating pairs, checked to end with the same error_l1
//!    bit for bit: ratio 8; and `cosim ilc --q-filter 50` with 1000 and 2000 trials in
//!    alternating pairs: ratio 9, the growth (the Q-filter keeps the law from diverging).
//!    `--only ilc` runs only these rows ([`rows_ilc`]);
//! 6. the `fd_sensitivity` example of cosim with `--timing`: one build of norm-optimal ILC's
//!    sensitivity G on 1 worker and on all cores, 3 alternating pairs (row 10); and the
//!    `norm_optimal_cost` example of the controller crate: the law's GᵀG and ‖G‖², its first
//!    update (the Cholesky factor of GᵀG + rI, the solve) and a later update on a G of the
//!    reference experiment's size (1 s at the FMU's default step, 2 joints), on 1 and on 2
//!    workers in alternating pairs, checked to give the same update bit for bit (row 11).
//!    `--only learning` runs only these rows ([`rows_learning`]);
//! 7. `cosim simulate` with and without `--isolate` (the FMU in a child process) on the
//!    default experiment and on a 20 s one, alternating, checked to write the same CSV: the
//!    cost per communication step of each (the difference of wall times over the difference
//!    of steps) and their ratio, the median of the pair ratios, beside FMPy's per-step cost of
//!    row 6 when this run measured it (row 12, [`rows_isolate`]); then `cosim ilc --isolate`,
//!    the same in process and FMPy's ILC trial (`fmpy_trial.py --trial-only`) in triples
//!    with the load average of each, checked to give the same summary.csv and trial 1:
//!    FMPy's trial over the isolated one ([`rows_isolate_ilc`]). `--only isolate` runs only
//!    these.
//!
//! Then prints the table of medians and ratios against the targets and writes it to
//! `<target>/bench/table.txt`. `--quick` shortens every measurement (criterion: 0.5 s warm-up,
//! 1.5 s measurement, 10 samples; fewer FMPy repetitions; 3 pairs instead of 5 for rows 11 and
//! 12; the sweeps as in the full run) to finish in well under a minute once everything is
//! built; its figures are noisier.

mod experiment;
mod rows_ilc;
mod rows_isolate;
mod rows_isolate_ilc;
mod rows_learning;
mod rows_standard;
mod stats;

use crate::fmu;
use crate::util::{self, Workspace};
use anyhow::{bail, Context, Result};
use std::fmt::Write as _;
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
    /// Only the rows of norm-optimal ILC's model and law (10 and 11; `--only learning`).
    Learning,
    /// Only the row of `cosim simulate --isolate` (12; `--only isolate`).
    Isolate,
}

impl Rows {
    /// The `--only` values, with what each runs.
    const ONLY: [(&'static str, Rows); 3] = [
        ("ilc", Rows::Ilc),
        ("learning", Rows::Learning),
        ("isolate", Rows::Isolate),
    ];

    /// Whether this selection runs the rows of `group`.
    fn runs(self, group: Rows) -> bool {
        self == Rows::All || self == group
    }

    /// The `--only` value of this selection, if any.
    fn only_name(self) -> Option<&'static str> {
        Self::ONLY
            .iter()
            .find(|(_, rows)| *rows == self)
            .map(|(name, _)| *name)
    }
}

/// Parses the arguments after `bench`.
pub fn parse(rest: &[String]) -> Result<Options> {
    let mut options = Options::default();
    let mut args = rest.iter();
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--quick" => options.quick = true,
            "--only" => {
                let value = args.next().map(String::as_str);
                match Rows::ONLY.iter().find(|(name, _)| Some(*name) == value) {
                    Some((_, rows)) => options.rows = *rows,
                    None => bail!(
                        "bench: --only takes `ilc` (rows 8, 9), `learning` (10, 11) or \
                         `isolate` (12), got {}",
                        value.map_or("nothing".to_owned(), |o| format!("`{o}`"))
                    ),
                }
            }
            other => bail!(
                "bench: unknown argument `{other}` (expected --quick or --only \
                 ilc|learning|isolate)"
            ),
        }
    }
    Ok(options)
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
        options
            .rows
            .only_name()
            .map_or(String::new(), |name| format!(" --only {name}")),
        stats::cpu_model()
    );
    let _ = writeln!(
        t,
        "{:<58} {:>13} {:>13} {:>9} {:>8}",
        "measure", "cosim", "reference", "ratio", "target"
    );
    if options.rows == Rows::All {
        rows_standard::standard_rows(ws, options, &fmu, &cosim, &out, &mut t)?;
    }
    if options.rows.runs(Rows::Ilc) {
        rows_ilc::ilc_rows(ws, &cosim, &fmu, &out, &mut t)?;
    }
    if options.rows.runs(Rows::Learning) {
        rows_learning::g_build_row(ws, &fmu, &mut t)?;
        rows_learning::law_update_row(ws, options, &fmu, &out, &mut t)?;
    }
    if options.rows.runs(Rows::Isolate) {
        // FMPy's per-step figure of row 6 when this run measured it.
        let fmpy = (options.rows == Rows::All).then(|| out.join("fmpy.txt"));
        rows_isolate::isolate_row(options, &cosim, &fmu, fmpy.as_deref(), &out, &mut t)?;
        rows_isolate_ilc::isolated_ilc_row(ws, options, &cosim, &fmu, &out, &mut t)?;
    }
    print!("{t}");
    util::write_atomic(&out.join("table.txt"), t.as_bytes())?;
    eprintln!(
        "bench: table written to {}",
        out.join("table.txt").display()
    );
    Ok(())
}

/// The Python of the venv that `cargo xtask setup` creates.
fn venv_python(ws: &Workspace) -> Result<std::path::PathBuf> {
    let python = ws.root.join(".venv/bin/python");
    if !python.is_file() {
        bail!(
            "{} does not exist: run `cargo xtask setup` first",
            python.display()
        );
    }
    Ok(python)
}

/// What a finished benchmark process printed, and how long it ran.
struct Captured {
    stdout: String,
    stderr: String,
    /// Wall time, as a user waits for it.
    seconds: f64,
    /// CPU time (user + system) of the process and of the children it waited for, to the
    /// kernel's 10 ms tick.
    cpu_seconds: f64,
}

/// The CPU time (user + system) of this process's waited-for children so far: `cutime` and
/// `cstime` of /proc/self/stat, in USER_HZ = 100 ticks a second.
fn children_cpu_seconds() -> Result<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").context("cannot read /proc/self/stat")?;
    children_cpu_of(&stat).with_context(|| format!("cannot read /proc/self/stat: `{stat}`"))
}

/// `cutime` + `cstime` (fields 16 and 17) of a /proc/PID/stat line, in seconds.
fn children_cpu_of(stat: &str) -> Option<f64> {
    // The command name (field 2) is in parentheses and may hold spaces; field 3 follows it.
    let fields: Vec<&str> = stat.rsplit_once(')')?.1.split_whitespace().collect();
    let ticks = |field: usize| fields.get(field - 3)?.parse::<u64>().ok();
    Some((ticks(16)? + ticks(17)?) as f64 / 100.0)
}

/// Runs `cmd` (echoed first) with its output captured and times it (wall and CPU); errors
/// name the command and quote its standard error.
fn captured(cmd: &mut Command) -> Result<Captured> {
    let line = util::describe(cmd);
    eprintln!("+ {line}");
    cmd.stdout(Stdio::piped()).stderr(Stdio::piped());
    let cpu_before = children_cpu_seconds()?;
    let start = Instant::now();
    let output = cmd
        .output()
        .with_context(|| format!("cannot start `{line}`"))?;
    let seconds = start.elapsed().as_secs_f64();
    let cpu_seconds = children_cpu_seconds()? - cpu_before;
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    if !output.status.success() {
        bail!("`{line}` failed ({}): {stderr}", output.status);
    }
    Ok(Captured {
        stdout: String::from_utf8_lossy(&output.stdout).into_owned(),
        stderr,
        seconds,
        cpu_seconds,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cpu_time_of_children_is_read_from_proc_stat() {
        // pid (comm) state ppid ... utime stime cutime cstime ...: cutime 250, cstime 30 ticks.
        let stat = "17 (a b) c) R 1 17 17 0 -1 4194304 128 0 0 0 7 3 250 30 20 0 1 0 1155527";
        assert_eq!(children_cpu_of(stat), Some(2.8));
        assert_eq!(children_cpu_of("17 (x) R 1 2"), None);
        assert_eq!(children_cpu_of("no parenthesis"), None);
        // A child that burns CPU shows up once it is waited for.
        let before = children_cpu_seconds().unwrap();
        let run = captured(
            Command::new("sh").args(["-c", "i=0; while [ $i -lt 300000 ]; do i=$((i+1)); done"]),
        )
        .unwrap();
        let cpu = children_cpu_seconds().unwrap() - before;
        assert!(
            cpu >= 0.02 && (run.cpu_seconds - cpu).abs() < 1e-9,
            "{cpu} {}",
            run.cpu_seconds
        );
        assert!(run.seconds > 0.0);
    }

    #[test]
    fn options_parse() {
        assert_eq!(parse(&[]).unwrap(), Options::default());
        let quick = Options {
            quick: true,
            rows: Rows::All,
        };
        assert_eq!(parse(&["--quick".into()]).unwrap(), quick);
        for (name, rows) in [
            ("ilc", Rows::Ilc),
            ("learning", Rows::Learning),
            ("isolate", Rows::Isolate),
        ] {
            let only = parse(&["--only".into(), name.into()]).unwrap();
            assert_eq!(only.rows, rows);
            assert_eq!(rows.only_name(), Some(name));
            assert!(rows.runs(rows) && Rows::All.runs(rows) && !rows.runs(Rows::All));
        }
        assert_eq!(Rows::All.only_name(), None);
        assert!(!Rows::Ilc.runs(Rows::Learning));
        let err = parse(&["--fast".into()]).unwrap_err().to_string();
        assert!(err.contains("unknown argument `--fast`"), "{err}");
        for rest in [&["--only"][..], &["--only", "sweep"]] {
            let rest: Vec<String> = rest.iter().map(|s| s.to_string()).collect();
            let err = parse(&rest).unwrap_err().to_string();
            assert!(err.contains("--only takes `ilc` (rows 8, 9)"), "{err}");
        }
    }
}
