//! `cargo xtask demo`: the paper's two experiments, with the paper's law and with norm-optimal
//! ILC. Builds the FMU and the `cosim` CLI, runs iterative learning control with Coulomb +
//! viscous and with Stribeck friction into `results/<case>/` (the paper's PD-type law) and
//! `results/<case>-norm-optimal/`, prints the tracking error of trials 1, 5, 10, 50 and 100
//! of all four side by side and how much learning reduced it, and plots the four learning
//! curves into `results/comparison.png` (`cosim compare`).
//! On a fresh machine it first installs, as `cargo xtask setup` does, the Debian packages
//! the build and the plots need ([`setup::ensure_build_packages`]).

use crate::util::{self, Workspace};
use crate::{fmu, setup};
use anyhow::{bail, Context, Result};
use std::fs;
use std::path::Path;

/// The paper's two friction cases, as `cosim ilc --friction` names them.
const CASES: [&str; 2] = ["coulomb-viscous", "stribeck"];
/// The laws compared: `cosim ilc --law` name, the suffix of the results directory and the
/// column label's suffix.
const LAWS: [(&str, &str, &str); 2] = [("pd", "", "pd"), ("norm-optimal", "-norm-optimal", "n-o")];
/// Trials whose errors are printed (when the run has them).
const REPORTED_TRIALS: [u32; 5] = [1, 5, 10, 50, 100];

/// Options of the demo.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Options {
    /// ILC trials per case (the paper runs 100).
    pub trials: u32,
}

impl Default for Options {
    fn default() -> Self {
        Self { trials: 100 }
    }
}

/// Runs both cases and prints their error tables.
pub fn run(ws: &Workspace, options: Options) -> Result<()> {
    setup::ensure_build_packages()?;
    let fmu = fmu::build(ws)?;
    util::run(&mut ws.cargo(["build", "--release", "-p", "cosim", "--bin", "cosim"]))?;
    let cosim = ws.release_dir().join("cosim");
    let mut cases = Vec::new();
    let mut compare = std::process::Command::new(&cosim);
    compare.arg("compare").current_dir(&ws.root);
    for case in CASES {
        for (law, suffix, label) in LAWS {
            let out = ws.root.join("results").join(format!("{case}{suffix}"));
            let mut cmd = std::process::Command::new(&cosim);
            cmd.arg("ilc")
                .arg("--fmu")
                .arg(&fmu)
                .args(["--friction", case, "--law", law])
                .args(["--trials", &options.trials.to_string()])
                .arg("--out")
                .arg(&out)
                .current_dir(&ws.root);
            util::run(&mut cmd)?;
            let summary = out.join("summary.csv");
            let text = fs::read_to_string(&summary)
                .with_context(|| format!("cosim ilc did not write {}", summary.display()))?;
            let name = format!("{case} {label}");
            compare.arg(format!("{name}={}", out.display()));
            cases.push((name, parse_summary(&text, &summary)?));
        }
    }
    let plot = ws.root.join("results").join("comparison.png");
    compare
        .arg("--plot")
        .arg(&plot)
        .args(["--title", "the paper's law (pd) and norm-optimal ILC (n-o)"]);
    println!("error_l1 per trial, from results/<case>[-norm-optimal]/summary.csv");
    let cases: Vec<(&str, Vec<TrialErrors>)> =
        cases.iter().map(|(n, r)| (n.as_str(), r.clone())).collect();
    print!("{}", table(&cases)?);
    util::run(&mut compare)?;
    Ok(())
}

/// One line of `summary.csv`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrialErrors {
    /// The trial.
    pub trial: u32,
    /// Its error_l1.
    pub error_l1: f64,
    /// Its error_max.
    pub error_max: f64,
}

/// Reads `trial`, `error_l1` and `error_max` from a `summary.csv` (columns located by
/// header name); errors name the file, the line and the column.
pub fn parse_summary(text: &str, file: &Path) -> Result<Vec<TrialErrors>> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines
        .next()
        .with_context(|| format!("{} is empty", file.display()))?;
    let columns: Vec<&str> = header.split(',').map(str::trim).collect();
    let index = |name: &str| {
        columns
            .iter()
            .position(|c| *c == name)
            .with_context(|| format!("{}: header has no column `{name}`", file.display()))
    };
    let (i_trial, i_l1, i_max) = (index("trial")?, index("error_l1")?, index("error_max")?);
    let mut rows = Vec::new();
    for (n, line) in lines {
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let at = format!("{}:{}", file.display(), n + 1);
        if fields.len() != columns.len() {
            bail!(
                "{at}: {} fields where the header has {}",
                fields.len(),
                columns.len()
            );
        }
        let number = |i: usize| {
            fields[i]
                .parse::<f64>()
                .with_context(|| format!("{at}: `{}` is not a number ({})", fields[i], columns[i]))
        };
        rows.push(TrialErrors {
            trial: fields[i_trial]
                .parse()
                .with_context(|| format!("{at}: `{}` is not a trial number", fields[i_trial]))?,
            error_l1: number(i_l1)?,
            error_max: number(i_max)?,
        });
    }
    if rows.is_empty() {
        bail!("{} has a header but no trials", file.display());
    }
    Ok(rows)
}

