//! Bad `.fmu` archives (issue 7's catalogue): each is rejected with an error naming the problem.

use fmi_import::{ArchiveLimits, Fmu, ImportError};
use std::path::Path;
use test_support::stub::*;
use test_support::*;

fn open_err(path: &std::path::Path) -> ImportError {
    Fmu::open(path).expect_err("the FMU must be rejected")
}

#[test]
fn a_missing_file_is_an_io_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("nowhere.fmu");
    let error = open_err(&path);
    assert!(matches!(error, ImportError::Io { .. }), "{error}");
    assert_mentions(&error, &["nowhere.fmu"]);
}

#[test]
fn an_empty_file_is_rejected_as_empty() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("empty.fmu");
    std::fs::write(&path, b"").unwrap();
    let error = open_err(&path);
    assert!(matches!(error, ImportError::EmptyFile { .. }), "{error}");
    assert_mentions(&error, &["empty.fmu", "empty file"]);
}

#[test]
fn a_device_fifo_or_directory_is_refused_without_reading_or_waiting() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("fifo.fmu");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(made.success());
    // Opening the FIFO would wait for a writer forever; /dev/zero would read for ever.
    for path in [Path::new("/dev/zero"), &fifo, dir.path()] {
        let error = open_err(path);
        assert!(matches!(error, ImportError::NotAFile { .. }), "{error}");
        assert_mentions(&error, &["is not a regular file", "not a zip archive"]);
    }
}

#[test]
fn a_file_that_is_not_a_zip_is_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("text.fmu");
    std::fs::write(&path, b"this is a plain text file, not an archive\n").unwrap();
    let error = open_err(&path);
    assert!(matches!(error, ImportError::NotAZip { .. }), "{error}");
    assert_mentions(&error, &["text.fmu", "not a valid zip archive"]);
}

#[test]
fn a_truncated_zip_is_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let whole = std::fs::read(stub_fmu(dir.path())).unwrap();
    // Cut the archive in the middle of the library's data, losing the central directory.
    let path = dir.path().join("truncated.fmu");
    std::fs::write(&path, &whole[..whole.len() / 2]).unwrap();
    let error = open_err(&path);
    assert!(matches!(error, ImportError::NotAZip { .. }), "{error}");
    assert_mentions(&error, &["truncated.fmu", "truncated"]);
}

#[test]
fn an_archive_without_model_description_is_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_zip(
        dir.path(),
        "nomd.fmu",
        &[Entry::File("binaries/linux64/Stub.so", stub_library())],
    );
    let error = open_err(&path);
    assert!(
        matches!(error, ImportError::MissingModelDescription { .. }),
        "{error}"
    );
    assert_mentions(&error, &["nomd.fmu", "no modelDescription.xml"]);
}

#[test]
fn a_model_description_in_a_subdirectory_does_not_count() {
    let dir = tempfile::tempdir().unwrap();
    let description = stub_description();
    let path = write_zip(
        dir.path(),
        "nested.fmu",
        &[Entry::File(
            "Stub/modelDescription.xml",
            description.as_bytes(),
        )],
    );
    assert!(matches!(
        open_err(&path),
        ImportError::MissingModelDescription { .. }
    ));
}

#[test]
fn entries_escaping_the_directory_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let description = stub_description();
    for (name, reason) in [
        ("../evil.txt", "'..'"),
        ("resources/../../evil.txt", "'..'"),
        ("/tmp/evil.txt", "absolute path"),
    ] {
        let path = write_zip(
            dir.path(),
            "escape.fmu",
            &[
                Entry::File("modelDescription.xml", description.as_bytes()),
                Entry::File(name, b"gotcha"),
            ],
        );
        let error = open_err(&path);
        assert!(
            matches!(error, ImportError::UnsafeEntryName { .. }),
            "{name}: {error}"
        );
        assert_mentions(&error, &[name, reason]);
    }
    assert!(!dir.path().join("evil.txt").exists());
    assert!(!std::path::Path::new("/tmp/evil.txt").exists());
}

#[test]
fn symbolic_links_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let description = stub_description();
    let path = write_zip(
        dir.path(),
        "link.fmu",
        &[
            Entry::File("modelDescription.xml", description.as_bytes()),
            Entry::Symlink("resources/passwd", "/etc/passwd"),
        ],
    );
    let error = open_err(&path);
    assert!(matches!(error, ImportError::LinkEntry { .. }), "{error}");
    assert_mentions(&error, &["resources/passwd", "symbolic link"]);
}

