//! The sweep design: resolved parameter axes ([`Axis`]), grid or Monte Carlo ([`Design`]),
//! and the values of parameter set i, computed from i alone.

use crate::prng::SplitMix64;
use crate::spec::{ParamSpec, ParamValues, SweepError};
use serde::{Deserialize, Serialize};

/// How parameter sets are formed (see the [module docs](super)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Design {
    /// The cartesian product of the parameters' values, the first parameter slowest.
    Grid,
    /// `samples` sets drawn with [`SplitMix64`] seeded with `seed`.
    MonteCarlo {
        /// Number of sets.
        samples: u64,
        /// Seed of the generator.
        seed: u64,
    },
}

/// The values one parameter takes, resolved to absolute numbers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    /// Discrete values (a constant is one value): a grid axis, or drawn with equal
    /// probability.
    Values(Vec<f64>),
    /// Uniform in [lo, hi) (Monte Carlo only).
    Uniform {
        /// Lower bound.
        lo: f64,
        /// Upper bound (exclusive).
        hi: f64,
    },
}

/// One swept parameter: name and resolved values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweptParam {
    /// The parameter name.
    pub name: String,
    /// Its values.
    pub axis: Axis,
}

impl SweptParam {
    /// Resolves `spec` for `design`; `default` gives the base of a relative range. Errors
    /// name the specification and say which form fits the design.
    pub fn resolve(
        spec: &ParamSpec,
        design: Design,
        default: impl FnOnce() -> Result<f64, String>,
    ) -> Result<Self, SweepError> {
        let grid = design == Design::Grid;
        let points = match &spec.values {
            ParamValues::Grid { points, .. } => Some(*points),
            ParamValues::Relative { points, .. } => *points,
            _ => None,
        };
        if points.is_some_and(|n| n as u64 > MAX_SETS) {
            return Err(spec.error(format!(
                "more grid points than the limit of {MAX_SETS} parameter sets of a sweep"
            )));
        }
        let axis = match &spec.values {
            ParamValues::Constant(v) => Axis::Values(vec![*v]),
            ParamValues::List(values) => Axis::Values(values.clone()),
            ParamValues::Grid { lo, hi, points } => {
                if !grid {
                    return Err(spec
                        .error("a point count :N belongs to a grid; with --samples write LO..HI"));
                }
                Axis::Values(spaced(*lo, *hi, *points))
            }
            ParamValues::Range { lo, hi } => {
                if grid {
                    return Err(spec.error(
                        "a grid needs a point count (LO..HI:N), or use --samples for a \
                         Monte Carlo sweep",
                    ));
                }
                Axis::Uniform { lo: *lo, hi: *hi }
            }
            ParamValues::Relative { percent, points } => {
                if grid != points.is_some() {
                    return Err(spec.error(if grid {
                        "a grid needs a point count (±P%:N), or use --samples"
                    } else {
                        "a point count :N belongs to a grid; with --samples write ±P%"
                    }));
                }
                let base = default().map_err(|reason| spec.error(reason))?;
                let (a, b) = (
                    base * (1.0 - percent / 100.0),
                    base * (1.0 + percent / 100.0),
                );
                let (lo, hi) = (a.min(b), a.max(b));
                if lo >= hi {
                    return Err(spec.error(format!("±{percent}% of {base} is an empty range")));
                }
                match points {
                    Some(n) => Axis::Values(spaced(lo, hi, *n)),
                    None => Axis::Uniform { lo, hi },
                }
            }
        };
        Ok(Self {
            name: spec.name.clone(),
            axis,
        })
    }
}

/// `n` ≥ 2 equally spaced values from `lo` to `hi`, both exact.
fn spaced(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|m| {
            let t = m as f64 / (n - 1) as f64;
            lo * (1.0 - t) + hi * t
        })
        .collect()
}

/// The most parameter sets a sweep may have, checked before anything is allocated for them.
pub const MAX_SETS: u64 = 10_000_000;

