//! Row 12 (issue 20): what `cosim simulate --isolate` (the FMU instance in a child process,
//! cosim/src/cli/isolate.rs) costs per communication step against `cosim simulate` in
//! process, and against FMPy's in-process loop when row 6 measured it in the same run.

use super::experiment::fmu_default_step;
use super::stats::{listed, median, pair_ratios, row, Figures};
use super::{captured, Options};
use anyhow::{bail, Context, Result};
use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

/// Timed pairs (in process, then isolated), after one warm-up pair; `--quick`: fewer.
const ISOLATE_PAIRS: usize = 5;
/// The same for `--quick`.
const ISOLATE_PAIRS_QUICK: usize = 3;
/// Stop time of the long runs, in seconds (from the FMU's default start, 0). The short runs
/// stop after one default step, so the cost per step, the difference of wall times over the
/// difference of steps, is the long run's mean, and what a run pays once (start, unpacking,
/// the child process, the durable write of the CSV) drops out.
const LONG_STOP: &str = "50";

/// One `cosim simulate` run: its wall and CPU time and the CSV it wrote.
struct SimulateRun {
    seconds: f64,
    cpu_seconds: f64,
    csv: String,
}

impl SimulateRun {
    /// Communication steps of the run: the CSV's rows after the header, less the start row.
    fn steps(&self) -> f64 {
        self.csv.lines().count().saturating_sub(2) as f64
    }
}

/// Runs `cosim simulate FMU --stop STOP [--isolate] --out FILE`.
fn simulate(
    cosim: &Path,
    fmu: &Path,
    csv: &Path,
    stop: &str,
    isolate: bool,
) -> Result<SimulateRun> {
    let mut cmd = Command::new(cosim);
    cmd.arg("simulate").arg(fmu).args(["--stop", stop]);
    if isolate {
        cmd.arg("--isolate");
    }
    cmd.arg("--out").arg(csv);
    let run = captured(&mut cmd)?;
    Ok(SimulateRun {
        seconds: run.seconds,
        cpu_seconds: run.cpu_seconds,
        csv: std::fs::read_to_string(csv)
            .with_context(|| format!("cosim simulate wrote no {}", csv.display()))?,
    })
}

/// The wall time per step and once per run of one mode, from a short and a long run, and
/// the CPU time per step.
fn per_step_and_once(short: &SimulateRun, long: &SimulateRun) -> Result<(f64, f64, f64)> {
    let extra_steps = long.steps() - short.steps();
    if extra_steps <= 0.0 {
        bail!(
            "the long simulation has {} steps, the short one {}",
            long.steps(),
            short.steps()
        );
    }
    let per_step = (long.seconds - short.seconds) / extra_steps;
    let cpu_per_step = (long.cpu_seconds - short.cpu_seconds) / extra_steps;
    Ok((
        per_step,
        short.seconds - per_step * short.steps(),
        cpu_per_step,
    ))
}

/// FMPy's cost per step in µs from row 6's figures: its whole `simulate_fmu` run over its
/// steps (the rows after the start row).
fn fmpy_step_us(p: &Figures) -> Result<f64> {
    let steps = p.get("fmpy.simulate_rows")? - 1.0;
    if steps < 1.0 {
        bail!("fmpy.simulate_fmu recorded {} rows, no step", steps + 1.0);
    }
    Ok(p.get("fmpy.simulate_s")? * 1e6 / steps)
}

