//! The test build (`cargo test --workspace --profile ci --no-run`, [`SCOPE`]) and the
//! artifacts it reports.
//!
//! `cargo xtask test` packages its FMUs from this build instead of a `cargo build -p
//! plant-fmu` of its own: a build of one package resolves the dependencies' features for
//! that package alone, and so compiled some forty crates (syn, serde_derive, bindgen,
//! nalgebra, ...) a second time. Cargo names each artifact it writes in its JSON messages;
//! this module keeps the paths of the libraries and binaries the later stages need.

use crate::util::{self, Workspace};
use anyhow::{bail, Context, Result};
use serde_json::Value;
use std::collections::HashMap;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::Stdio;

/// Where the test build put what the later stages use.
#[derive(Debug, Default)]
pub struct Artifacts {
    /// Non-test binaries by target name (`cosim`, `twolinkarm-files`, ...).
    binaries: HashMap<String, PathBuf>,
    /// Shared libraries (`.so`) of cdylib targets by file name (`libplant_fmu.so`, ...).
    libraries: HashMap<String, PathBuf>,
}

impl Artifacts {
    /// The binary of target `name`, or an error saying the test build made none.
    pub fn binary(&self, name: &str) -> Result<&Path> {
        match self.binaries.get(name) {
            Some(path) => Ok(path),
            None => bail!("the test build made no binary `{name}` (is it a target of a package with integration tests?)"),
        }
    }

    /// The shared library with file name `name`, or an error saying the test build made none.
    pub fn library(&self, name: &str) -> Result<&Path> {
        match self.libraries.get(name) {
            Some(path) => Ok(path),
            None => bail!("the test build made no library {name} (is its crate-type cdylib?)"),
        }
    }

    /// Records one `compiler-artifact` message.
    fn record(&mut self, message: &Value) {
        let kinds = message["target"]["kind"].as_array();
        let is = |kind: &str| kinds.is_some_and(|k| k.iter().any(|v| v == kind));
        let test = message["profile"]["test"].as_bool().unwrap_or(true);
        if is("bin") && !test {
            if let (Some(name), Some(exe)) = (
                message["target"]["name"].as_str(),
                message["executable"].as_str(),
            ) {
                self.binaries.insert(name.to_owned(), PathBuf::from(exe));
            }
        }
        if is("cdylib") && !test {
            let files = message["filenames"].as_array().into_iter().flatten();
            for file in files.filter_map(Value::as_str).map(PathBuf::from) {
                if file.extension().is_some_and(|ext| ext == "so") {
                    if let Some(name) = file.file_name().and_then(|n| n.to_str()) {
                        self.libraries.insert(name.to_owned(), file.clone());
                    }
                }
            }
        }
    }

    /// Reads cargo's JSON messages (one per line; other lines are ignored).
    fn read(lines: impl BufRead) -> Result<Self> {
        let mut artifacts = Self::default();
        for line in lines.lines() {
            let line = line.context("cannot read cargo's messages")?;
            if !line.contains("\"compiler-artifact\"") {
                continue;
            }
            let message: Value = serde_json::from_str(&line)
                .with_context(|| format!("cargo wrote a message that is not JSON: {line}"))?;
            if message["reason"] == "compiler-artifact" {
                artifacts.record(&message);
            }
        }
        Ok(artifacts)
    }
}

/// What the test build and the test stages that run it cover: the workspace without `xtask`
/// (tested in its own debug build, which `cargo xtask` has already compiled) and without
/// `ilcosim-benches` (criterion and its dependencies are for `cargo xtask bench`), in the
/// `ci` profile of the root `Cargo.toml` (the release profile at opt-level 0, with the
/// learning laws and linear algebra at 3 and the FMUs, FMI layers and parsers at 1). Every stage uses the same scope, so cargo resolves
/// the same features and reuses the build.
pub const SCOPE: [&str; 7] = [
    "--workspace",
    "--profile",
    PROFILE,
    "--exclude",
    "xtask",
    "--exclude",
    "ilcosim-benches",
];