/// Number of parameter sets of `design` over `params`; errors for an empty design, more
/// sets than [`MAX_SETS`], and axes that do not fit the design (no values, or a uniform range
/// in a grid — only a hand-made spec has those), so that [`set_values`] can compute every
/// set below the count.
pub fn set_count(params: &[SweptParam], design: Design) -> Result<u64, SweepError> {
    let invalid = |p: &SweptParam, reason: &str| SweepError::Option {
        option: format!("--param {}", p.name),
        reason: reason.into(),
    };
    for p in params {
        match &p.axis {
            Axis::Values(v) if v.is_empty() => {
                return Err(invalid(p, "the parameter has no values"))
            }
            Axis::Uniform { .. } if design == Design::Grid => {
                return Err(invalid(p, "a uniform range cannot be a grid axis"))
            }
            _ => {}
        }
    }
    match design {
        Design::MonteCarlo { samples: 0, .. } => Err(SweepError::Option {
            option: "--samples 0".into(),
            reason: "a Monte Carlo sweep needs at least 1 sample".into(),
        }),
        Design::MonteCarlo { samples, .. } if samples > MAX_SETS => Err(SweepError::Option {
            option: format!("--samples {samples}"),
            reason: format!("more than the limit of {MAX_SETS} parameter sets of a sweep"),
        }),
        Design::MonteCarlo { samples, .. } => Ok(samples),
        Design::Grid => params.iter().try_fold(1u64, |count, p| {
            let len = match &p.axis {
                Axis::Values(v) => v.len() as u64,
                Axis::Uniform { .. } => 1, // refused above
            };
            count
                .checked_mul(len)
                .filter(|&n| n <= MAX_SETS)
                .ok_or_else(|| SweepError::Option {
                    option: format!("--param {}", p.name),
                    reason: format!(
                        "the grid has more than the limit of {MAX_SETS} parameter sets of a sweep"
                    ),
                })
        }),
    }
}

