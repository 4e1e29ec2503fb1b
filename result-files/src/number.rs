//! Number formatting for CSV files: the shortest text that reads back to the same double,
//! laid out as Python's `repr` (what FMPy 0.3.32's `write_csv` writes, through `str()` of a
//! numpy float64), C's `%.<P>g` (older FMPy versions, through `numpy.savetxt(fmt="%g")`, and
//! `--digits`), and Rust's shortest round-trip form for the project's own files that are
//! read back.

use std::fmt::Write;

/// Appends `value` formatted like C's `printf("%.<significant>g", value)`.
///
/// `%g` uses scientific notation when the decimal exponent X of the rounded value is below −4
/// or at least the precision P, fixed notation with P − 1 − X decimals otherwise, and then
/// removes trailing zeros and a trailing decimal point. The exponent has a sign and at least
/// two digits (`1e-05`). Non-finite values print as `inf`, `-inf` and `nan` (numpy's
/// spelling). `significant` = 0 is treated as 1, as C does.
pub fn push_g(out: &mut String, value: f64, significant: usize) {
    if push_non_finite(out, value) {
        return;
    }
    let p = significant.max(1);
    // Rust rounds `{:e}` exactly (like glibc), so the exponent of the rounded value is the
    // one `%g` decides with.
    let sci = format!("{:.*e}", p - 1, value);
    let (mantissa, exp) = sci.split_once('e').expect("`{:e}` always has an exponent");
    let x: i64 = exp.parse().expect("`{:e}` exponent is an integer");
    if x < -4 || x >= p as i64 {
        out.push_str(strip_zeros(mantissa));
        let sign = if x < 0 { '-' } else { '+' };
        // `write!` into a String cannot fail.
        let _ = write!(out, "e{sign}{:02}", x.unsigned_abs());
    } else {
        let decimals = (p as i64 - 1 - x) as usize;
        out.push_str(strip_zeros(&format!("{value:.decimals$}")));
    }
}

/// `value` formatted like C's `%.<significant>g` (see [`push_g`]).
pub fn format_g(value: f64, significant: usize) -> String {
    let mut s = String::new();
    push_g(&mut s, value, significant);
    s
}

/// Appends the shortest decimal text that reads back to the same double, laid out as
/// Python's `repr(float)` and numpy's `str(float64)`, so as FMPy 0.3.32 writes a Real:
/// scientific notation when the decimal exponent X is below −4 or at least 16 (`1e-05`,
/// `1.5e+16`: mantissa without a trailing `.0`, exponent signed with at least two digits),
/// else positional with at least one decimal (`0.0001`, `100.0`, `-0.0`); `inf`, `-inf`,
/// `nan`.
pub fn push_shortest(out: &mut String, value: f64) {
    if push_non_finite(out, value) {
        return;
    }
    // Rust's `{:e}` without a precision prints the shortest digits that round-trip.
    let sci = format!("{value:e}");
    let (mantissa, exp) = sci.split_once('e').expect("`{:e}` always has an exponent");
    let x: i32 = exp.parse().expect("`{:e}` exponent is an integer");
    let (sign, mantissa) = match mantissa.strip_prefix('-') {
        Some(rest) => ("-", rest),
        None => ("", mantissa),
    };
    let digits: String = mantissa.chars().filter(|c| *c != '.').collect();
    out.push_str(sign);
    if !(-4..16).contains(&x) {
        out.push_str(&digits[..1]);
        if digits.len() > 1 {
            out.push('.');
            out.push_str(&digits[1..]);
        }
        let exp_sign = if x < 0 { '-' } else { '+' };
        let _ = write!(out, "e{exp_sign}{:02}", x.unsigned_abs());
    } else if x >= 0 {
        let int_len = x as usize + 1;
        if digits.len() <= int_len {
            out.push_str(&digits);
            out.extend(std::iter::repeat_n('0', int_len - digits.len()));
            out.push_str(".0");
        } else {
            out.push_str(&digits[..int_len]);
            out.push('.');
            out.push_str(&digits[int_len..]);
        }
    } else {
        out.push_str("0.");
        out.extend(std::iter::repeat_n('0', (-x - 1) as usize));
        out.push_str(&digits);
    }
}

/// `value` as [`push_shortest`] writes it.
pub fn format_shortest(value: f64) -> String {
    let mut s = String::new();
    push_shortest(&mut s, value);
    s
}

