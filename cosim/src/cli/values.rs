//! Value parsers for numeric options, rejecting NaN, infinities and out-of-range values with
//! a message naming the value.

/// A finite number > 0 (step sizes, cut-off frequencies).
pub fn positive(text: &str) -> Result<f64, String> {
    let v = finite(text)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(format!("`{text}` must be greater than zero"))
    }
}

/// A finite number ≥ 0 (intervals).
pub fn non_negative(text: &str) -> Result<f64, String> {
    let v = finite(text)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(format!("`{text}` must not be negative"))
    }
}

/// A finite number.
pub fn finite(text: &str) -> Result<f64, String> {
    let v: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("`{text}` is not a finite number"))
    }
}

/// A whole number ≥ 1 (trial counts).
pub fn at_least_one(text: &str) -> Result<u64, String> {
    let v: u64 = text.trim().parse().map_err(|e: std::num::ParseIntError| {
        if *e.kind() == std::num::IntErrorKind::PosOverflow {
            format!("`{text}` is too large (at most {})", u64::MAX)
        } else {
            format!("`{text}` is not a whole number")
        }
    })?;
    if v >= 1 {
        Ok(v)
    } else {
        Err(format!("`{text}` must be at least 1"))
    }
}

/// A `NAME=VALUE` pair with a non-empty name and a finite value (learning-law parameters).
pub fn law_param(text: &str) -> Result<(String, f64), String> {
    match text.split_once('=') {
        Some((name, value)) if !name.trim().is_empty() => {
            Ok((name.trim().to_owned(), finite(value)?))
        }
        _ => Err(format!("`{text}` is not NAME=VALUE")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_nan_infinity_zero_and_negative() {
        assert_eq!(positive("1e-3"), Ok(1e-3));
        for bad in ["0", "-1e-3", "NaN", "inf", "x", ""] {
            let err = positive(bad).unwrap_err();
            assert!(err.contains(&format!("`{bad}`")), "{err}");
        }
        assert_eq!(finite("-2.5"), Ok(-2.5));
        assert_eq!(non_negative("0"), Ok(0.0));
        assert!(non_negative("-1e-9")
            .unwrap_err()
            .contains("must not be negative"));
        assert!(non_negative("inf").is_err() && non_negative("NaN").is_err());
        assert_eq!(at_least_one("400"), Ok(400));
        assert!(at_least_one("0").is_err() && at_least_one("-1").is_err());
        assert_eq!(
            at_least_one("99999999999999999999"),
            Err("`99999999999999999999` is too large (at most 18446744073709551615)".into())
        );
        assert!(at_least_one("1.5")
            .unwrap_err()
            .contains("not a whole number"));
        assert_eq!(law_param(" gamma =0.25"), Ok(("gamma".into(), 0.25)));
        for bad in ["gamma", "=1", "gamma=NaN", "gamma=x"] {
            assert!(law_param(bad).is_err(), "{bad}");
        }
    }
}