/// 17 MiB of zeros deflate to about 17 KiB (ratio ≈ 1000:1); with the default limits the entry
/// is stopped at 16 MiB by the compression-ratio check.
#[test]
fn a_highly_compressible_entry_is_stopped_as_a_zip_bomb() {
    let dir = tempfile::tempdir().unwrap();
    let description = stub_description();
    let zeros = vec![0u8; 17 << 20];
    let path = write_zip(
        dir.path(),
        "bomb.fmu",
        &[
            Entry::File("modelDescription.xml", description.as_bytes()),
            Entry::File("resources/zeros.bin", &zeros),
        ],
    );
    assert!(std::fs::metadata(&path).unwrap().len() < 200 << 10);
    let error = open_err(&path);
    let ImportError::CompressionRatio {
        ref entry,
        size,
        ratio,
        limit,
        ..
    } = error
    else {
        panic!("expected a compression-ratio error, got {error}");
    };
    assert_eq!(entry, "resources/zeros.bin");
    assert_eq!(limit, ArchiveLimits::default().max_compression_ratio);
    assert!(ratio > limit, "{error}");
    // Stopped just past the threshold, not after decompressing everything.
    let threshold = ArchiveLimits::default().ratio_threshold;
    assert!(
        size > threshold && size <= threshold + (64 << 10),
        "{error}"
    );
    assert_mentions(&error, &["resources/zeros.bin", "zip bomb"]);
}

/// Replaces the declared uncompressed size of every entry named `name` in the local header and
/// the central directory by `size` (the CRC stays that of the real data).
fn lie_about_size(archive: &mut [u8], name: &str, size: u32) {
    let mut patched = 0;
    for offset in 0..archive.len().saturating_sub(46) {
        let (signature, size_at, name_len_at, name_at) = match archive[offset..offset + 4] {
            [0x50, 0x4b, 0x03, 0x04] => ("local", 22, 26, 30),
            [0x50, 0x4b, 0x01, 0x02] => ("central", 24, 28, 46),
            _ => continue,
        };
        let name_len = u16::from_le_bytes([
            archive[offset + name_len_at],
            archive[offset + name_len_at + 1],
        ]);
        let stored = &archive[offset + name_at..offset + name_at + usize::from(name_len)];
        if stored == name.as_bytes() {
            archive[offset + size_at..offset + size_at + 4].copy_from_slice(&size.to_le_bytes());
            patched += 1;
            let _ = signature;
        }
    }
    assert_eq!(
        patched, 2,
        "expected a local and a central header for {name}"
    );
}

#[test]
fn sizes_are_checked_while_decompressing_not_only_in_the_headers() {
    let dir = tempfile::tempdir().unwrap();
    let description = stub_description();
    let data: Vec<u8> = (0..4u32 << 20)
        .map(|i| (i.wrapping_mul(2_654_435_761) >> 24) as u8)
        .collect();
    let path = write_zip(
        dir.path(),
        "liar.fmu",
        &[
            Entry::File("modelDescription.xml", description.as_bytes()),
            Entry::File("resources/big.bin", &data),
        ],
    );
    let mut bytes = std::fs::read(&path).unwrap();
    lie_about_size(&mut bytes, "resources/big.bin", 1000);
    std::fs::write(&path, &bytes).unwrap();
    let limits = ArchiveLimits {
        max_entry_size: 1 << 20,
        ..ArchiveLimits::default()
    };
    let error = Fmu::open_with_limits(&path, &limits).expect_err("must be rejected");
    let ImportError::EntryTooLarge {
        ref entry,
        size,
        limit,
    } = error
    else {
        panic!("expected an entry-size error, got {error}");
    };
    assert_eq!(entry, "resources/big.bin");
    assert_eq!(limit, 1 << 20);
    // Found while streaming: the header claims 1000 bytes.
    assert!(size > limit && size <= limit + (64 << 10), "{error}");
}

#[test]
fn declared_sizes_over_the_limits_are_rejected_before_extraction() {
    let dir = tempfile::tempdir().unwrap();
    let description = stub_description();
    let data = vec![7u8; 600 << 10];
    let path = write_zip(
        dir.path(),
        "large.fmu",
        &[
            Entry::File("modelDescription.xml", description.as_bytes()),
            Entry::File("resources/a.bin", &data),
            Entry::File("resources/b.bin", &data),
        ],
    );
    let per_entry = ArchiveLimits {
        max_entry_size: 500 << 10,
        ..ArchiveLimits::default()
    };
    let error = Fmu::open_with_limits(&path, &per_entry).unwrap_err();
    assert!(
        matches!(error, ImportError::EntryTooLarge { .. }),
        "{error}"
    );
    assert_mentions(&error, &["resources/a.bin", "614400 bytes", "512000 bytes"]);

    let total = ArchiveLimits {
        max_total_size: 1 << 20,
        ..ArchiveLimits::default()
    };
    let error = Fmu::open_with_limits(&path, &total).unwrap_err();
    assert!(
        matches!(error, ImportError::ArchiveTooLarge { .. }),
        "{error}"
    );
    assert_mentions(&error, &["resources/b.bin", "1048576 bytes in total"]);

    let entries = ArchiveLimits {
        max_entries: 2,
        ..ArchiveLimits::default()
    };
    let error = Fmu::open_with_limits(&path, &entries).unwrap_err();
    assert!(
        matches!(error, ImportError::TooManyEntries { count: 3, limit: 2 }),
        "{error}"
    );
}

