//! Where the tests find what `cargo xtask test` builds: the packaged FMUs, the Python venv
//! with FMPy, the repository's own files.

use std::path::{Path, PathBuf};

/// The repository root.
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("test-support/ has a parent")
        .to_owned()
}

/// Where TwoLinkArm.fmu is: `ILCOSIM_FMU` when set and not empty, else
/// `target/fmu/TwoLinkArm.fmu` (which need not exist).
pub fn two_link_arm_path() -> PathBuf {
    std::env::var_os("ILCOSIM_FMU")
        .filter(|p| !p.is_empty())
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join("target/fmu/TwoLinkArm.fmu"))
}

/// TwoLinkArm.fmu from `ILCOSIM_FMU` or `target/fmu/TwoLinkArm.fmu`, or `None` (with the
/// reason printed) if it has not been built.
pub fn two_link_arm(test: &str) -> Option<PathBuf> {
    let path = two_link_arm_path();
    if path.is_file() {
        Some(path)
    } else {
        println!(
            "skipping {test}: {} does not exist (run `cargo xtask fmu` or set ILCOSIM_FMU)",
            path.display()
        );
        None
    }
}

/// The FMU given by `ILCOSIM_FMU`, or `None` after printing why `test` is skipped.
pub fn fmu_or_skip(test: &str) -> Option<PathBuf> {
    env_path_or_skip(
        "ILCOSIM_FMU",
        test,
        "the packaged TwoLinkArm.fmu (cargo xtask fmu)",
    )
}

/// The controller FMU given by `ILCOSIM_CONTROLLER_FMU`, or `None` after printing why `test`
/// is skipped.
pub fn controller_fmu_or_skip(test: &str) -> Option<PathBuf> {
    env_path_or_skip(
        "ILCOSIM_CONTROLLER_FMU",
        test,
        "the packaged IlcController.fmu (cargo xtask fmu)",
    )
}

/// The Python interpreter given by `ILCOSIM_PYTHON` (a venv with FMPy), or `None` after
/// printing why `test` is skipped.
pub fn python_or_skip(test: &str) -> Option<PathBuf> {
    env_path_or_skip(
        "ILCOSIM_PYTHON",
        test,
        "a Python with FMPy (cargo xtask setup)",
    )
}

fn env_path_or_skip(var: &str, test: &str, what: &str) -> Option<PathBuf> {
    match std::env::var_os(var) {
        Some(v) if !v.is_empty() => Some(PathBuf::from(v)),
        _ => {
            eprintln!(
                "skipping {test}: {var} is not set (it names {what}; `cargo xtask test` sets it)"
            );
            None
        }
    }
}
