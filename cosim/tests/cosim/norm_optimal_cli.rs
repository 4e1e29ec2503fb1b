//! `cosim ilc --law norm-optimal` end to end on TwoLinkArm.fmu: a run resumed from its
//! memory equals an uninterrupted one bit for bit (G rebuilt about the feedforward the
//! memory records, r lowered on schedule); noise runs are reproducible by seed, and the
//! gain decays in them (only in them) once the error is at its noise floor; the
//! exported controller replays the last trial in closed loop (examples/ilc_system.ssd,
//! gauss-seidel); a law that needs a model refuses a model FMU that cannot save its state.
//! Needs `ILCOSIM_FMU` (and `ILCOSIM_CONTROLLER_FMU` for the export); skipped with a printed
//! reason without them.

use crate::cosim_cli::short_trajectory;
use controller::{PaperTrajectory, Trajectory};
use std::path::Path;
use std::process::{Command, Output};
use test_support::artifacts::{controller_fmu_or_skip, fmu_or_skip};

fn cosim(args: &[&str]) -> Output {
    let out = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "cosim {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `cosim ilc --law norm-optimal` on `fmu` and `trajectory` for `trials` into `out`, with
/// `extra` arguments.
fn norm_optimal(fmu: &Path, trajectory: &Path, trials: &str, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "ilc",
        "--fmu",
        s(fmu),
        "--law",
        "norm-optimal",
        "--trajectory",
    ];
    args.extend([s(trajectory), "--trials", trials, "--out", s(out)]);
    args.extend(extra);
    cosim(&args)
}

#[test]
fn a_resumed_run_equals_an_uninterrupted_one_bit_for_bit() {
    let Some(fmu) = fmu_or_skip(module_path!()) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let trajectory = short_trajectory(dir.path());
    let (whole, parts) = (dir.path().join("whole"), dir.path().join("parts"));
    // G is built after trials 1, 2 and 6 and r lowered at 6: resuming after trial 4 must
    // rebuild the G of trial 2 and then follow the schedule.
    let uninterrupted = norm_optimal(&fmu, &trajectory, "8", &whole, &[]);
    let stdout = String::from_utf8_lossy(&uninterrupted.stdout);
    for trial in [1, 2, 6] {
        assert!(
            stdout.contains(&format!("trial {trial}: G built about this trial in")),
            "{stdout}"
        );
    }
    norm_optimal(&fmu, &trajectory, "4", &parts, &[]);
    let memory = parts.join("memory.json");
    norm_optimal(&fmu, &trajectory, "8", &parts, &["--memory", s(&memory)]);
    for file in ["summary.csv", "memory.json"] {
        let (a, b) = (
            std::fs::read(whole.join(file)).unwrap(),
            std::fs::read(parts.join(file)).unwrap(),
        );
        assert!(
            a == b,
            "{file} differs between the resumed and the uninterrupted run"
        );
    }
    let memory = std::fs::read_to_string(whole.join("memory.json")).unwrap();
    for key in [
        "\"law.r\"",
        "\"law.r_late\"",
        "\"model.source\"",
        "\"linearised_about\"",
    ] {
        assert!(memory.contains(key), "memory.json lacks {key}");
    }
    // The error fell by orders of magnitude in 8 trials.
    let summary = std::fs::read_to_string(whole.join("summary.csv")).unwrap();
    let l1: Vec<f64> = summary
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert!(l1[7] < 1e-3 * l1[0], "{l1:?}");
}

#[test]
fn noise_runs_are_reproducible_by_seed() {
    let Some(fmu) = fmu_or_skip(module_path!()) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let trajectory = short_trajectory(dir.path());
    let run = |name: &str, seed: &str| {
        let out = dir.path().join(name);
        let noise = ["--noise", "1e-4,1e-3", "--noise-seed", seed];
        norm_optimal(&fmu, &trajectory, "3", &out, &noise);
        std::fs::read_to_string(out.join("summary.csv")).unwrap()
    };
    let (a, b, c) = (run("a", "5"), run("b", "5"), run("c", "6"));
    assert_eq!(a, b);
    assert_ne!(a, c);
}

