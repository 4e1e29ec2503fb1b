//! The `NAME=VALUES` syntax of a swept parameter ([`ParamSpec`]) and the sweep's error type
//! ([`SweepError`]).

use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;

/// Why a sweep could not be set up, run, written or merged. Messages name the parameter,
/// option, file and line concerned.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A `--param` specification is malformed or does not fit the FMU or the controller.
    #[error("invalid --param `{spec}`: {reason}")]
    Spec {
        /// The specification as given.
        spec: String,
        /// What is wrong.
        reason: String,
    },
    /// The design or another option is invalid (e.g. `--samples 0`).
    #[error("invalid sweep option {option}: {reason}")]
    Option {
        /// The option and its value, e.g. `--samples 0`.
        option: String,
        /// What is wrong.
        reason: String,
    },
    /// A results file is missing or malformed.
    #[error("{}: {reason}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// What is wrong (with the line where it applies).
        reason: String,
    },
    /// Shards that cannot be merged.
    #[error("cannot merge the shards: {0}")]
    Merge(String),
    /// Writing a results file failed.
    #[error(transparent)]
    Write(#[from] atomic_write::WriteError),
}

/// The values of a swept parameter, as written after `NAME=`.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValues {
    /// `V`: one value in every set.
    Constant(f64),
    /// `V1,V2,...`: an axis of the grid, or values drawn with equal probability.
    List(Vec<f64>),
    /// `LO..HI:N`: N ≥ 2 equally spaced values from LO to HI inclusive (grid only).
    Grid {
        /// First value.
        lo: f64,
        /// Last value.
        hi: f64,
        /// Number of values.
        points: usize,
    },
    /// `LO..HI`: uniform in [LO, HI) (Monte Carlo only).
    Range {
        /// Lower bound.
        lo: f64,
        /// Upper bound (exclusive).
        hi: f64,
    },
    /// `±P%` or `±P%:N`: the range base·(1 ∓ P/100) around the parameter's default, as a
    /// Monte Carlo range or (with `:N`) a grid axis.
    Relative {
        /// P, the half width in percent of the default.
        percent: f64,
        /// N for a grid axis.
        points: Option<usize>,
    },
}

/// One `--param NAME=VALUES` of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSpec {
    /// Parameter name (an FMU variable or an `ilc.` controller parameter).
    pub name: String,
    /// Its values.
    pub values: ParamValues,
    /// The specification as written, for messages.
    pub text: String,
}

impl ParamSpec {
    /// The error for this specification with `reason`.
    pub fn error(&self, reason: impl Into<String>) -> SweepError {
        SweepError::Spec {
            spec: self.text.clone(),
            reason: reason.into(),
        }
    }
}

impl fmt::Display for ParamSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

impl FromStr for ParamSpec {
    type Err = SweepError;

    /// Parses `NAME=VALUES` (see the [module docs](super) for the forms of VALUES).
    fn from_str(text: &str) -> Result<Self, SweepError> {
        let fail = |reason: String| SweepError::Spec {
            spec: text.to_owned(),
            reason,
        };
        let Some((name, values)) = text.split_once('=') else {
            return Err(fail("expected NAME=VALUES".into()));
        };
        let name = name.trim();
        if name.is_empty() {
            return Err(fail("the parameter name is empty".into()));
        }
        let values = parse_values(values.trim()).map_err(fail)?;
        Ok(Self {
            name: name.to_owned(),
            values,
            text: text.to_owned(),
        })
    }
}

