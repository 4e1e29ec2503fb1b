//! Reference trajectories: the paper's sinusoid and CSV trajectories (spline derivatives,
//! malformed input).

use controller::{ControllerError, CsvTrajectory, CubicSpline, PaperTrajectory, Trajectory};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

fn eval(traj: &dyn Trajectory, t: f64) -> [[f64; 2]; 3] {
    let (mut q, mut dq, mut ddq) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    traj.eval(t, &mut q, &mut dq, &mut ddq);
    [q, dq, ddq]
}

#[test]
fn paper_trajectory_values_and_derivatives() {
    let p = PaperTrajectory::new();
    assert_eq!((p.n_joints(), p.duration()), (2, 1.0));
    let w = 2.0 * PI;
    // Known points: start at rest at (−1, 1); fastest at t = 1/4; reversal at t = 1/2.
    let [q0, dq0, ddq0] = eval(&p, 0.0);
    assert_eq!(q0, [-1.0, 1.0]);
    assert_eq!(dq0, [0.0, 0.0]);
    assert_eq!(ddq0, [w * w, -w * w]);
    let [_, dq, _] = eval(&p, 0.25);
    assert!((dq[0] - w).abs() < 1e-12 && (dq[1] + w).abs() < 1e-12);
    let [q, dq, ddq] = eval(&p, 0.5);
    assert!((q[0] - 1.0).abs() < 1e-15 && (q[1] + 1.0).abs() < 1e-15);
    assert!(dq[0].abs() < 1e-14 && dq[1].abs() < 1e-14);
    assert!((ddq[0] + w * w).abs() < 1e-12 && (ddq[1] - w * w).abs() < 1e-12);
    // Derivatives are consistent with central differences: truncation δ²/6 max|f‴|.
    let delta = 1e-4;
    for i in 0..=20 {
        let t = i as f64 / 20.0;
        let [qm, dqm, _] = eval(&p, t - delta);
        let [qp, dqp, _] = eval(&p, t + delta);
        let [_, dq, ddq] = eval(&p, t);
        for j in 0..2 {
            let tol1 = delta * delta / 6.0 * w.powi(3) + 1e-15 / delta;
            let tol2 = delta * delta / 6.0 * w.powi(4) + 1e-14 / delta;
            assert!(
                ((qp[j] - qm[j]) / (2.0 * delta) - dq[j]).abs() <= tol1,
                "dq t={t}"
            );
            assert!(
                ((dqp[j] - dqm[j]) / (2.0 * delta) - ddq[j]).abs() <= tol2,
                "ddq t={t}"
            );
        }
    }
}

/// Truncation-error constants C_r in |f⁽ʳ⁾ − s⁽ʳ⁾| ≤ C_r Δ^{4−r} max|f⁗| (Δ the largest knot
/// spacing). Interior (≥ 3 knots from either end): the Hall & Meyer (1976) bounds for cubic
/// spline interpolation, C = (5/384, 1/24, 3/8). Near the ends the not-a-knot spline behaves
/// like the cubic through the first (last) four knots, whose error is
/// f⁗(ξ)/4! · Π(x − x_i) with Π = x(x − Δ)(x − 2Δ)(x − 3Δ): C = (max|Π|, |Π′(0)|, |Π″(0)|)/24
/// = (1/24, 6/24, 22/24).
fn spline_tolerance(r: usize, t: f64, t_end: f64, dx: f64, f4: f64) -> f64 {
    const INTERIOR: [f64; 3] = [5.0 / 384.0, 1.0 / 24.0, 3.0 / 8.0];
    const END: [f64; 3] = [1.0 / 24.0, 6.0 / 24.0, 22.0 / 24.0];
    let c = if t >= 3.0 * dx && t <= t_end - 3.0 * dx {
        INTERIOR[r]
    } else {
        END[r]
    };
    c * dx.powi(4 - r as i32) * f4 + 1e-10
}