/// Row 12, appended to `t`; `fmpy` is row 6's figure file when this run wrote it.
pub(super) fn isolate_row(
    options: Options,
    cosim: &Path,
    fmu: &Path,
    fmpy: Option<&Path>,
    out: &Path,
    t: &mut String,
) -> Result<()> {
    let dir = out.join("isolate");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let pairs = if options.quick {
        ISOLATE_PAIRS_QUICK
    } else {
        ISOLATE_PAIRS
    };
    let one_step = fmu_default_step(fmu)?.to_string();
    let (mut step_in, mut step_iso) = (Vec::new(), Vec::new());
    let (mut once_in, mut once_iso) = (Vec::new(), Vec::new());
    let (mut cpu_in, mut cpu_iso) = (Vec::new(), Vec::new());
    let mut steps = (0.0, 0.0);
    for pair in 0..=pairs {
        let mut runs = Vec::new();
        for (stop, length) in [(one_step.as_str(), "short"), (LONG_STOP, "long")] {
            for isolate in [false, true] {
                let mode = if isolate { "isolated" } else { "in-process" };
                let name = format!("{mode}-{length}.csv");
                runs.push(simulate(cosim, fmu, &dir.join(name), stop, isolate)?);
            }
        }
        let [short_in, short_iso, long_in, long_iso] = &runs[..] else {
            unreachable!("four runs a pair");
        };
        if short_in.csv != short_iso.csv || long_in.csv != long_iso.csv {
            bail!("cosim simulate --isolate wrote another CSV than cosim simulate in process");
        }
        steps = (short_in.steps(), long_in.steps());
        // The first pair warms up the page cache and the CPU's frequency.
        if pair > 0 {
            let (step, once, cpu) = per_step_and_once(short_in, long_in)?;
            step_in.push(step);
            once_in.push(once);
            cpu_in.push(cpu);
            let (step, once, cpu) = per_step_and_once(short_iso, long_iso)?;
            step_iso.push(step);
            once_iso.push(once);
            cpu_iso.push(cpu);
        }
    }
    let ratios = pair_ratios(&step_iso, &step_in);
    let (us_in, us_iso) = (median(step_in) * 1e6, median(step_iso) * 1e6);
    row(
        t,
        "12 cosim simulate --isolate / in process, per step",
        format!("{us_iso:.2} µs"),
        format!("{us_in:.2} µs"),
        median(ratios.clone()),
        "",
        "",
    );
    let fmpy_note = match fmpy {
        Some(file) => {
            let us_py = fmpy_step_us(&Figures::read(file)?)?;
            format!(
                "; fmpy.simulate_fmu in process (row 6, its whole run over its steps) {us_py:.2} \
                 µs per step, {:.2}x the isolated step",
                us_py / us_iso
            )
        }
        None => String::new(),
    };
    let _ = writeln!(
        t,
        "  --stop {one_step} ({} step) and --stop {LONG_STOP} ({} steps), all outputs to a CSV, {pairs} pairs (in process, then isolated, each short then long), per step = \
         the difference of wall times over the difference of steps, ratio = median of the pair \
         ratios ({}); once per run: {:.1} ms in process, {:.1} ms isolated; CPU time (user + \
         system, cosim and its worker) per step {:.2} µs in process, {:.2} µs isolated \
         ({:.2}); the CSVs are identical{fmpy_note}",
        steps.0,
        steps.1,
        listed(&ratios),
        median(once_in) * 1e3,
        median(once_iso) * 1e3,
        median(cpu_in.clone()) * 1e6,
        median(cpu_iso.clone()) * 1e6,
        median(pair_ratios(&cpu_iso, &cpu_in)),
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::util::testutil::Scratch;

    fn run(seconds: f64, steps: usize) -> SimulateRun {
        let rows: String = (0..=steps).map(|k| format!("{k},0\n")).collect();
        SimulateRun {
            seconds,
            cpu_seconds: seconds / 2.0,
            csv: format!("time,q1\n{rows}"),
        }
    }

    #[test]
    fn fmpys_step_is_its_run_over_its_steps() {
        let dir = Scratch::new();
        let file = dir.path().join("fmpy.txt");
        std::fs::write(&file, "fmpy.simulate_s 0.0125\nfmpy.simulate_rows 1001\n").unwrap();
        let us = fmpy_step_us(&Figures::read(&file).unwrap()).unwrap();
        assert!((us - 12.5).abs() < 1e-9, "{us}");
        std::fs::write(&file, "fmpy.simulate_s 0.0125\nfmpy.simulate_rows 1\n").unwrap();
        let err = fmpy_step_us(&Figures::read(&file).unwrap())
            .unwrap_err()
            .to_string();
        assert!(err.contains("recorded 1 rows, no step"), "{err}");
    }

    #[test]
    fn the_cost_per_step_is_the_slope_and_the_rest_is_paid_once() {
        assert_eq!(run(1.0, 1000).steps(), 1000.0);
        // 5 ms once, 2 µs a step.
        let (short, long) = (
            run(0.005 + 1000.0 * 2e-6, 1000),
            run(0.005 + 20_000.0 * 2e-6, 20_000),
        );
        let (step, once, cpu) = per_step_and_once(&short, &long).unwrap();
        assert!((cpu - 1e-6).abs() < 1e-15, "{cpu}");
        assert!(
            (step - 2e-6).abs() < 1e-15 && (once - 0.005).abs() < 1e-12,
            "{step} {once}"
        );
        let err = per_step_and_once(&long, &short).unwrap_err().to_string();
        assert!(
            err.contains("the long simulation has 1000 steps, the short one 20000"),
            "{err}"
        );
    }
}
