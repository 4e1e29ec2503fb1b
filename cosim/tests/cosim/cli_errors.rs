//! Bad command-line input, the cases of docs/reliability.md that `cli_bad_input.rs` does not
//! cover: out-of-range, non-item, NaN and malformed parameter assignments, usage errors,
//! a file that is not an FMU, a trajectory whose time goes back, a truncated trial memory and
//! a results directory behind the memory. Each run exits non-zero (1 for a rejected input,
//! 2 for a usage error) with one `error:` line naming the problem, never a panic, and leaves
//! no results behind (or the existing results unchanged).
//!
//! Cases that need the plant FMU read it from `ILCOSIM_FMU` (set by `cargo xtask test`) and
//! are skipped with a printed reason without it.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Exit status and stderr of `cosim args` run in `cwd`.
fn cosim(args: &[&str], cwd: &Path) -> (Option<i32>, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("the cosim binary runs");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Asserts that `cosim args` exits with `code`, prints no panic, and that its `error:` line
/// contains every one of `wanted`.
fn rejected(args: &[&str], cwd: &Path, code: i32, wanted: &[&str]) {
    let (status, stderr) = cosim(args, cwd);
    assert_eq!(status, Some(code), "cosim {args:?}: {stderr}");
    assert!(
        !stderr.contains("panicked"),
        "cosim {args:?} panicked: {stderr}"
    );
    let line = stderr
        .lines()
        .find(|l| l.starts_with("error:"))
        .unwrap_or_else(|| panic!("cosim {args:?}: no `error:` line in {stderr}"));
    for w in wanted {
        assert!(line.contains(w), "cosim {args:?}: {line:?} lacks {w:?}");
    }
}

/// The plant FMU of `cargo xtask test` (`ILCOSIM_FMU`), or `None` after saying why the
/// test is skipped.
fn fmu() -> Option<PathBuf> {
    test_support::fmu_or_skip(module_path!())
}

#[test]
fn usage_errors_exit_with_status_2_naming_the_argument() {
    let dir = tempfile::tempdir().unwrap();
    let cwd = dir.path();
    rejected(
        &["ilc", "--trials", "abc"],
        cwd,
        2,
        &["'abc'", "--trials", "`abc` is not a whole number"],
    );
    rejected(&["ilc", "--bogus"], cwd, 2, &["'--bogus'"]);
    rejected(&["frobnicate"], cwd, 2, &["'frobnicate'"]);
    assert!(!cwd.join("results").exists());
}

#[test]
fn a_file_that_is_not_an_fmu_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let cwd = dir.path();
    std::fs::write(cwd.join("notes.fmu"), "not a zip archive\n").unwrap();
    rejected(
        &["inspect", "notes.fmu"],
        cwd,
        1,
        &["notes.fmu", "is not a valid zip archive"],
    );
}

#[test]
fn bad_parameter_assignments_name_the_parameter_and_value() {
    let Some(fmu) = fmu() else { return };
    let f = fmu.to_str().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let cwd = dir.path();
    fn simulate<'a>(f: &'a str, param: &'a str) -> Vec<&'a str> {
        vec!["simulate", f, "--stop", "0.01", "--param", param]
    }
    // Out of range: the plant refuses it when initialization ends, with its own reason.
    rejected(
        &simulate(f, "m1=-1"),
        cwd,
        1,
        &["fmi2ExitInitializationMode", "m1 = -1", "must be positive"],
    );
    rejected(
        &simulate(f, "friction_model=7"),
        cwd,
        1,
        &[
            "'7' is not an item",
            "friction_model",
            "none=1, coulomb_viscous=2, stribeck=3, lugre=4",
        ],
    );
    rejected(
        &simulate(f, "q1_0=nan"),
        cwd,
        1,
        &["'nan'", "q1_0", "NaN is not a valid value"],
    );
    rejected(&simulate(f, "m1"), cwd, 1, &["'m1'", "expected NAME=VALUE"]);
    rejected(
        &["simulate", f, "--input", "missing.csv"],
        cwd,
        1,
        &["cannot read input file missing.csv"],
    );
}

#[test]
fn bad_trajectories_and_memories_are_named_and_leave_no_results() {
    let Some(fmu) = fmu() else { return };
    let f = fmu.to_str().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let cwd = dir.path();
    std::fs::write(
        cwd.join("back.csv"),
        "time,q1,q2\n0,0,0\n0.5,1,1\n0.25,2,2\n1,0,0\n",
    )
    .unwrap();
    rejected(
        &["ilc", "--fmu", f, "--trajectory", "back.csv", "--out", "a"],
        cwd,
        1,
        &["back.csv", "line 4", "0.25", "time must increase"],
    );
    assert!(
        !cwd.join("a").exists(),
        "a rejected run created its results"
    );

    // A memory cut short (as by a non-atomic copy) is refused with the place of the damage.
    let (status, stderr) = cosim(&["ilc", "--fmu", f, "--trials", "2", "--out", "r"], cwd);
    assert_eq!(status, Some(0), "{stderr}");
    let memory = std::fs::read(cwd.join("r/memory.json")).unwrap();
    std::fs::write(cwd.join("cut.json"), &memory[..memory.len() / 2]).unwrap();
    rejected(
        &["ilc", "--fmu", f, "--memory", "cut.json", "--out", "b"],
        cwd,
        1,
        &["trial memory file cut.json is not valid", "line"],
    );
    assert!(
        !cwd.join("b").exists(),
        "a rejected run created its results"
    );

    // Resuming a 3-trial memory into a directory whose summary stops at trial 2 would leave
    // a gap: refused, and the directory is left as it was.
    let (status, stderr) = cosim(&["ilc", "--fmu", f, "--trials", "3", "--out", "m"], cwd);
    assert_eq!(status, Some(0), "{stderr}");
    let before = std::fs::read(cwd.join("r/summary.csv")).unwrap();
    rejected(
        &[
            "ilc",
            "--fmu",
            f,
            "--memory",
            "m/memory.json",
            "--out",
            "r",
            "--trials",
            "5",
        ],
        cwd,
        1,
        &[
            "r/summary.csv has rows up to trial 2",
            "the trial memory has 3 completed trials",
        ],
    );
    assert_eq!(std::fs::read(cwd.join("r/summary.csv")).unwrap(), before);
    assert_eq!(std::fs::read(cwd.join("r/memory.json")).unwrap(), memory);
}
