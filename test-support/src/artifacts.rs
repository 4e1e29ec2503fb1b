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

/// TwoLinkArm.fmu from `ILCOSIM_FMU` or `target/fmu/TwoLinkArm.fmu`, or `None` (with the
/// reason printed) if it has not been built.
pub fn two_link_arm(test: &str) -> Option<PathBuf> {
    let path = std::env::var_os("ILCOSIM_FMU")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join("target/fmu/TwoLinkArm.fmu"));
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
