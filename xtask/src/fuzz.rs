//! `cargo xtask fuzz [--seconds S] [--runs N] [--target NAME]`: runs the libFuzzer targets of
//! `fuzz/` with cargo-fuzz for S seconds each, or until N executions (`--runs` alone: no time
//! limit; both: whichever comes first) (installing cargo-fuzz with `cargo install
//! cargo-fuzz --locked` if it is missing) and prints executions, speed and coverage per
//! target. cargo-fuzz needs nightly flags (`-Zsanitizer=address`); `RUSTC_BOOTSTRAP=1`
//! enables them on the stable toolchain.
//!
//! The working corpus is `fuzz/corpus/<target>/` (not in git), seeded from the committed
//! `fuzz/seeds/<target>/`; crashes land in `fuzz/artifacts/<target>/` and fail the command.
//! Not part of `cargo xtask test` (it runs for minutes).

use crate::util::{self, Workspace};
use anyhow::{bail, Context, Result};
use std::io::{BufRead, BufReader};
use std::process::Stdio;

/// The fuzz targets (binaries of `fuzz/Cargo.toml`) and the largest input each gets.
pub const TARGETS: [(&str, usize); 5] = [
    ("model_description", 64 << 10),
    ("fmu_open", 16 << 10),
    ("fmu_state", 4 << 10),
    ("ssp", 16 << 10),
    ("trajectory_csv", 4 << 10),
];

/// Options of `cargo xtask fuzz`.
#[derive(Debug, PartialEq, Eq)]
pub struct Options {
    /// Fuzzing time per target [s]; `None` with `runs` set: no time limit.
    pub seconds: Option<u64>,
    /// Stop each target after this many executions.
    pub runs: Option<u64>,
    /// Only this target (default: all).
    pub target: Option<String>,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            seconds: Some(60),
            runs: None,
            target: None,
        }
    }
}

/// Parses the options after `fuzz`.
pub fn parse(args: &[String]) -> Result<Options> {
    let (mut seconds, mut runs, mut target) = (None, None, None);
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        match arg.as_str() {
            option @ ("--seconds" | "--runs") => {
                let value = it
                    .next()
                    .with_context(|| format!("{option} needs a value"))?;
                let n =
                    value.parse().ok().filter(|n| *n > 0).with_context(|| {
                        format!("{option} {value}: expected a positive integer")
                    })?;
                *if option == "--runs" {
                    &mut runs
                } else {
                    &mut seconds
                } = Some(n);
            }
            "--target" => {
                let value = it.next().context("--target needs a value")?;
                if !TARGETS.iter().any(|(name, _)| name == value) {
                    bail!(
                        "--target {value}: unknown fuzz target (targets: {})",
                        names()
                    );
                }
                target = Some(value.clone());
            }
            other => bail!("fuzz: unknown argument `{other}`"),
        }
    }
    let default = Options::default();
    Ok(Options {
        seconds: seconds.or(if runs.is_some() {
            None
        } else {
            default.seconds
        }),
        runs,
        target,
    })
}

/// The targets' names, comma-separated.
pub fn names() -> String {
    TARGETS.map(|(name, _)| name).join(", ")
}

/// What libFuzzer reported at the end of a run.
#[derive(Debug, Default, PartialEq)]
struct Stats {
    executions: u64,
    per_second: u64,
    seconds: u64,
    coverage: u64,
    features: u64,
    corpus: u64,
    peak_rss_mb: u64,
}

impl Stats {
    /// Reads the `stat::…` lines of `-print_final_stats=1` and the coverage of the last
    /// status line (`#N … cov: C ft: F corp: K/…`).
    fn observe(&mut self, line: &str) {
        if let Some((key, value)) = line.strip_prefix("stat::").and_then(|s| s.split_once(':')) {
            let value = value.trim().parse().unwrap_or(0);
            match key.trim() {
                "number_of_executed_units" => self.executions = value,
                "average_exec_per_sec" => self.per_second = value,
                "peak_rss_mb" => self.peak_rss_mb = value,
                _ => {}
            }
        }
        if line.starts_with('#') {
            let mut words = line.split_whitespace();
            while let Some(word) = words.next() {
                let number = || {
                    words
                        .clone()
                        .next()
                        .and_then(|w| w.split('/').next()?.parse().ok())
                };
                match word {
                    "cov:" => self.coverage = number().unwrap_or(self.coverage),
                    "ft:" => self.features = number().unwrap_or(self.features),
                    "corp:" => self.corpus = number().unwrap_or(self.corpus),
                    _ => {}
                }
            }
        }
    }
}

