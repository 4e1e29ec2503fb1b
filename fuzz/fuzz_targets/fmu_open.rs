//! Fuzz target: `fmi_import::Fmu::open` on arbitrary bytes written to a `.fmu` file.
//!
//! Exercises the whole opener: zip parsing, the entry-name, link, size and compression-ratio
//! checks, extraction into a temporary directory, the version sniffing and parsing of
//! `modelDescription.xml`, and the binary lookup. Oracles: no panic, every error formats, and
//! the temporary directory of a rejected archive is removed (nothing accumulates in the
//! scratch directory the importer unpacks into).
#![no_main]

use fmi_import::Fmu;
use libfuzzer_sys::fuzz_target;
use std::path::PathBuf;
use std::sync::OnceLock;

/// A private directory: the `.fmu` file written for each input, and (as TMPDIR) the parent
/// of the importer's unpacking directories.
fn scratch() -> &'static (tempfile::TempDir, PathBuf) {
    static SCRATCH: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    SCRATCH.get_or_init(|| {
        let dir = tempfile::tempdir().expect("scratch directory");
        let unpack = dir.path().join("unpack");
        std::fs::create_dir(&unpack).expect("unpack directory");
        // The importer unpacks into std::env::temp_dir(); point it at the scratch directory
        // before any thread exists.
        std::env::set_var("TMPDIR", &unpack);
        let file = dir.path().join("input.fmu");
        (dir, file)
    })
}

fuzz_target!(|data: &[u8]| {
    let (dir, file) = scratch();
    std::fs::write(file, data).expect("write the input file");
    match Fmu::open(file) {
        Ok(fmu) => {
            assert!(fmu.unpacked_dir().is_dir());
        }
        Err(error) => {
            assert!(!error.to_string().is_empty());
        }
    }
    let left = std::fs::read_dir(dir.path().join("unpack"))
        .expect("list the unpack directory")
        .count();
    assert_eq!(left, 0, "an unpacking directory was left behind");
});
