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
//!    `--only ilc` runs only these rows;
//! 6. the `fd_sensitivity` example of cosim with `--timing`: one build of norm-optimal ILC's
//!    sensitivity G on 1 worker and on all cores, 3 alternating pairs (row 10).
//!
//! Then prints the table of medians and ratios against the targets and writes it to
//! `<target>/bench/table.txt`. `--quick` shortens every measurement (criterion: 0.5 s warm-up,
//! 1.5 s measurement, 10 samples; fewer FMPy repetitions; the sweeps as in the full run) to
//! finish in well under a minute once everything is built; its figures are noisier.

mod rows_ilc;
mod rows_learning;
mod rows_standard;
mod stats;

use crate::fmu;
use crate::util::{self, Workspace};
use anyhow::{bail, Context, Result};
use std::fmt::Write as _;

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
    rows_ilc::ilc_rows(ws, &cosim, &fmu, &out, &mut t)?;
    rows_learning::g_build_row(ws, &fmu, &mut t)?;
    print!("{t}");
    util::write_atomic(&out.join("table.txt"), t.as_bytes())?;
    eprintln!(
        "bench: table written to {}",
        out.join("table.txt").display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