/// Parses the part after `=`.
fn parse_values(text: &str) -> Result<ParamValues, String> {
    if text.is_empty() {
        return Err("no values after `=`".into());
    }
    if let Some(rest) = text.strip_prefix('±').or_else(|| text.strip_prefix("+-")) {
        let (percent, points) = split_points(rest)?;
        let Some(percent) = percent.trim().strip_suffix('%') else {
            return Err(format!(
                "`{text}`: a relative range is written ±P% (e.g. ±30%)"
            ));
        };
        let percent = number(percent, "P")?;
        if percent <= 0.0 {
            return Err(format!("±{percent}%: P must be greater than zero"));
        }
        return Ok(ParamValues::Relative { percent, points });
    }
    if let Some((lo, rest)) = text.split_once("..") {
        let (hi, points) = split_points(rest)?;
        let (lo, hi) = (number(lo, "LO")?, number(hi, "HI")?);
        if lo >= hi {
            return Err(format!(
                "the range {lo}..{hi} is empty: LO = {lo} must be below HI = {hi}"
            ));
        }
        return Ok(match points {
            Some(points) => ParamValues::Grid { lo, hi, points },
            None => ParamValues::Range { lo, hi },
        });
    }
    if text.contains(',') {
        let values = text
            .split(',')
            .map(|v| number(v, "value"))
            .collect::<Result<Vec<_>, _>>()?;
        return Ok(ParamValues::List(values));
    }
    Ok(ParamValues::Constant(number(text, "value")?))
}

/// Splits an optional `:N` point count off `text`; N must be at least 2.
fn split_points(text: &str) -> Result<(&str, Option<usize>), String> {
    let Some((head, n)) = text.rsplit_once(':') else {
        return Ok((text, None));
    };
    let points: usize = n
        .trim()
        .parse()
        .map_err(|_| format!("N = `{}` is not a whole number of points", n.trim()))?;
    if points < 2 {
        return Err(format!(
            "N = {points}: a range needs at least 2 points (give a single value as NAME=V)"
        ));
    }
    Ok((head, Some(points)))
}

/// A finite number; `what` names it in the error.
fn number(text: &str, what: &str) -> Result<f64, String> {
    let text = text.trim();
    let v: f64 = text
        .parse()
        .map_err(|_| format!("{what} `{text}` is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("{what} `{text}` is not a finite number"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn values(text: &str) -> ParamValues {
        text.parse::<ParamSpec>().unwrap().values
    }

    #[test]
    fn all_forms_parse() {
        assert_eq!(values("m1=6"), ParamValues::Constant(6.0));
        assert_eq!(
            values("m1 = 1, 2.5,3"),
            ParamValues::List(vec![1.0, 2.5, 3.0])
        );
        assert_eq!(
            values("joint1.fc=-1e-3..2:5"),
            ParamValues::Grid {
                lo: -1e-3,
                hi: 2.0,
                points: 5
            }
        );
        assert_eq!(
            values("ilc.kp1=100..200"),
            ParamValues::Range {
                lo: 100.0,
                hi: 200.0
            }
        );
        assert_eq!(
            values("joint2.beta1=±30%"),
            ParamValues::Relative {
                percent: 30.0,
                points: None
            }
        );
        assert_eq!(
            values("joint2.beta1=+-10%:3"),
            ParamValues::Relative {
                percent: 10.0,
                points: Some(3)
            }
        );
    }

    #[test]
    fn malformed_specs_name_the_problem() {
        for (text, want) in [
            ("m1", "expected NAME=VALUES"),
            ("=1", "name is empty"),
            ("m1=", "no values"),
            ("m1=1..0:3", "LO = 1 must be below HI = 0"),
            ("m1=2..2", "is empty"),
            ("m1=1..2:0", "N = 0: a range needs at least 2 points"),
            ("m1=1..2:1", "N = 1"),
            ("m1=1..2:x", "N = `x` is not a whole number"),
            ("m1=a..2", "LO `a` is not a number"),
            ("m1=1,,2", "value `` is not a number"),
            ("m1=1,inf", "`inf` is not a finite number"),
            ("m1=±30", "written ±P%"),
            ("m1=±0%", "P must be greater than zero"),
        ] {
            let err = text.parse::<ParamSpec>().unwrap_err().to_string();
            assert!(
                err.contains(want) && err.contains(&format!("`{text}`")),
                "{text}: {err}"
            );
        }
    }
}
