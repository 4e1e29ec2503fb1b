//! Fuzz target: the SSP reader, `ssp::read`, on arbitrary bytes written to
//! `SystemStructure.ssd` (an `.ssp` archive when the bytes are a zip: the reader recognizes
//! archives by their signature).
//!
//! Oracles: no panic; every error formats; the unpacking directory of an archive is removed
//! when the result is dropped (nothing accumulates in the scratch directory).
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::PathBuf;
use std::sync::OnceLock;

/// A private directory holding the input file and (as TMPDIR) the unpacking directories.
fn scratch() -> &'static (tempfile::TempDir, PathBuf) {
    static SCRATCH: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    SCRATCH.get_or_init(|| {
        let dir = tempfile::tempdir().expect("scratch directory");
        let unpack = dir.path().join("unpack");
        std::fs::create_dir(&unpack).expect("unpack directory");
        // The reader unpacks into std::env::temp_dir(); set before any thread exists.
        std::env::set_var("TMPDIR", &unpack);
        let file = dir.path().join("SystemStructure.ssd");
        (dir, file)
    })
}

fuzz_target!(|data: &[u8]| {
    let (dir, file) = scratch();
    std::fs::write(file, data).expect("write the input file");
    match ssp::read(file) {
        Ok(ssp) => {
            for warning in &ssp.warnings {
                assert!(!warning.is_empty());
            }
        }
        Err(error) => assert!(!error.to_string().is_empty()),
    }
    let left = std::fs::read_dir(dir.path().join("unpack"))
        .expect("list the unpack directory")
        .count();
    assert_eq!(left, 0, "an unpacking directory was left behind");
});