/// The values of set `index` (< [`set_count`]), one per parameter in order.
pub fn set_values(params: &[SweptParam], design: Design, index: u64) -> Vec<f64> {
    match design {
        Design::Grid => {
            // Mixed-radix digits of the index, the last parameter fastest.
            let mut rest = index;
            let mut values = vec![0.0; params.len()];
            for (p, out) in params.iter().zip(&mut values).rev() {
                let Axis::Values(v) = &p.axis else {
                    unreachable!("grids are resolved to values")
                };
                let len = v.len() as u64;
                *out = v[(rest % len) as usize];
                rest /= len;
            }
            values
        }
        Design::MonteCarlo { seed, .. } => {
            let rng = SplitMix64::new(seed);
            let first = index.wrapping_mul(params.len() as u64);
            params
                .iter()
                .enumerate()
                .map(|(j, p)| {
                    let u = rng.nth_unit(first.wrapping_add(j as u64));
                    match &p.axis {
                        Axis::Uniform { lo, hi } => lo + (hi - lo) * u,
                        Axis::Values(v) => v[((u * v.len() as f64) as usize).min(v.len() - 1)],
                    }
                })
                .collect()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn param(text: &str, design: Design) -> Result<SweptParam, SweepError> {
        SweptParam::resolve(&text.parse().unwrap(), design, || Ok(2.0))
    }

    #[test]
    fn grid_is_the_cartesian_product_first_parameter_slowest() {
        let params = [
            param("a=1..3:3", Design::Grid).unwrap(),
            param("b=10,20", Design::Grid).unwrap(),
            param("c=7", Design::Grid).unwrap(),
        ];
        assert_eq!(set_count(&params, Design::Grid).unwrap(), 6);
        let sets: Vec<_> = (0..6)
            .map(|i| set_values(&params, Design::Grid, i))
            .collect();
        let expected = [
            [1.0, 10.0, 7.0],
            [1.0, 20.0, 7.0],
            [2.0, 10.0, 7.0],
            [2.0, 20.0, 7.0],
            [3.0, 10.0, 7.0],
            [3.0, 20.0, 7.0],
        ];
        assert_eq!(sets, expected);
    }

    #[test]
    fn spaced_values_hit_both_ends_exactly() {
        let v = spaced(0.1, 0.7, 7);
        assert_eq!((v[0], v[6]), (0.1, 0.7));
        for (m, x) in v.iter().enumerate() {
            assert!((x - (0.1 + 0.1 * m as f64)).abs() < 1e-15, "{v:?}");
        }
    }

    #[test]
    fn relative_ranges_are_taken_around_the_default() {
        let p = param(
            "x=±30%",
            Design::MonteCarlo {
                samples: 1,
                seed: 0,
            },
        )
        .unwrap();
        let Axis::Uniform { lo, hi } = p.axis else {
            panic!()
        };
        assert!((lo - 1.4).abs() < 1e-15 && (hi - 2.6).abs() < 1e-15);
        let p = param("x=±50%:3", Design::Grid).unwrap();
        assert_eq!(p.axis, Axis::Values(vec![1.0, 2.0, 3.0]));
        let zero = SweptParam::resolve(&"x=±5%".parse().unwrap(), Design::Grid, || Ok(0.0));
        assert!(zero.is_err());
    }

    #[test]
    fn monte_carlo_draws_follow_splitmix64_in_documented_order() {
        let design = Design::MonteCarlo {
            samples: 50,
            seed: 9,
        };
        let params = [
            param("a=-1..3", design).unwrap(),
            param("b=5", design).unwrap(),
            param("c=1,2,3,4", design).unwrap(),
        ];
        let rng = SplitMix64::new(9);
        let mut seen = [false; 4];
        for i in 0..50u64 {
            let v = set_values(&params, design, i);
            let u = |j: u64| rng.nth_unit(3 * i + j);
            assert_eq!(v[0], -1.0 + 4.0 * u(0));
            assert!((-1.0..3.0).contains(&v[0]));
            assert_eq!(v[1], 5.0);
            assert_eq!(v[2], [1.0, 2.0, 3.0, 4.0][(u(2) * 4.0) as usize]);
            seen[v[2] as usize - 1] = true;
        }
        assert_eq!(
            seen, [true; 4],
            "50 draws from 4 values miss one with p < 1e-5"
        );
    }

    #[test]
    fn forms_that_do_not_fit_the_design_are_rejected() {
        let mc = Design::MonteCarlo {
            samples: 3,
            seed: 1,
        };
        for (text, design, want) in [
            ("a=1..2", Design::Grid, "needs a point count (LO..HI:N)"),
            ("a=1..2:3", mc, "with --samples write LO..HI"),
            ("a=±3%", Design::Grid, "(±P%:N)"),
            ("a=±3%:3", mc, "with --samples write ±P%"),
        ] {
            let err = param(text, design).unwrap_err().to_string();
            assert!(err.contains(want) && err.contains(text), "{err}");
        }
        let err = set_count(
            &[],
            Design::MonteCarlo {
                samples: 0,
                seed: 1,
            },
        )
        .unwrap_err();
        assert!(err.to_string().contains("--samples 0"), "{err}");
        // Axes only a hand-made spec can have are refused rather than indexed.
        let uniform = param("a=1..2", mc).unwrap();
        let err = set_count(&[uniform], Design::Grid).unwrap_err();
        assert!(err.to_string().contains("cannot be a grid axis"), "{err}");
        let empty = SweptParam {
            name: "a".into(),
            axis: Axis::Values(vec![]),
        };
        let err = set_count(&[empty], mc).unwrap_err();
        assert!(err.to_string().contains("has no values"), "{err}");
    }

    #[test]
    fn sweep_sizes_over_the_limit_are_refused_before_any_allocation() {
        // A grid of 10^18 sets from six axes of 1000 points each.
        let axes: Vec<SweptParam> = (0..6)
            .map(|i| param(&format!("p{i}=1..2:1000"), Design::Grid).unwrap())
            .collect();
        let err = set_count(&axes, Design::Grid).unwrap_err().to_string();
        assert!(
            err.contains("more than the limit of 10000000 parameter sets"),
            "{err}"
        );
        assert_eq!(set_count(&axes[..2], Design::Grid).unwrap(), 1_000_000);
        // One axis of 10^12 points is refused before its values are allocated.
        let err = param("a=1..2:1000000000000", Design::Grid)
            .unwrap_err()
            .to_string();
        assert!(err.contains("limit of 10000000"), "{err}");
        let samples = Design::MonteCarlo {
            samples: 1_000_000_000_000,
            seed: 1,
        };
        let uniform = param("a=1..2", samples).unwrap();
        let err = set_count(&[uniform], samples).unwrap_err().to_string();
        assert!(
            err.contains("--samples 1000000000000") && err.contains("limit of 10000000"),
            "{err}"
        );
    }
}