/// The profile of the test build (its artifacts are in `<target>/ci/`).
pub const PROFILE: &str = "ci";

/// A `cargo` command for the test stages: [`Workspace::cargo`] with `ZSTD_SYS_USE_PKG_CONFIG`
/// set, so that zstd-sys (through rust-fmi's `zip`, the tests' second importer) links the
/// system's libzstd, which `cargo xtask setup` installs, instead of compiling zstd's C
/// sources (33.2 s against 3.6 s of CPU on this VM, docs/performance.md). Every test stage
/// uses it, so the builds agree; a plain `cargo test` compiles the C sources as usual.
pub fn cargo<I, S>(ws: &Workspace, args: I) -> std::process::Command
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    let mut cmd = ws.cargo(args);
    cmd.env("ZSTD_SYS_USE_PKG_CONFIG", "1");
    cmd
}

/// Runs `cargo test SCOPE --no-run` (diagnostics rendered to stderr as usual) and returns
/// the artifacts it names.
pub fn build(ws: &Workspace) -> Result<Artifacts> {
    let mut cmd = cargo(ws, ["test"]);
    cmd.args(SCOPE)
        .args(["--no-run", "--message-format=json-render-diagnostics"]);
    let line = util::describe(&cmd);
    eprintln!("+ {line}");
    let mut child = cmd
        .stdout(Stdio::piped())
        .spawn()
        .with_context(|| format!("cannot start `{line}`"))?;
    let stdout = child.stdout.take().context("cargo's stdout is not piped")?;
    let artifacts = Artifacts::read(BufReader::new(stdout));
    let status = child.wait().with_context(|| format!("`{line}` vanished"))?;
    if !status.success() {
        bail!("`{line}` failed ({status})");
    }
    artifacts
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two messages as cargo 1.95 writes them (trimmed), a test executable and a line of text.
    const MESSAGES: &str = r#"{"reason":"compiler-artifact","package_id":"path+file:///w/plant-fmu#0.1.0","target":{"kind":["cdylib","rlib"],"name":"plant_fmu"},"profile":{"test":false},"filenames":["/w/target/release/deps/libplant_fmu.so","/w/target/release/deps/libplant_fmu.rlib"],"executable":null,"fresh":true}
{"reason":"compiler-artifact","target":{"kind":["bin"],"name":"twolinkarm-files"},"profile":{"test":false},"filenames":["/w/target/release/twolinkarm-files"],"executable":"/w/target/release/twolinkarm-files","fresh":true}
{"reason":"compiler-artifact","target":{"kind":["bin"],"name":"cosim"},"profile":{"test":true},"filenames":["/w/target/release/deps/cosim-6ba5"],"executable":"/w/target/release/deps/cosim-6ba5","fresh":false}
   Compiling plant-fmu v0.1.0
{"reason":"build-finished","success":true}
"#;

    #[test]
    fn keeps_cdylibs_and_non_test_binaries() {
        let artifacts = Artifacts::read(MESSAGES.as_bytes()).unwrap();
        assert_eq!(
            artifacts.library("libplant_fmu.so").unwrap(),
            Path::new("/w/target/release/deps/libplant_fmu.so")
        );
        assert_eq!(
            artifacts.binary("twolinkarm-files").unwrap(),
            Path::new("/w/target/release/twolinkarm-files")
        );
        let err = artifacts.binary("cosim").unwrap_err().to_string();
        assert!(err.contains("no binary `cosim`"), "{err}");
        let err = artifacts
            .library("libplant_fmu.rlib")
            .unwrap_err()
            .to_string();
        assert!(err.contains("cdylib"), "{err}");
    }

    #[test]
    fn a_broken_message_is_named() {
        let err = Artifacts::read(r#"{"reason":"compiler-artifact", broken"#.as_bytes())
            .unwrap_err()
            .to_string();
        assert!(err.contains("not JSON"), "{err}");
    }
}
