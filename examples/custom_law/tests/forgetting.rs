//! The user's `forgetting` law runs through the extension point: `custom-cosim ilc --law
//! forgetting --law-param gamma=G` on TwoLinkArm.fmu (`ILCOSIM_FMU`; skipped with a printed
//! reason without it).
//!
//! What is checked, each derived from the law's formula v_{i+1} = (1 − γ) v_i + L (ė_i + Λ e_i)
//! rather than from a previous run:
//! - γ = 0 is the built-in `pd` law, so the summary and the learned memory equal pd's bit for
//!   bit (1 · v = v and the same sum in the same order);
//! - for γ = 1/2, trials 1 and 2 equal pd's bit for bit (v_1 = 0, so there is nothing to forget
//!   before v_2), and from trial 3 on they differ;
//! - the memory after the last trial N satisfies the formula, with v_N reconstructed from the
//!   recorded torque of trial N (τ = v + q̈_d + Kp e + Kv ė) and ė from the recorded q̇;
//! - forgetting leaves an error floor: v converges to v* = L (ė* + Λ e*) / γ ≠ 0, so the error
//!   stops falling and stays above pd's;
//! - unknown law names list the registered ones (the built-ins and `forgetting`), and a resume
//!   with another γ is refused naming `law.gamma`.

use controller::{IlcSettings, PaperTrajectory, Trajectory, TrialMemory};
use std::path::{Path, PathBuf};
use std::process::Command;

const TRIALS: u64 = 20;

fn fmu() -> Option<PathBuf> {
    test_support::fmu_or_skip(module_path!())
}

/// Runs `custom-cosim ilc` on `fmu` into `out` with `args`; returns (success, stderr).
fn ilc(fmu: &Path, out: &Path, args: &[&str]) -> (bool, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_custom-cosim"))
        .args(["ilc", "--friction", "stribeck", "--fmu"])
        .arg(fmu)
        .arg("--out")
        .arg(out)
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    (output.status.success(), stderr)
}

/// Runs `TRIALS` trials with `args` into `dir/name`, panicking on failure.
fn run(fmu: &Path, dir: &Path, name: &str, args: &[&str]) -> PathBuf {
    let out = dir.join(name);
    let trials = TRIALS.to_string();
    let args = [&["--trials", trials.as_str()], args].concat();
    let (ok, stderr) = ilc(fmu, &out, &args);
    assert!(ok, "{name}: {stderr}");
    out
}

/// Rows of a CSV file (header skipped), every cell parsed as f64 (exact: files hold the
/// shortest round-trip form).
fn csv_rows(path: &Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    let parse = |l: &str| l.split(',').map(|c| c.parse().unwrap()).collect();
    text.lines().skip(1).map(parse).collect()
}

/// error_l1 per trial from `summary.csv`.
fn error_l1(dir: &Path) -> Vec<f64> {
    csv_rows(&dir.join("summary.csv"))
        .iter()
        .map(|r| r[1])
        .collect()
}

fn memory(dir: &Path) -> TrialMemory {
    TrialMemory::load(&dir.join("memory.json")).unwrap()
}

fn bits(m: &TrialMemory) -> Vec<Vec<u64>> {
    (0..m.n_joints())
        .map(|j| m.feedforward(j).iter().map(|v| v.to_bits()).collect())
        .collect()
}

