//! Running the built `cosim` binary from a test.

use std::process::Command;

/// Exit status, stdout and stderr of `cosim args`.
pub fn cosim(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args(args)
        .output()
        .expect("the cosim binary runs");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}
