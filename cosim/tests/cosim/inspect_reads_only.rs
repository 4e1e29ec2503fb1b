//! `cosim inspect` reads, never executes: it lists the FMI functions from the library's ELF
//! file without loading it, so a library constructor does not run, and a truncated or
//! foreign library is reported naming the file (and, in the importer, refused before dlopen).

use std::path::Path;
use std::process::Command;

use crate::cosim_cli::cosim;
use test_support::stub::{compile_stub, stub_description, stub_fmu_with, stub_library};

/// Exit status, stdout and stderr of `cosim inspect fmu`.
fn inspect(fmu: &Path) -> (Option<i32>, String, String) {
    cosim(&["inspect", fmu.to_str().expect("a UTF-8 path")])
}

#[test]
fn inspect_lists_the_exported_functions_without_running_a_constructor() {
    let dir = tempfile::tempdir().unwrap();
    let marker = dir.path().join("constructor-ran");
    let define = format!("-DSTUB_CONSTRUCTOR_FILE=\"{}\"", marker.display());
    let library = compile_stub(&[&define]);
    let fmu = stub_fmu_with(dir.path(), "Ctor.fmu", &stub_description(), &library);

    let (status, stdout, stderr) = inspect(&fmu);
    assert_eq!(status, Some(0), "{stdout}{stderr}");
    assert!(stdout.contains("exports 34 FMI functions"), "{stdout}");
    for function in fmi_import::FMI2_CS_FUNCTIONS {
        assert!(stdout.contains(function), "{function} not listed: {stdout}");
    }
    assert!(!marker.exists(), "inspect ran the library's constructor");

    // The marker works: loading the library (as simulate does) runs the constructor.
    drop(fmi_import::Fmu::open(&fmu).unwrap());
    assert!(
        marker.exists(),
        "the constructor stub does not write its file"
    );
}

#[test]
fn inspect_warns_of_a_missing_fmi_function_and_fails() {
    let dir = tempfile::tempdir().unwrap();
    let library = compile_stub(&["-DOMIT_fmi2DoStep"]);
    let fmu = stub_fmu_with(dir.path(), "NoStep.fmu", &stub_description(), &library);
    let (status, stdout, stderr) = inspect(&fmu);
    assert_eq!(status, Some(1), "{stdout}{stderr}");
    assert!(stdout.contains("exports 33 FMI functions"), "{stdout}");
    assert!(
        stderr
            .contains("binaries/linux64/Stub.so does not export the FMI 2.0 functions fmi2DoStep"),
        "{stderr}"
    );
}

#[test]
fn a_truncated_library_is_reported_by_inspect_and_refused_by_simulate() {
    let dir = tempfile::tempdir().unwrap();
    let full = stub_library();
    let cut = &full[..full.len() / 2];
    let fmu = stub_fmu_with(dir.path(), "Cut.fmu", &stub_description(), cut);

    let (status, stdout, stderr) = inspect(&fmu);
    assert_eq!(status, Some(1), "{stdout}{stderr}");
    assert!(stdout.contains("Model                Stub"), "{stdout}");
    assert!(
        stdout.contains("warning: shared library binaries/linux64/Stub.so"),
        "{stdout}"
    );
    assert!(stderr.contains("cannot be used"), "{stderr}");

    let out = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args(["simulate", "--stop", "0.1"])
        .arg(&fmu)
        .current_dir(dir.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(1),
        "no SIGBUS, a clear error: {stderr}"
    );
    assert!(
        stderr.contains("shared library binaries/linux64/Stub.so")
            && stderr.contains("cannot be used"),
        "{stderr}"
    );
}

#[test]
fn validate_judges_the_library_from_its_file_without_loading_it() {
    let dir = tempfile::tempdir().unwrap();
    let marker = dir.path().join("constructor-ran");
    let define = format!("-DSTUB_CONSTRUCTOR_FILE=\"{}\"", marker.display());
    let fmu = stub_fmu_with(
        dir.path(),
        "Ctor.fmu",
        &stub_description(),
        &compile_stub(&[&define]),
    );
    let (status, stdout, stderr) = cosim(&["validate", fmu.to_str().unwrap()]);
    assert_eq!(
        (status, stdout.trim()),
        (Some(0), "No problems found."),
        "{stderr}"
    );
    assert!(!marker.exists(), "validate ran the library's constructor");

    // What Fmu::open would refuse, refused from the file: a missing function, a library
    // cut short.
    let full = stub_library();
    for (name, library, expected) in [
        (
            "NoStep.fmu",
            compile_stub(&["-DOMIT_fmi2DoStep"]),
            "the FMU does not open: shared library binaries/linux64/Stub.so does not export \
             the FMI 2.0 function fmi2DoStep",
        ),
        (
            "Cut.fmu",
            full[..full.len() / 2].to_vec(),
            "the FMU does not open: shared library binaries/linux64/Stub.so",
        ),
    ] {
        let fmu = stub_fmu_with(dir.path(), name, &stub_description(), &library);
        let (status, stdout, stderr) = cosim(&["validate", fmu.to_str().unwrap()]);
        assert_eq!(status, Some(1), "{name}: {stdout}{stderr}");
        assert!(stdout.contains(expected), "{name}: {stdout}");
    }
}
