//! Finding non-finite values in simulation results, so that NaN or ±inf is reported
//! (variable and time) instead of being written as if it were a result.

use std::fmt;

/// The first non-finite value in a set of result rows, and how many there are in all.
#[derive(Debug, Clone, PartialEq)]
pub struct NonFinite {
    /// The variable (column name) of the first non-finite value.
    pub variable: String,
    /// The time of its row.
    pub time: f64,
    /// The value (NaN, inf or -inf).
    pub value: f64,
    /// How many values of all rows are not finite.
    pub count: usize,
}

impl fmt::Display for NonFinite {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "non-finite output {} = {} at t = {} ({} non-finite value{} in all)",
            self.variable,
            self.value,
            self.time,
            self.count,
            if self.count == 1 { "" } else { "s" }
        )?;
        if self.value.is_nan() {
            // The master's output buffers start as NaN: an FMU that returns fmi2OK from
            // fmi2GetReal without writing the value shows up here.
            write!(
                f,
                "; NaN is also what the master reads when the FMU returns fmi2OK from \
                 fmi2GetReal without writing the value"
            )?;
        }
        Ok(())
    }
}

/// The first non-finite value of `rows` (`[t, y_1, …]`, `names[i + 1]` naming `y_i`) in row
/// order, or `None` if all are finite.
pub fn first_non_finite(names: &[String], rows: &[Vec<f64>]) -> Option<NonFinite> {
    let mut scan = NonFiniteScan::default();
    for row in rows {
        scan.push(names, row);
    }
    scan.first()
}

/// [`first_non_finite`] over rows seen one at a time (a simulation streamed to disk, whose
/// rows are not kept).
#[derive(Debug, Default)]
pub struct NonFiniteScan {
    found: Option<NonFinite>,
}

impl NonFiniteScan {
    /// Looks at `row` (`[t, y_1, …]`, `names[i + 1]` naming `y_i`).
    pub fn push(&mut self, names: &[String], row: &[f64]) {
        for (i, &value) in row.iter().enumerate().skip(1) {
            if value.is_finite() {
                continue;
            }
            match &mut self.found {
                Some(first) => first.count += 1,
                None => {
                    self.found = Some(NonFinite {
                        variable: names
                            .get(i)
                            .cloned()
                            .unwrap_or_else(|| format!("column {i}")),
                        time: row[0],
                        value,
                        count: 1,
                    })
                }
            }
        }
    }

    /// The first non-finite value of the rows seen, with the count of all.
    pub fn first(self) -> Option<NonFinite> {
        self.found
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_non_finite_value_is_named_and_all_are_counted() {
        let names = ["time", "a", "b"].map(String::from);
        let rows = vec![
            vec![0.0, 1.0, 2.0],
            vec![0.1, 1.0, f64::INFINITY],
            vec![0.2, f64::NAN, f64::NEG_INFINITY],
        ];
        let found = first_non_finite(&names, &rows).unwrap();
        assert_eq!(
            (found.variable.as_str(), found.time, found.count),
            ("b", 0.1, 3)
        );
        assert_eq!(first_non_finite(&names, &rows[..1]), None);
    }
}