/// Runs the selected targets; fails at the first target that finds a crash.
pub fn run(ws: &Workspace, options: &Options) -> Result<()> {
    ensure_cargo_fuzz(ws)?;
    let fuzz_dir = ws.root.join("fuzz");
    let mut results = Vec::new();
    for (target, max_len) in TARGETS {
        if options.target.as_deref().is_some_and(|t| t != target) {
            continue;
        }
        let corpus = fuzz_dir.join("corpus").join(target);
        std::fs::create_dir_all(&corpus)
            .with_context(|| format!("cannot create {}", corpus.display()))?;
        let mut cmd = ws.cargo(["fuzz", "run", target]);
        cmd.arg(&corpus)
            .arg(fuzz_dir.join("seeds").join(target))
            .arg("--")
            .args(options.seconds.map(|s| format!("-max_total_time={s}")))
            .args(options.runs.map(|n| format!("-runs={n}")))
            .arg(format!("-max_len={max_len}"))
            .args(["-timeout=10", "-rss_limit_mb=2048", "-print_final_stats=1"])
            .env("RUSTC_BOOTSTRAP", "1")
            // cargo-fuzz keeps its own target directory (fuzz/target) for the instrumented build.
            .env_remove("CARGO_TARGET_DIR")
            .stderr(Stdio::piped());
        eprintln!("+ {}", util::describe(&cmd));
        let started = std::time::Instant::now();
        let mut child = cmd
            .spawn()
            .with_context(|| format!("cannot start `{}`", util::describe(&cmd)))?;
        let mut stats = Stats::default();
        let stderr = child.stderr.take().context("stderr of cargo fuzz")?;
        for line in BufReader::new(stderr).lines() {
            let line = line.context("reading the output of cargo fuzz")?;
            stats.observe(&line);
            eprintln!("{line}");
        }
        let status = child.wait().context("waiting for cargo fuzz")?;
        stats.seconds = started.elapsed().as_secs();
        if !status.success() {
            bail!(
                "fuzz target {target} failed ({status}); the crashing input is in {}",
                fuzz_dir.join("artifacts").join(target).display()
            );
        }
        results.push((target, stats));
    }
    let limit = match (options.seconds, options.runs) {
        (Some(s), Some(n)) => format!("{s} s or {n} executions per target"),
        (Some(s), None) => format!("{s} s per target"),
        (None, Some(n)) => format!("{n} executions per target"),
        (None, None) => "no limit".to_owned(),
    };
    eprintln!("==> xtask fuzz summary ({limit})");
    eprintln!(
        "  {:<18} {:>12} {:>9} {:>6} {:>7} {:>7} {:>7}",
        "target", "executions", "exec/s", "cov", "ft", "corpus", "rss MB"
    );
    for (target, s) in &results {
        eprintln!(
            "  {target:<18} {:>12} {:>9} {:>6} {:>7} {:>7} {:>7}",
            s.executions, s.per_second, s.coverage, s.features, s.corpus, s.peak_rss_mb
        );
    }
    Ok(())
}

/// Installs cargo-fuzz unless `cargo fuzz --version` works.
fn ensure_cargo_fuzz(ws: &Workspace) -> Result<()> {
    if util::succeeds(&mut ws.cargo(["fuzz", "--version"])) {
        return Ok(());
    }
    eprintln!("fuzz: cargo-fuzz is missing, installing it");
    let mut install = ws.cargo(["install", "cargo-fuzz", "--locked"]);
    // A separate target directory: the install must not touch the workspace's build.
    install.env(
        "CARGO_TARGET_DIR",
        std::env::temp_dir().join("xtask-cargo-fuzz-install"),
    );
    util::run(&mut install)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(line: &str) -> Vec<String> {
        line.split_whitespace().map(String::from).collect()
    }

    #[test]
    fn options_parse_and_bad_ones_are_named() {
        assert_eq!(parse(&[]).unwrap(), Options::default());
        assert_eq!(
            parse(&args("--seconds 5 --target fmu_state")).unwrap(),
            Options {
                seconds: Some(5),
                runs: None,
                target: Some("fmu_state".into())
            }
        );
        assert_eq!(
            parse(&args("--runs 1000000")).unwrap(),
            Options {
                seconds: None,
                runs: Some(1_000_000),
                target: None
            }
        );
        assert_eq!(
            parse(&args("--runs 7 --seconds 9")).unwrap().seconds,
            Some(9)
        );
        for (line, expected) in [
            ("--seconds", "--seconds needs a value"),
            ("--seconds 0", "--seconds 0: expected a positive integer"),
            ("--runs", "--runs needs a value"),
            ("--runs x", "--runs x: expected a positive integer"),
            ("--target x", "--target x: unknown fuzz target (targets: model_description, fmu_open, fmu_state, ssp, trajectory_csv)"),
            ("--fast", "unknown argument `--fast`"),
        ] {
            let err = parse(&args(line)).unwrap_err().to_string();
            assert!(err.contains(expected), "{line}: {err}");
        }
    }

    #[test]
    fn libfuzzer_statistics_are_read() {
        let mut stats = Stats::default();
        for line in [
            "#1024\tpulse  cov: 812 ft: 2301 corp: 190/31Kb exec/s: 512 rss: 60Mb",
            "#1048576\tDONE   cov: 1304 ft: 5121 corp: 402/88Kb lim: 4096 exec/s: 8738 rss: 413Mb",
            "stat::number_of_executed_units: 1048576",
            "stat::average_exec_per_sec:     8738",
            "stat::peak_rss_mb:              413",
            "Done 1048576 runs in 120 second(s)",
        ] {
            stats.observe(line);
        }
        assert_eq!(
            stats,
            Stats {
                executions: 1_048_576,
                per_second: 8738,
                seconds: 0,
                coverage: 1304,
                features: 5121,
                corpus: 402,
                peak_rss_mb: 413,
            }
        );
    }
}