#[test]
fn forgetting_law_runs_through_the_extension_point() {
    let Some(fmu) = fmu() else { return };
    let dir = tempfile::tempdir().unwrap();
    let pd = run(&fmu, dir.path(), "pd", &["--law", "pd"]);
    let zero = run(
        &fmu,
        dir.path(),
        "g0",
        &["--law", "forgetting", "--law-param", "gamma=0"],
    );
    let half = run(
        &fmu,
        dir.path(),
        "g05",
        &["--law", "forgetting", "--law-param", "gamma=0.5"],
    );

    // γ = 0 is pd, bit for bit; the memory records the user's law and its parameter.
    let (e_pd, e_zero, e_half) = (error_l1(&pd), error_l1(&zero), error_l1(&half));
    assert_eq!(e_pd.len() as u64, TRIALS);
    assert_eq!(e_zero, e_pd);
    let (m_pd, m_zero, m_half) = (memory(&pd), memory(&zero), memory(&half));
    assert_eq!(bits(&m_zero), bits(&m_pd));
    assert_eq!(m_zero.settings().law, "forgetting");
    assert_eq!(m_half.settings().extra["law.gamma"], "0.5");

    // γ = 1/2: nothing to forget before v_2, so trials 1 and 2 are pd's; then they differ.
    assert_eq!(e_half[..2], e_pd[..2]);
    assert!(e_half[2..].iter().zip(&e_pd[2..]).all(|(h, p)| h != p));

    // v_{N+1} = (1 − γ) v_N + L (ė_N + Λ e_N), from the last trial's samples.
    let last = csv_rows(&half.join(format!("trials/trial_{TRIALS:04}.csv")));
    let s = IlcSettings::paper();
    let trajectory = PaperTrajectory::new();
    let (mut qd, mut dqd, mut ddqd) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    let mut worst = 0.0f64;
    for (k, row) in last.iter().enumerate() {
        trajectory.eval(row[0], &mut qd, &mut dqd, &mut ddqd);
        for j in 0..2 {
            let (dq, e, tau) = (row[3 + j], row[5 + j], row[7 + j]);
            let de = dqd[j] - dq;
            let v_n = tau - ddqd[j] - s.kp[j] * e - s.kv[j] * de;
            let expected = 0.5 * v_n + s.learning_gain[j] * (de + s.lambda[j] * e);
            let got = m_half.feedforward(j)[k];
            worst = worst.max((got - expected).abs() / (1.0 + expected.abs()));
        }
    }
    assert!(worst < 1e-9, "memory departs from the law by {worst:e}");

    // Error floor: the γ = 1/2 error stops falling (last two trials within 0.1 %) and stays
    // above pd's, which keeps falling.
    let n = TRIALS as usize;
    assert!(
        (e_half[n - 1] / e_half[n - 2] - 1.0).abs() < 1e-3,
        "{e_half:?}"
    );
    assert!(e_half[n - 1] > 2.0 * e_pd[n - 1], "{e_half:?} vs {e_pd:?}");
    assert!(e_pd[n - 1] < e_pd[n - 2], "{e_pd:?}");
}

#[test]
fn bad_law_selections_are_named() {
    let Some(fmu) = fmu() else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    let fails = |args: &[&str], wanted: &str| {
        let (ok, stderr) = ilc(&fmu, &out, args);
        assert!(!ok && stderr.contains(wanted), "{args:?}: {stderr}");
    };
    fails(
        &["--law", "pid"],
        "unknown learning law `pid` (known: pd, p, d, current-iteration, norm-optimal, forgetting)",
    );
    fails(
        &["--law", "forgetting"],
        "learning law `forgetting`: needs --law-param gamma=VALUE",
    );
    fails(
        &["--law", "forgetting", "--law-param", "beta=1"],
        "learning law `forgetting` has no parameter `beta` (it takes: gamma)",
    );
    fails(
        &["--law", "forgetting", "--law-param", "gamma=2"],
        "gamma = 2 is not in [0, 1]",
    );
    let (ok, stderr) = ilc(
        &fmu,
        &out,
        &[
            "--trials",
            "1",
            "--law",
            "forgetting",
            "--law-param",
            "gamma=0.5",
        ],
    );
    assert!(ok, "{stderr}");
    let memory = out.join("memory.json");
    let memory = memory.to_str().unwrap();
    fails(
        &[
            "--law",
            "forgetting",
            "--law-param",
            "gamma=0.25",
            "--memory",
            memory,
        ],
        "`law.gamma` is 0.5 in the memory but 0.25 now",
    );
    fails(
        &["--law", "pd", "--memory", memory],
        "`law` is forgetting in the memory but pd now",
    );
}