#[test]
fn spline_derivatives_of_a_sine_within_truncation_error() {
    // A phase so that f⁗ does not vanish at the ends.
    const PHASE: f64 = 0.7;
    let w = 2.0 * PI;
    let f4 = w.powi(4);
    for &(dx, jitter) in &[(0.02, 0.0), (0.01, 0.0), (0.005, 0.0), (0.01, 0.3)] {
        // Knots, optionally perturbed by up to ±jitter·dx (deterministic pseudo-random).
        let n = (1.0f64 / dx).round() as usize;
        let x: Vec<f64> = (0..=n)
            .map(|i| {
                let r = ((i as f64 * 12.9898).sin() * 43758.5453).fract();
                let shift = if i == 0 || i == n {
                    0.0
                } else {
                    jitter * dx * r
                };
                i as f64 * dx + shift
            })
            .collect();
        let max_dx = x.windows(2).map(|p| p[1] - p[0]).fold(0.0, f64::max);
        let y = x.iter().map(|&t| (w * t + PHASE).sin()).collect();
        let s = CubicSpline::new(x, y).unwrap();
        for k in 0..=2000 {
            let t = k as f64 / 2000.0;
            let (v, d1, d2) = s.eval(t);
            let exact = [
                (w * t + PHASE).sin(),
                w * (w * t + PHASE).cos(),
                -w * w * (w * t + PHASE).sin(),
            ];
            for (r, got) in [v, d1, d2].into_iter().enumerate() {
                let tol = spline_tolerance(r, t, 1.0, max_dx, f4);
                assert!(
                    (got - exact[r]).abs() <= tol,
                    "dx {dx} jitter {jitter}: derivative {r} at t = {t}: {got} vs {}, tol {tol}",
                    exact[r],
                );
            }
        }
    }
}