/// The errors of one friction case, trial by trial.
type Case<'a> = (&'a str, Vec<TrialErrors>);

/// A table with one column of error_l1 per case: the reported trials that every case has,
/// each case's last trial, and the reduction error_l1(last) / error_l1(1).
fn table(cases: &[Case]) -> Result<String> {
    let mut ratios = Vec::new();
    let mut trials: Vec<u32> = Vec::new();
    for (name, rows) in cases {
        let first = rows
            .iter()
            .find(|r| r.trial == 1)
            .with_context(|| format!("{name}: summary has no trial 1"))?;
        let last = rows
            .iter()
            .max_by_key(|r| r.trial)
            .with_context(|| format!("{name}: summary has no trials"))?;
        let ratio = last.error_l1 / first.error_l1;
        ratios.push(format!("{ratio:.3e} (1/{:.0})", 1.0 / ratio));
        trials.push(last.trial);
    }
    trials.extend(REPORTED_TRIALS.iter().filter(|t| {
        cases
            .iter()
            .all(|(_, rows)| rows.iter().any(|r| r.trial == **t))
    }));
    trials.sort_unstable();
    trials.dedup();
    let mut text = format!("{:>6}", "trial");
    for (name, _) in cases {
        text += &format!("  {name:>18}");
    }
    text += "\n";
    for trial in trials {
        text += &format!("{trial:>6}");
        for (_, rows) in cases {
            match rows.iter().find(|r| r.trial == trial) {
                Some(r) => text += &format!("  {:>18.4e}", r.error_l1),
                None => text += &format!("  {:>18}", "-"),
            }
        }
        text += "\n";
    }
    text += &format!("{:>6}", "ratio");
    for ratio in ratios {
        text += &format!("  {ratio:>18}");
    }
    text += "   (error_l1 last / first trial)\n";
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILE: &str = "results/x/summary.csv";

    #[test]
    fn summary_columns_found_by_name() {
        let text = "trial,error_l1,error_max,error_rms1,error_rms2\n\
                    1,0.26,0.5,0.1,0.1\n2,0.13,0.25,0.05,0.05\n";
        let rows = parse_summary(text, Path::new(FILE)).unwrap();
        assert_eq!(
            rows[1],
            TrialErrors {
                trial: 2,
                error_l1: 0.13,
                error_max: 0.25
            }
        );
        let reordered = "error_max,trial,error_l1\n0.5,1,0.26\n";
        let rows = parse_summary(reordered, Path::new(FILE)).unwrap();
        assert_eq!(rows[0].error_l1, 0.26);
        assert_eq!(rows[0].trial, 1);
    }

    #[test]
    fn bad_summaries_name_file_line_and_column() {
        let cases = [
            ("", "is empty"),
            ("trial,error_max\n1,2\n", "no column `error_l1`"),
            ("trial,error_l1,error_max\n", "no trials"),
            (
                "trial,error_l1,error_max\n1,0.2,0.1\n2,abc,0.1\n",
                "summary.csv:3: `abc` is not a number (error_l1)",
            ),
            (
                "trial,error_l1,error_max\n1,0.2\n",
                "summary.csv:2: 2 fields where the header has 3",
            ),
        ];
        for (text, expected) in cases {
            let err = parse_summary(text, Path::new(FILE))
                .unwrap_err()
                .to_string();
            assert!(err.contains(expected), "{err:?} lacks {expected:?}");
        }
    }

    #[test]
    fn table_shows_reported_trials_last_trial_and_ratio() {
        let rows = |n: u32, scale: f64| -> Vec<TrialErrors> {
            (1..=n)
                .map(|trial| TrialErrors {
                    trial,
                    error_l1: scale / f64::from(trial),
                    error_max: 1.0,
                })
                .collect()
        };
        let text = table(&[("a", rows(120, 0.25)), ("b", rows(60, 0.5))]).unwrap();
        let lines: Vec<Vec<&str>> = text
            .lines()
            .map(|l| l.split_whitespace().collect())
            .collect();
        let trials: Vec<&str> = lines.iter().map(|l| l[0]).collect();
        assert_eq!(
            trials,
            ["trial", "1", "5", "10", "50", "60", "120", "ratio"]
        );
        assert_eq!(lines[5], ["60", "4.1667e-3", "8.3333e-3"]);
        assert_eq!(lines[6], ["120", "2.0833e-3", "-"]);
        assert_eq!(
            &lines[7][..5],
            ["ratio", "8.333e-3", "(1/120)", "1.667e-2", "(1/60)"]
        );
        let err = table(&[("c", rows(3, 1.0)[1..].to_vec())]).unwrap_err();
        assert!(err.to_string().contains("c: summary has no trial 1"));
    }
}
