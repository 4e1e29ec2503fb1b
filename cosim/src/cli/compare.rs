//! `cosim compare`: the learning curves of several `cosim ilc` results directories in one
//! log-scale plot, and their error_l1 side by side at chosen trials, each judged by the
//! median of it and its two neighbours (a single trial can spike when a velocity reversal
//! lands inside a communication step).

use anyhow::Context;
use clap::Args;
use result_files::plots::plot_error_vs_trial_compared;
use result_files::summary::read_summary;
use result_files::SummaryRow;
use std::path::PathBuf;

/// Arguments of `cosim compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Experiments as NAME=DIR (a `cosim ilc --out` directory with summary.csv), repeatable.
    #[arg(required = true, value_name = "NAME=DIR", value_parser = named_dir)]
    runs: Vec<(String, PathBuf)>,
    /// The PNG to write (error_l1 against trial, log scale, one line per experiment).
    #[arg(long, value_name = "PNG")]
    plot: Option<PathBuf>,
    /// Title of the plot.
    #[arg(long, value_name = "TEXT", default_value = "error_l1 per trial")]
    title: String,
    /// Trials to tabulate.
    #[arg(long, value_name = "N,...", value_delimiter = ',',
          default_values_t = [1u64, 2, 3, 5, 10, 30, 100, 1000])]
    trials: Vec<u64>,
    /// Joints of the experiments (columns of summary.csv).
    #[arg(long, value_name = "N", default_value = "2")]
    joints: usize,
}

fn named_dir(text: &str) -> Result<(String, PathBuf), String> {
    match text.split_once('=') {
        Some((name, dir)) if !name.is_empty() && !dir.is_empty() => {
            Ok((name.to_owned(), PathBuf::from(dir)))
        }
        _ => Err(format!("`{text}` is not NAME=DIR")),
    }
}

/// The median of error_l1 over trials `trial − 1 ..= trial + 1` that `rows` has, if it has
/// `trial`.
pub fn median_around(rows: &[SummaryRow], trial: u64) -> Option<f64> {
    let index = rows.iter().position(|r| r.trial == trial)?;
    let mut window: Vec<f64> = rows[index.saturating_sub(1)..(index + 2).min(rows.len())]
        .iter()
        .map(|r| r.error_l1)
        .collect();
    window.sort_by(f64::total_cmp);
    Some(window[window.len() / 2])
}

/// Prints the table and writes the plot.
pub fn run(args: &CompareArgs) -> anyhow::Result<()> {
    let mut all = Vec::new();
    for (name, dir) in &args.runs {
        let path = dir.join("summary.csv");
        let rows =
            read_summary(&path, args.joints).with_context(|| format!("experiment `{name}`"))?;
        all.push((name.as_str(), rows));
    }
    print!("{:>32}", "trial (median of 3)");
    for t in &args.trials {
        print!("  {t:>9}");
    }
    println!();
    for (name, rows) in &all {
        print!("{name:>32}");
        for &t in &args.trials {
            match median_around(rows, t) {
                Some(v) => print!("  {v:>9.2e}"),
                None => print!("  {:>9}", "-"),
            }
        }
        println!();
    }
    if let Some(plot) = &args.plot {
        let series: Vec<(&str, &[SummaryRow])> =
            all.iter().map(|(n, r)| (*n, r.as_slice())).collect();
        plot_error_vs_trial_compared(plot, &series, &args.title).map_err(anyhow::Error::msg)?;
        println!("plot in {}", plot.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_spike_is_judged_by_the_median_of_its_neighbours() {
        let rows: Vec<SummaryRow> = [1.0, 0.1, 5.0, 0.01]
            .iter()
            .enumerate()
            .map(|(i, &e)| SummaryRow {
                trial: i as u64 + 1,
                error_l1: e,
                error_max: e,
                measured: None,
                parameters: Vec::new(),
                error_rms: vec![e, e],
            })
            .collect();
        assert_eq!(median_around(&rows, 3), Some(0.1));
        assert_eq!(
            median_around(&rows, 1),
            Some(1.0),
            "median of trials 1 and 2: upper"
        );
        assert_eq!(median_around(&rows, 4), Some(5.0));
        assert_eq!(median_around(&rows, 9), None);
        assert!(named_dir("pd").is_err() && named_dir("pd=results/x").is_ok());
    }
}