/// Names that differ in the archive but denote the same file (the zip reader itself keeps only
/// one of two identical names) must not overwrite each other.
#[test]
fn entries_naming_the_same_file_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let description = stub_description();
    let path = write_zip(
        dir.path(),
        "dup.fmu",
        &[
            Entry::File("modelDescription.xml", description.as_bytes()),
            Entry::File("resources/a.txt", b"first"),
            Entry::File("resources//./a.txt", b"second"),
        ],
    );
    let error = open_err(&path);
    assert!(matches!(error, ImportError::Extract { .. }), "{error}");
    assert_mentions(&error, &["resources//./a.txt", "duplicate entry"]);
}

#[test]
fn an_fmu_without_a_linux64_binary_lists_the_platforms_it_has() {
    let dir = tempfile::tempdir().unwrap();
    let description = stub_description();
    let path = write_zip(
        dir.path(),
        "win.fmu",
        &[
            Entry::File("modelDescription.xml", description.as_bytes()),
            Entry::File("binaries/win64/Stub.dll", b"MZ"),
            Entry::File("binaries/darwin64/Stub.dylib", b"\xcf\xfa\xed\xfe"),
        ],
    );
    let error = open_err(&path);
    assert!(
        matches!(error, ImportError::MissingBinary { .. }),
        "{error}"
    );
    assert_mentions(
        &error,
        &["binaries/linux64/Stub.so is missing", "darwin64, win64"],
    );
}

#[test]
fn a_model_identifier_mismatch_names_the_expected_and_present_binaries() {
    let dir = tempfile::tempdir().unwrap();
    let description = stub_description();
    let path = write_zip(
        dir.path(),
        "renamed.fmu",
        &[
            Entry::File("modelDescription.xml", description.as_bytes()),
            Entry::File("binaries/linux64/Other.so", stub_library()),
        ],
    );
    let error = open_err(&path);
    assert_mentions(
        &error,
        &["binaries/linux64/Stub.so is missing", "linux64", "Other.so"],
    );
}

#[test]
fn a_binary_that_is_not_a_shared_library_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let path = stub_fmu_with(
        dir.path(),
        "text.fmu",
        &stub_description(),
        b"#!/bin/sh\necho not a library\n",
    );
    let error = open_err(&path);
    assert!(
        matches!(error, ImportError::UnusableLibrary { .. }),
        "{error}"
    );
    assert_mentions(
        &error,
        &["shared library binaries/linux64/Stub.so", "not an ELF file"],
    );
}

#[test]
fn a_model_exchange_only_fmu_is_rejected_as_such() {
    let dir = tempfile::tempdir().unwrap();
    let description =
        stub_description_with(STUB_GUID, r#"<ModelExchange modelIdentifier="Stub"/>"#);
    let path = stub_fmu_with(dir.path(), "me.fmu", &description, stub_library());
    let error = open_err(&path);
    assert!(
        matches!(error, ImportError::NotCoSimulation { .. }),
        "{error}"
    );
    assert_mentions(
        &error,
        &[
            "me.fmu",
            "does not support Co-Simulation",
            "Model Exchange only",
        ],
    );
}

#[test]
fn fmi_1_0_and_3_0_fmus_are_rejected_naming_the_version() {
    let dir = tempfile::tempdir().unwrap();
    let fmi1 = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="1.0" modelName="Old" modelIdentifier="Old" guid="{x}" numberOfContinuousStates="0" numberOfEventIndicators="0">
  <ModelVariables/>
  <Implementation><CoSimulation_StandAlone><Capabilities/></CoSimulation_StandAlone></Implementation>
</fmiModelDescription>"#;
    let fmi3 = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="New" instantiationToken="{x}">
  <CoSimulation modelIdentifier="New"/>
  <ModelVariables><Float64 name="time" valueReference="0" causality="independent"/></ModelVariables>
  <ModelStructure/>
</fmiModelDescription>"#;
    for (xml, version) in [(fmi1, "1.0"), (fmi3, "3.0")] {
        let path = stub_fmu_with(dir.path(), "other.fmu", xml, stub_library());
        let error = open_err(&path);
        assert!(
            matches!(error, ImportError::UnsupportedFmiVersion { .. }),
            "{error}"
        );
        assert_mentions(
            &error,
            &[&format!("FMI {version} FMU"), "only FMI 2.0 is supported"],
        );
    }
}

#[test]
fn an_invalid_model_description_reports_the_parser_error() {
    let dir = tempfile::tempdir().unwrap();
    let broken = stub_description().replace(r#"name="u" valueReference="1""#, r#"name="u""#);
    let path = stub_fmu_with(dir.path(), "broken.fmu", &broken, stub_library());
    let error = open_err(&path);
    assert!(
        matches!(error, ImportError::ModelDescription { .. }),
        "{error}"
    );
    assert_mentions(
        &error,
        &[
            "invalid modelDescription.xml in",
            "broken.fmu",
            "valueReference",
        ],
    );

    let path = stub_fmu_with(
        dir.path(),
        "notxml.fmu",
        "<fmiModelDescription",
        stub_library(),
    );
    let error = open_err(&path);
    assert!(
        matches!(error, ImportError::ModelDescription { .. }),
        "{error}"
    );
}
