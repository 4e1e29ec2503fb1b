//! Bounded input: endless streams (`/dev/zero`) given as `--input`, `--memory`,
//! `--trajectory` or a `run` system, or as the files of a results directory that `compare`
//! or `sweep-merge` reads, end with an error naming the size limit, and an
//! `--input` header with more columns than the limit is refused at once, naming the limit.

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use test_support::stub::{stub_description, stub_fmu_with, stub_library};

/// Runs `cosim args` in `cwd`; returns the exit status and stderr, and asserts it took less
/// than a minute (it read the endless streams until memory ran out).
fn cosim(args: &[&str], cwd: &Path) -> (Option<i32>, String) {
    let start = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("the cosim binary runs");
    assert!(
        start.elapsed() < Duration::from_secs(60),
        "cosim {args:?} took too long"
    );
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn endless_streams_end_at_the_size_limit() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = stub_fmu_with(dir.path(), "Stub.fmu", &stub_description(), stub_library());
    let fmu = fmu.to_str().unwrap();
    let zeros = dir.path().join("zeros");
    std::fs::create_dir(&zeros).unwrap();
    for file in ["summary.csv", "sweep.json", "sweep.csv"] {
        std::os::unix::fs::symlink("/dev/zero", zeros.join(file)).unwrap();
    }
    for args in [
        &["simulate", fmu, "--input", "/dev/zero"][..],
        &[
            "ilc",
            "--trajectory",
            "/dev/zero",
            "--trials",
            "1",
            "--out",
            "r1",
        ][..],
        &[
            "ilc",
            "--memory",
            "/dev/zero",
            "--trials",
            "1",
            "--out",
            "r2",
        ][..],
        &["run", "/dev/zero"][..],
        // Results directories whose files are endless streams.
        &["compare", "a=zeros"][..],
        &["sweep-merge", "zeros", "--out", "merged"][..],
    ] {
        let (status, stderr) = cosim(args, dir.path());
        assert_eq!(status, Some(1), "cosim {args:?}: {stderr}");
        assert!(
            stderr.contains("/dev/zero")
                && stderr.contains("larger than the limit of 268435456 bytes"),
            "cosim {args:?}: {stderr}"
        );
    }
}

#[test]
fn an_input_header_with_too_many_columns_is_refused_naming_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = stub_fmu_with(dir.path(), "Stub.fmu", &stub_description(), stub_library());
    let mut header = String::from("time");
    for i in 0..400_000 {
        header.push_str(&format!(",c{i}"));
    }
    std::fs::write(dir.path().join("wide.csv"), header + "\n").unwrap();
    let (status, stderr) = cosim(
        &["simulate", fmu.to_str().unwrap(), "--input", "wide.csv"],
        dir.path(),
    );
    assert_eq!(status, Some(1), "{stderr}");
    assert!(
        stderr.contains("400001 columns, more than the limit of 10000"),
        "{stderr}"
    );
}

#[test]
fn elements_with_too_many_attributes_or_namespace_declarations_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let many_attributes: String = (0..100_000).map(|i| format!(" a{i}=\"x\"")).collect();
    let description = stub_description().replacen(
        "<fmiModelDescription ",
        &format!("<fmiModelDescription{many_attributes} "),
        1,
    );
    let fmu = stub_fmu_with(dir.path(), "Wide.fmu", &description, stub_library());
    let (status, stderr) = cosim(&["inspect", fmu.to_str().unwrap()], dir.path());
    assert_eq!(status, Some(1), "{stderr}");
    assert!(
        stderr.contains("<fmiModelDescription> has more than the limit of 1000 attributes"),
        "{stderr}"
    );

    let declarations: String = (0..100_000)
        .map(|i| format!(" xmlns:n{i}=\"urn:n{i}\""))
        .collect();
    let ssd = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<ssd:SystemStructureDescription{declarations} \
         xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" version=\"1.0\" name=\"s\"/>\n"
    );
    std::fs::write(dir.path().join("wide.ssd"), ssd).unwrap();
    let (status, stderr) = cosim(&["run", "wide.ssd"], dir.path());
    assert_eq!(status, Some(1), "{stderr}");
    assert!(
        stderr.contains("<ssd:SystemStructureDescription> has more than the limit of 1000 attributes (namespace declarations included)"),
        "{stderr}"
    );
}