#[test]
fn the_exported_controller_replays_the_last_norm_optimal_trial() {
    let (Some(fmu), Some(template)) = (
        fmu_or_skip(module_path!()),
        controller_fmu_or_skip(module_path!()),
    ) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let system = dir.path().join("system");
    std::fs::create_dir_all(system.join("resources")).unwrap();
    let ssd = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/ilc_system.ssd");
    std::fs::copy(&ssd, system.join("ilc_system.ssd")).unwrap();
    std::fs::copy(&fmu, system.join("resources/TwoLinkArm.fmu")).unwrap();
    let controller = system.join("resources/IlcController.fmu");
    let results = dir.path().join("results");
    cosim(&[
        "ilc",
        "--fmu",
        s(&fmu),
        "--law",
        "norm-optimal",
        "--trials",
        "2",
        "--out",
        s(&results),
        "--controller-template",
        s(&template),
        "--export-controller",
        s(&controller),
    ]);
    let out = dir.path().join("gs.csv");
    cosim(&[
        "run",
        s(&system.join("ilc_system.ssd")),
        "--algorithm",
        "gauss-seidel",
        "--digits",
        "17",
        "--out",
        s(&out),
    ]);
    // error_l1 of the closed loop, by TrialRecord::metrics' definition, from the CSV.
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|h| h.trim_matches('"'))
        .collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (it, i1, i2) = (column("time"), column("plant.q1"), column("plant.q2"));
    let paper = PaperTrajectory::new();
    let (mut qd, mut dq, mut ddq) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    let mut l1 = 0.0;
    for line in lines {
        let cells: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        if cells[it] > 1.0 + 1e-9 {
            break;
        }
        paper.eval(cells[it], &mut qd, &mut dq, &mut ddq);
        l1 += ((qd[0] - cells[i1]).abs() + (qd[1] - cells[i2]).abs()) * 1e-3;
    }
    let summary = std::fs::read_to_string(results.join("summary.csv")).unwrap();
    let last: f64 = summary
        .lines()
        .nth(2)
        .unwrap()
        .split(',')
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    let first: f64 = summary
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        last < 0.1 * first,
        "trial 2 learned from trial 1's G ({first} -> {last})"
    );
    // The same loop, up to the rounding of the CSV's 17 digits and of cos in two programs.
    assert!(
        (l1 - last).abs() <= 1e-9 * last,
        "closed loop {l1} vs trial 2 {last}"
    );
}

#[test]
fn a_model_without_state_save_and_restore_is_refused_by_name() {
    let Some(fmu) = fmu_or_skip(module_path!()) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    // TwoLinkArm.fmu with canGetAndSetFMUstate="false" in its model description.
    let stateless = dir.path().join("Stateless.fmu");
    let mut source = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
    let mut target = zip::ZipWriter::new(std::fs::File::create(&stateless).unwrap());
    for i in 0..source.len() {
        let mut entry = source.by_index(i).unwrap();
        let name = entry.name().to_owned();
        let mut bytes = Vec::new();
        std::io::Read::read_to_end(&mut entry, &mut bytes).unwrap();
        if name == "modelDescription.xml" {
            let text = String::from_utf8(bytes).unwrap();
            assert!(text.contains("canGetAndSetFMUstate=\"true\""));
            bytes = text
                .replace(
                    "canGetAndSetFMUstate=\"true\"",
                    "canGetAndSetFMUstate=\"false\"",
                )
                .into_bytes();
        }
        target
            .start_file(name, zip::write::SimpleFileOptions::default())
            .unwrap();
        std::io::Write::write_all(&mut target, &bytes).unwrap();
    }
    target.finish().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args([
            "ilc",
            "--fmu",
            s(&fmu),
            "--law",
            "norm-optimal",
            "--trials",
            "1",
        ])
        .args([
            "--model-fmu",
            s(&stateless),
            "--out",
            s(&dir.path().join("r")),
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains("cannot get and set its state (canGetAndSetFMUstate is false)"),
        "{stderr}"
    );
}

#[test]
fn the_gain_decays_only_at_the_noise_floor_and_a_noisy_run_resumes_bit_for_bit() {
    let Some(fmu) = fmu_or_skip(module_path!()) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let trajectory = short_trajectory(dir.path());
    // The decay starts at lower_at = 6: the update after trial 7 is the first decayed one.
    let run = |name: &str, trials: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        norm_optimal(&fmu, &trajectory, trials, &out, extra);
        std::fs::read_to_string(out.join("summary.csv")).unwrap()
    };
    let off = ["--law-param", "noise_decay=0"];
    // Without noise the error is smooth, far above any noise floor: noise_decay changes
    // nothing, bit for bit.
    assert_eq!(run("quiet", "9", &[]), run("quiet-off", "9", &off));
    // With noise of 1e-4 rad the error is at its floor (measured rms ≈ 1.3 σ) from trial 3
    // on: the gain decays.
    let noise = ["--noise", "1e-4", "--noise-seed", "4"];
    let noisy = run("noisy", "9", &noise);
    let noisy_off = run("noisy-off", "9", &[&noise[..], &off].concat());
    let lines = |t: &str| t.lines().map(str::to_owned).collect::<Vec<_>>();
    let (a, b) = (lines(&noisy), lines(&noisy_off));
    assert_eq!(a[..8], b[..8], "trials 1-7 run with the same gain");
    assert_ne!(a[8], b[8], "trial 8 runs after a decayed update");
    // The decision is taken from each trial alone, so a resume continues identically.
    run("parts", "7", &noise);
    let memory = dir.path().join("parts/memory.json");
    let resumed = run(
        "parts",
        "9",
        &[&noise[..], &["--memory", memory.to_str().unwrap()]].concat(),
    );
    assert_eq!(resumed, noisy);
}
