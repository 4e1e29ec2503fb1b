//! `cosim ilc --noise`: summary.csv keeps the true error (the plant's outputs) and adds the
//! measured one (the noisy q the controller saw), they differ by what the noise predicts,
//! and a resumed noise run equals an uninterrupted one bit for bit. The paper's law on a
//! 0.25 s trajectory keeps the runs short. Needs `ILCOSIM_FMU`; skipped without it.

use crate::cosim_cli::short_trajectory;
use result_files::summary::read_summary;
use result_files::SummaryRow;
use std::path::Path;
use std::process::Command;
use test_support::artifacts::fmu_or_skip;

/// Communication step and samples per joint of the trials (0.25 s at 1 ms: k = 0..=250).
const H: f64 = 1e-3;
const SAMPLES: f64 = 251.0;

/// `cosim ilc` (the paper's law) on the short trajectory for `trials` into `out`, with
/// `extra` arguments; the summary rows.
fn ilc(fmu: &Path, dir: &Path, trials: &str, out: &str, extra: &[&str]) -> Vec<SummaryRow> {
    let trajectory = short_trajectory(dir);
    let out = dir.join(out);
    let status = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args(["ilc", "--fmu", fmu.to_str().unwrap(), "--trajectory"])
        .args([trajectory.to_str().unwrap(), "--trials", trials])
        .args(["--out", out.to_str().unwrap()])
        .args(extra)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "cosim ilc {extra:?}: {}",
        String::from_utf8_lossy(&status.stderr)
    );
    read_summary(&out.join("summary.csv"), 2).unwrap()
}

#[test]
fn the_summary_keeps_the_true_error_and_adds_the_measured_one() {
    let Some(fmu) = fmu_or_skip(module_path!()) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let header = |out: &str| {
        let text = std::fs::read_to_string(dir.path().join(out).join("summary.csv")).unwrap();
        text.lines().next().unwrap().to_owned()
    };
    let quiet = ilc(&fmu, dir.path(), "3", "quiet", &[]);
    assert_eq!(
        header("quiet"),
        "trial,error_l1,error_max,error_rms1,error_rms2",
        "a run without noise keeps the columns it had"
    );
    assert!(quiet.iter().all(|r| r.measured.is_none()));

    let sigma = 1e-3;
    let noisy = ilc(&fmu, dir.path(), "3", "noisy", &["--noise", "1e-3"]);
    assert_eq!(
        header("noisy"),
        "trial,error_l1,error_max,error_rms1,error_rms2,measured_error_l1,measured_error_max,\
         measured_error_rms1,measured_error_rms2"
    );
    for (row, quiet) in noisy.iter().zip(&quiet) {
        let measured = row.measured.as_ref().unwrap();
        // The true error is that of the plant driven by the noisy feedback: near the quiet
        // run's, not equal to it.
        assert!(row.error_l1 != quiet.error_l1, "trial {}", row.trial);
        assert!(
            (row.error_l1 / quiet.error_l1 - 1.0).abs() < 0.01,
            "{row:?}"
        );
        // e_m = e − n with n ~ N(0, σ²) independent of e_k (it acts on the plant only from
        // t_k on). Where |e| > |n| (all but a few samples of this trial, |e| ~ 0.1 rad),
        // |e − n| − |e| = −sgn(e) n, so error_l1 changes by a sum of 2 · 251 terms of
        // standard deviation σ h: 5 standard deviations of it bound the difference.
        let sd = sigma * H * (2.0 * SAMPLES).sqrt();
        let d = measured.error_l1 - row.error_l1;
        assert!(
            d != 0.0 && d.abs() < 5.0 * sd,
            "trial {}: {d:e} vs sd {sd:e}",
            row.trial
        );
        // ‖e − n‖ − ‖e‖ ≤ ‖n‖ per joint (the triangle inequality): the rms differ by at most
        // the noise's own rms, σ (1 + 5 √(1 / (2 · 251))) with 5 standard deviations.
        let rms_bound = sigma * (1.0 + 5.0 * (0.5 / SAMPLES).sqrt());
        for j in 0..2 {
            let d = (measured.error_rms[j] - row.error_rms[j]).abs();
            assert!(
                d > 0.0 && d <= rms_bound,
                "trial {} joint {j}: {d:e}",
                row.trial
            );
        }
        // max |e − n| − max |e| lies within max |n| < 5 σ over 502 draws.
        assert!((measured.error_max - row.error_max).abs() < 5.0 * sigma);
    }

    // Noise on q̇ alone: the controller sees the true q, so the measured error is the true one,
    // bit for bit, while the noisy feedback changed the motion.
    let velocity_only = ilc(&fmu, dir.path(), "2", "dq", &["--noise", "0,1e-2"]);
    for (row, quiet) in velocity_only.iter().zip(&quiet) {
        let measured = row.measured.as_ref().unwrap();
        assert_eq!(measured.error_l1.to_bits(), row.error_l1.to_bits());
        assert_eq!(measured.error_rms, row.error_rms);
        assert!(row.error_l1 != quiet.error_l1);
    }
}

#[test]
fn a_resumed_noise_run_equals_an_uninterrupted_one_bit_for_bit() {
    let Some(fmu) = fmu_or_skip(module_path!()) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let noise = ["--noise", "1e-4,1e-3", "--noise-seed", "9"];
    ilc(&fmu, dir.path(), "4", "whole", &noise);
    ilc(&fmu, dir.path(), "2", "parts", &noise);
    let memory = dir.path().join("parts/memory.json");
    let resume = [&noise[..], &["--memory", memory.to_str().unwrap()]].concat();
    let rows = ilc(&fmu, dir.path(), "4", "parts", &resume);
    assert_eq!(rows.len(), 4);
    for file in ["summary.csv", "memory.json"] {
        let read = |run: &str| std::fs::read(dir.path().join(run).join(file)).unwrap();
        assert!(
            read("whole") == read("parts"),
            "{file} differs after the resume"
        );
    }
    // A resume without the noise is refused: its summary would lack the measured columns.
    let out = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args(["ilc", "--fmu", fmu.to_str().unwrap(), "--trials", "5"])
        .args([
            "--trajectory",
            dir.path().join("short.csv").to_str().unwrap(),
        ])
        .args(["--out", dir.path().join("parts").to_str().unwrap()])
        .args(["--memory", memory.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("summary.csv, line 1: header is"), "{err}");
}
