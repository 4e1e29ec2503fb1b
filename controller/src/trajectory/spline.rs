//! Interpolating cubic spline with not-a-knot end conditions, evaluated with its first and
//! second derivatives.

use crate::error::{ControllerError, Result};

/// The C² cubic spline s through the points (x_i, y_i), i = 0..n−1 (n ≥ 4, x strictly
/// increasing), with not-a-knot end conditions (s‴ continuous at x_1 and x_{n−2}, as
/// MATLAB's `spline` and SciPy's `CubicSpline` default).
///
/// For data sampled from a smooth f with largest spacing Δ, |f⁽ʳ⁾ − s⁽ʳ⁾| ≤ C_r Δ^{4−r}
/// max|f⁗|: in the interior C = (5/384, 1/24, 3/8) for r = 0, 1, 2 (the Hall–Meyer bounds);
/// within three knots of an end the not-a-knot spline is close to the cubic through the
/// four end knots and C grows to about (1/24, 1/4, 11/12) (measured ≈ 0.028, 0.18, 0.70).
/// The spline interpolates: noise in y is not smoothed and is amplified ~1/Δ in s′ and
/// ~1/Δ² in s″.
#[derive(Debug, Clone, PartialEq)]
pub struct CubicSpline {
    x: Vec<f64>,
    y: Vec<f64>,
    /// Second derivatives s″(x_i).
    m: Vec<f64>,
}

impl CubicSpline {
    /// The spline through (x_i, y_i). Errors unless the lengths agree, n ≥ 4, all values are
    /// finite and x increases strictly, and if the spline overflows: a slope, a second
    /// derivative s″(x_i) or its terms s″ h and s″ h² over an interval h is not finite (the
    /// values change too fast for the spacing of x).
    pub fn new(x: Vec<f64>, y: Vec<f64>) -> Result<Self> {
        let invalid = |name: &str, value: String, reason: &str| {
            Err(ControllerError::InvalidParameter {
                name: name.into(),
                value,
                reason: reason.into(),
            })
        };
        let n = x.len();
        if y.len() != n {
            return invalid(
                "y",
                format!("{} values", y.len()),
                "must have as many values as x",
            );
        }
        if n < 4 {
            return invalid(
                "x",
                format!("{n} points"),
                "a not-a-knot cubic spline needs at least 4",
            );
        }
        if let Some(i) = (0..n).find(|&i| !x[i].is_finite() || !y[i].is_finite()) {
            return invalid(
                &format!("point {i}"),
                format!("({:?}, {:?})", x[i], y[i]),
                "must be finite",
            );
        }
        if let Some(i) = (1..n).find(|&i| x[i] <= x[i - 1]) {
            return invalid(
                &format!("x[{i}]"),
                x[i].to_string(),
                "x must increase strictly",
            );
        }
        let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
        let d: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
        // Tridiagonal system for M_1..M_{n-2}; M_0 and M_{n-1} eliminated with the
        // not-a-knot conditions M_0 = (1 + r_0) M_1 − r_0 M_2, r_0 = h_0/h_1, and
        // M_{n-1} = (1 + r_1) M_{n-2} − r_1 M_{n-3}, r_1 = h_{n-2}/h_{n-3}.
        let rows = n - 2;
        let mut sub = vec![0.0; rows];
        let mut diag = vec![0.0; rows];
        let mut sup = vec![0.0; rows];
        let mut rhs = vec![0.0; rows];
        for r in 0..rows {
            let i = r + 1;
            sub[r] = h[i - 1];
            diag[r] = 2.0 * (h[i - 1] + h[i]);
            sup[r] = h[i];
            rhs[r] = 6.0 * (d[i] - d[i - 1]);
        }
        let r0 = h[0] / h[1];
        diag[0] += h[0] * (1.0 + r0);
        sup[0] -= h[0] * r0;
        let r1 = h[n - 2] / h[n - 3];
        diag[rows - 1] += h[n - 2] * (1.0 + r1);
        sub[rows - 1] -= h[n - 2] * r1;
        // Thomas algorithm (the reduced system is diagonally dominant).
        for r in 1..rows {
            let w = sub[r] / diag[r - 1];
            diag[r] -= w * sup[r - 1];
            rhs[r] -= w * rhs[r - 1];
        }
        let mut inner = vec![0.0; rows];
        inner[rows - 1] = rhs[rows - 1] / diag[rows - 1];
        for r in (0..rows - 1).rev() {
            inner[r] = (rhs[r] - sup[r] * inner[r + 1]) / diag[r];
        }
        let mut m = Vec::with_capacity(n);
        m.push((1.0 + r0) * inner[0] - r0 * inner[1]);
        m.extend_from_slice(&inner);
        m.push((1.0 + r1) * inner[rows - 1] - r1 * inner[rows - 2]);
        let overflow = (0..n).find(|&i| {
            // The longer of the intervals that meet at x_i (both use s″(x_i)).
            let interval = h[i.min(n - 2)].max(h[i.saturating_sub(1)]);
            let terms = [m[i], m[i] * interval, m[i] * interval * interval];
            !terms.iter().all(|v| v.is_finite()) || (i < n - 1 && !d[i].is_finite())
        });
        if let Some(i) = overflow {
            return invalid(
                &format!("point {i}"),
                format!("({:?}, {:?})", x[i], y[i]),
                "the spline overflows there: the values change too fast for the spacing of x",
            );
        }
        Ok(Self { x, y, m })
    }

    /// The knots x_i.
    pub fn knots(&self) -> &[f64] {
        &self.x
    }

    /// (s(t), s′(t), s″(t)). Outside [x_0, x_{n−1}] the end cubics are extrapolated.
    pub fn eval(&self, t: f64) -> (f64, f64, f64) {
        let last = self.x.len() - 2;
        let i = self
            .x
            .partition_point(|&xi| xi <= t)
            .saturating_sub(1)
            .min(last);
        let hi = self.x[i + 1] - self.x[i];
        let a = (self.x[i + 1] - t) / hi;
        let b = (t - self.x[i]) / hi;
        let (mi, mj) = (self.m[i], self.m[i + 1]);
        let (yi, yj) = (self.y[i], self.y[i + 1]);
        let s = a * yi + b * yj + ((a * a * a - a) * mi + (b * b * b - b) * mj) * hi * hi / 6.0;
        let ds = (yj - yi) / hi - (3.0 * a * a - 1.0) / 6.0 * hi * mi
            + (3.0 * b * b - 1.0) / 6.0 * hi * mj;
        let dds = a * mi + b * mj;
        (s, ds, dds)
    }
}
