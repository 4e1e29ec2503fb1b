//! What the rows share: the figure files the benchmarks write, medians and pair ratios, the
//! verdicts against the targets and the table's lines.

use anyhow::{Context, Result};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// `key value...` figures of one file.
pub(super) struct Figures {
    file: PathBuf,
    values: HashMap<String, Vec<f64>>,
}

impl Figures {
    /// Reads `file`; errors name the file and the line.
    pub(super) fn read(file: &Path) -> Result<Self> {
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
    pub(super) fn get(&self, key: &str) -> Result<f64> {
        self.all(key)?
            .first()
            .copied()
            .with_context(|| format!("{}: figure `{key}` has no number", self.file.display()))
    }

    /// All numbers of `key`.
    pub(super) fn all(&self, key: &str) -> Result<&[f64]> {
        self.values
            .get(key)
            .map(Vec::as_slice)
            .with_context(|| format!("{} has no figure `{key}`", self.file.display()))
    }
}

/// The ratios `a[i] / b[i]` of measurements taken in pairs.
pub(super) fn pair_ratios(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x / y).collect()
}

/// The median of `values` (not empty).
pub(super) fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}

/// The CPU model from /proc/cpuinfo.
pub(super) fn cpu_model() -> String {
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
pub(super) fn verdict(ratio: f64, target: f64, at_most: bool) -> &'static str {
    if (at_most && ratio <= target) || (!at_most && ratio >= target) {
        "met"
    } else {
        "MISSED"
    }
}

/// Appends one line of the table.
pub(super) fn row(
    t: &mut String,
    what: &str,
    a: String,
    b: String,
    ratio: f64,
    target: &str,
    verdict: &str,
) {
    let _ = writeln!(
        t,
        "{what:<58} {a:>13} {b:>13} {ratio:>9.3} {target:>8} {verdict}"
    );
}

/// The pair ratios as the table's notes list them.
pub(super) fn listed(ratios: &[f64]) -> String {
    ratios
        .iter()
        .map(|r| format!("{r:.3}"))
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::util::testutil::Scratch;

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