/// Appends the shortest decimal form of `value` that parses back to the same bits (Rust's
/// `{:?}`, e.g. `0.25`, `1e-7`), for the project's own files that are read back by
/// programs (summaries, trial records, sweep tables).
pub fn push_exact(out: &mut String, value: f64) {
    let _ = write!(out, "{value:?}");
}

/// Appends `inf`, `-inf` or `nan` (numpy's and C's spelling) for a non-finite `value` and
/// returns whether it did.
fn push_non_finite(out: &mut String, value: f64) -> bool {
    if value.is_nan() {
        out.push_str("nan");
    } else if value.is_infinite() {
        out.push_str(if value > 0.0 { "inf" } else { "-inf" });
    } else {
        return false;
    }
    true
}

/// Removes trailing fractional zeros and then a trailing decimal point.
fn strip_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Expected strings are what glibc's printf("%g") prints for these values.
    #[test]
    fn matches_c_percent_g() {
        let cases: &[(f64, &str)] = &[
            (0.0, "0"),
            (-0.0, "-0"),
            (1.0, "1"),
            (0.001, "0.001"),
            (0.0001, "0.0001"),
            (0.00001, "1e-05"),
            (123456.0, "123456"),
            (1234567.0, "1.23457e+06"),
            (999999.5, "1e+06"),
            (0.1 + 0.2, "0.3"),
            (-2.5e-7, "-2.5e-07"),
            (1.234_564_9, "1.23456"),
            (1e100, "1e+100"),
            (-1.0 / 3.0, "-0.333333"),
            (100.0, "100"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
            (f64::NAN, "nan"),
        ];
        for &(v, want) in cases {
            assert_eq!(format_g(v, 6), want, "value {v:e}");
        }
    }

    #[test]
    fn precision_is_significant_digits() {
        assert_eq!(format_g(std::f64::consts::PI, 3), "3.14");
        assert_eq!(format_g(std::f64::consts::PI, 17), "3.1415926535897931");
        assert_eq!(format_g(0.5, 0), "0.5");
        assert_eq!(format_g(15.0, 1), "2e+01");
    }

    /// Expected strings are Python's `repr` of the same doubles (numpy's `str(float64)`
    /// prints the same for every one of 600 000 random doubles, checked in the venv).
    #[test]
    fn shortest_matches_python_repr() {
        let cases: &[(f64, &str)] = &[
            (0.0, "0.0"),
            (-0.0, "-0.0"),
            (1.0, "1.0"),
            (100.0, "100.0"),
            (0.1 + 0.2, "0.30000000000000004"),
            (1.849_547_157_875_047_8, "1.8495471578750478"),
            (1e-4, "0.0001"),
            (1.5e-4, "0.00015"),
            (1e-5, "1e-05"),
            (-2.5e-7, "-2.5e-07"),
            (9_999_999_999_999_998.0, "9999999999999998.0"),
            (1e16, "1e+16"),
            (1.5e16, "1.5e+16"),
            (123_456_789_012_345_680.0, "1.2345678901234568e+17"),
            (1e100, "1e+100"),
            (1e-100, "1e-100"),
            (5e-324, "5e-324"),
            (f64::MAX, "1.7976931348623157e+308"),
            (12345.678, "12345.678"),
            (-1.0 / 3.0, "-0.3333333333333333"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
            (f64::NAN, "nan"),
        ];
        for &(v, want) in cases {
            assert_eq!(format_shortest(v), want, "value {v:e}");
        }
    }

    #[test]
    fn shortest_round_trips_every_bit() {
        // A fixed xorshift sequence of bit patterns, skipping NaNs.
        let mut bits: u64 = 0x9e37_79b9_7f4a_7c15;
        for _ in 0..100_000 {
            bits ^= bits << 13;
            bits ^= bits >> 7;
            bits ^= bits << 17;
            let v = f64::from_bits(bits);
            if v.is_nan() {
                continue;
            }
            let s = format_shortest(v);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{s}");
        }
    }

    #[test]
    fn exact_form_round_trips() {
        for v in [0.1, 1e-7, 2.0f64.sqrt(), -123456789.125, 5e-324] {
            let mut s = String::new();
            push_exact(&mut s, v);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{s}");
        }
    }
}