fn write_csv(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn csv_trajectory_follows_the_sampled_functions() {
    let dir = tempfile::tempdir().unwrap();
    let dx = 0.01;
    let mut text = String::from("time, q1 ,Q2,comment\n");
    for i in 0..=100 {
        let t = i as f64 * dx;
        // Shortest round-trip formatting: the file holds the exact f64 samples.
        text += &format!("{t},{},{},x\n", (2.0 * PI * t).sin(), (3.0 * t).cos());
    }
    let traj = CsvTrajectory::from_path(&write_csv(dir.path(), "traj.csv", &text)).unwrap();
    assert_eq!(traj.n_joints(), 2);
    assert_eq!(traj.duration(), 1.0);
    let f4 = [(2.0 * PI).powi(4), 81.0];
    for k in 0..=1000 {
        let t = k as f64 * 1e-3;
        let [q, dq, ddq] = eval(&traj, t);
        let exact = [
            [(2.0 * PI * t).sin(), (3.0 * t).cos()],
            [2.0 * PI * (2.0 * PI * t).cos(), -3.0 * (3.0 * t).sin()],
            [
                -(2.0 * PI).powi(2) * (2.0 * PI * t).sin(),
                -9.0 * (3.0 * t).cos(),
            ],
        ];
        for j in 0..2 {
            for (r, got) in [q[j], dq[j], ddq[j]].into_iter().enumerate() {
                let tol = spline_tolerance(r, t, 1.0, dx, f4[j]);
                assert!(
                    (got - exact[r][j]).abs() <= tol,
                    "q{} d{r} at {t}: err {:e} tol {tol:e}",
                    j + 1,
                    (got - exact[r][j]).abs()
                );
            }
        }
    }
    // The id identifies the content: same numbers, different file and formatting → same id.
    let respaced = text.replace(',', " , ");
    let other = CsvTrajectory::from_path(&write_csv(dir.path(), "b.csv", &respaced)).unwrap();
    assert_eq!(traj.id(), other.id());
    let changed = text.replacen("0.01,", "0.011,", 1);
    let changed = CsvTrajectory::from_path(&write_csv(dir.path(), "c.csv", &changed)).unwrap();
    assert_ne!(traj.id(), changed.id());
}

/// Loads `text` as a trajectory CSV and returns the error message, which must name the file.
fn csv_error(text: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let path = write_csv(dir.path(), "bad.csv", text);
    let err = CsvTrajectory::from_path(&path).expect_err("malformed CSV accepted");
    let msg = err.to_string();
    assert!(
        msg.contains("bad.csv"),
        "message does not name the file: {msg}"
    );
    msg
}

#[test]
fn malformed_csv_errors_name_line_and_column() {
    let good_rows = "0,0,0\n0.1,1,1\n0.2,2,2\n0.3,3,3\n";
    let cases: &[(String, &[&str])] = &[
        (
            format!("t,q1,q2\n{good_rows}"),
            &["line 1", "missing column `time`"],
        ),
        (
            format!("time,q2\n{good_rows}"),
            &["line 1", "missing column `q1`"],
        ),
        (
            "time,q1,q2\n0,0,0\n0.1,1,1\n0.2,abc,2\n0.3,3,3\n".into(),
            &["line 4", "column `q1`", "`abc` is not a number"],
        ),
        (
            "time,q1,q2\n0,0,0\n0.1,1,NaN\n0.2,2,2\n0.3,3,3\n".into(),
            &["line 3", "column `q2`", "not finite"],
        ),
        (
            "time,q1,q2\n0,0,0\n0.1,1,1\n0.2,inf,2\n0.3,3,3\n".into(),
            &["line 4", "column `q1`", "not finite"],
        ),
        (
            "time,q1,q2\n0,0,0\n0.2,1,1\n0.1,2,2\n0.3,3,3\n".into(),
            &[
                "line 4",
                "not greater than the previous time 0.2 s (line 3)",
            ],
        ),
        (
            "time,q1,q2\n0,0,0\n0.1,1,1\n0.1,2,2\n0.3,3,3\n".into(),
            &["line 4", "increase strictly"],
        ),
        (
            "time,q1,q2\n0.5,0,0\n0.6,1,1\n0.7,2,2\n0.8,3,3\n".into(),
            &["line 2", "start at t = 0"],
        ),
        (
            "time,q1,q2\n0,0,0\n0.1,1,1\n0.2,2,2\n".into(),
            &["3 data row(s)", "at least 4"],
        ),
        (
            "time,q1,q2\n0,0,0\n0.1,1\n0.2,2,2\n0.3,3,3\n".into(),
            &["line 3"],
        ),
        ("".into(), &["missing column `time`"]),
        // Finite samples whose spline is not: slopes of 1e300 over steps of 1e-300 s, and
        // values whose differences overflow.
        (
            "time,q1,q2\n0,0,0\n1e-300,0,1\n2e-300,0,0\n3e-300,0,1\n".into(),
            &["column `q2`", "point 0", "the spline overflows"],
        ),
        (
            "time,q1,q2\n0,1e308,0\n0.1,-1e308,0\n0.2,1e308,0\n0.3,-1e308,0\n".into(),
            &["column `q1`", "the spline overflows"],
        ),
    ];
    for (text, expected) in cases {
        let msg = csv_error(text);
        for part in *expected {
            assert!(msg.contains(part), "for {text:?}: `{msg}` lacks `{part}`");
        }
    }
}

#[test]
fn missing_csv_file_is_a_read_error_naming_it() {
    let err = CsvTrajectory::from_path(Path::new("/nonexistent/traj.csv")).unwrap_err();
    assert!(matches!(err, ControllerError::Read { .. }), "{err:?}");
    assert!(err.to_string().contains("/nonexistent/traj.csv"));
}

#[test]
fn spline_rejects_bad_knots() {
    let y = vec![0.0; 4];
    assert!(CubicSpline::new(vec![0.0, 1.0, 1.0, 2.0], y.clone()).is_err());
    assert!(CubicSpline::new(vec![0.0, 1.0, 2.0], vec![0.0; 3]).is_err());
    assert!(CubicSpline::new(vec![0.0, 1.0, f64::NAN, 3.0], y.clone()).is_err());
    assert!(CubicSpline::new(vec![0.0, 1.0, 2.0, 3.0], vec![0.0; 5]).is_err());
    // A cubic is reproduced exactly by the not-a-knot spline (4 points determine it).
    let f = |t: f64| 1.0 - 2.0 * t + 0.5 * t * t * t;
    let x = vec![0.0, 0.3, 1.1, 2.0, 2.2];
    let s = CubicSpline::new(x.clone(), x.iter().map(|&t| f(t)).collect()).unwrap();
    for t in [0.1, 0.7, 1.5, 2.1, 2.5] {
        let (v, d1, d2) = s.eval(t);
        assert!((v - f(t)).abs() < 1e-12, "value at {t}");
        assert!((d1 - (-2.0 + 1.5 * t * t)).abs() < 1e-11, "slope at {t}");
        assert!((d2 - 3.0 * t).abs() < 1e-10, "curvature at {t}");
    }
}
