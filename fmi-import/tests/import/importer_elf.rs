//! The library is read as an ELF file before any dlopen: a truncated library (which the
//! loader would map and then fault on with SIGBUS) or one for another machine is an
//! `ImportError` naming the file, and the exported FMI functions are read without loading.

use fmi_import::{read_library, Fmu, ImportError, FMI2_CS_FUNCTIONS};
use test_support::assert_mentions;
use test_support::stub::{stub_description, stub_fmu_with, stub_library};

fn open_error(library: &[u8]) -> ImportError {
    let dir = tempfile::tempdir().unwrap();
    let fmu = stub_fmu_with(dir.path(), "Bad.fmu", &stub_description(), library);
    Fmu::open(&fmu).expect_err("the library is refused")
}

#[test]
fn the_stub_exports_exactly_the_34_functions_read_from_its_elf_file() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("Stub.so");
    std::fs::write(&file, stub_library()).unwrap();
    let image = read_library(&file, "Stub.so").unwrap();
    let mut expected: Vec<&str> = FMI2_CS_FUNCTIONS.to_vec();
    expected.sort_unstable();
    assert_eq!(image.fmi_symbols, expected);
}

#[test]
fn truncated_libraries_are_refused_before_loading() {
    let full = stub_library();
    // Cut anywhere: in the headers, in a loaded segment, just before the section headers.
    for keep in [0, 16, 100, full.len() / 4, full.len() / 2, full.len() - 1] {
        let error = open_error(&full[..keep]);
        assert!(
            matches!(error, ImportError::UnusableLibrary { .. }),
            "cut at {keep}: {error}"
        );
        assert_mentions(
            &error,
            &["binaries/linux64/Stub.so", &format!("({keep} bytes)")],
        );
    }
}

#[test]
fn a_library_for_another_machine_is_refused_naming_both_architectures() {
    let mut foreign = stub_library().to_vec();
    // e_machine (bytes 18..20, little-endian) = 183, AArch64 (or 62, x86-64, on AArch64).
    let machine: u16 = if cfg!(target_arch = "aarch64") {
        62
    } else {
        183
    };
    foreign[18..20].copy_from_slice(&machine.to_le_bytes());
    let error = open_error(&foreign);
    assert!(
        matches!(error, ImportError::ForeignArchitecture { .. }),
        "{error}"
    );
    assert_mentions(
        &error,
        &[
            "binaries/linux64/Stub.so",
            "is built for",
            "this machine is",
        ],
    );
}
