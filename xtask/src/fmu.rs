//! `cargo xtask fmu`: builds an FMU crate's release library and packages `<Model>.fmu`.
//!
//! The archive holds `modelDescription.xml` and `documentation/` as written by the crate's
//! model-files binary, `binaries/linux64/<Model>.so` copied from the release cdylib, and any
//! extra entries the caller adds (e.g. resources). Entries carry a fixed timestamp, so equal
//! inputs give a byte-identical FMU. The archive is written atomically.

use crate::test_build::Artifacts;
use crate::util::{self, Workspace};
use anyhow::{bail, Context, Result};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// How one FMU of the workspace is built.
#[derive(Clone, Copy, Debug)]
pub struct FmuSpec {
    /// modelIdentifier: names the archive and the shared library inside it.
    pub model_identifier: &'static str,
    /// Cargo package with the cdylib and the model-files binary.
    pub package: &'static str,
    /// File name of the release cdylib (`lib<crate>.so`).
    pub library: &'static str,
    /// Binary of `package` that writes `modelDescription.xml` (and `documentation/`) into the
    /// directory given as its argument.
    pub files_bin: &'static str,
    /// Whether `documentation/index.html` must be there.
    pub documented: bool,
}

/// The plant, `TwoLinkArm.fmu`.
pub const TWO_LINK_ARM: FmuSpec = FmuSpec {
    model_identifier: "TwoLinkArm",
    package: "plant-fmu",
    library: "libplant_fmu.so",
    files_bin: "twolinkarm-files",
    documented: true,
};

/// Where the FMU of `spec` is written: `<target>/fmu/<Model>.fmu`.
fn fmu_path(ws: &Workspace, spec: &FmuSpec) -> PathBuf {
    ws.target_dir
        .join("fmu")
        .join(format!("{}.fmu", spec.model_identifier))
}

/// Builds `TwoLinkArm.fmu`; returns its path.
pub fn build(ws: &Workspace) -> Result<PathBuf> {
    build_spec(ws, &TWO_LINK_ARM, Vec::new())
}

/// Builds the release library and model-files binary of `spec` with `cargo build -p`, then
/// packages them with `extra` entries appended; returns the FMU's path.
pub fn build_spec(ws: &Workspace, spec: &FmuSpec, extra: Vec<Entry>) -> Result<PathBuf> {
    util::run(&mut ws.cargo([
        "build",
        "--release",
        "-p",
        spec.package,
        "--lib",
        "--bin",
        spec.files_bin,
    ]))?;
    let release = ws.release_dir();
    package(
        ws,
        spec,
        &release.join(spec.library),
        &release.join(spec.files_bin),
        extra,
    )
}

/// Packages `spec` from the libraries and binaries of the release test build.
pub fn package_built(
    ws: &Workspace,
    spec: &FmuSpec,
    built: &Artifacts,
    extra: Vec<Entry>,
) -> Result<PathBuf> {
    let library = built.library(spec.library)?;
    package(ws, spec, library, built.binary(spec.files_bin)?, extra)
}

/// Writes `<target>/fmu/<Model>.fmu` from the cdylib `library` and the model files that
/// `files_bin` generates, with `extra` entries appended; returns its path.
fn package(
    ws: &Workspace,
    spec: &FmuSpec,
    library: &Path,
    files_bin: &Path,
    extra: Vec<Entry>,
) -> Result<PathBuf> {
    if !library.is_file() {
        bail!(
            "{} has no library {} (is crate-type cdylib?)",
            spec.package,
            library.display()
        );
    }
    let staging = ws
        .target_dir
        .join("fmu")
        .join(format!("{}.files", spec.model_identifier));
    if staging.exists() {
        fs::remove_dir_all(&staging)
            .with_context(|| format!("cannot clear {}", staging.display()))?;
    }
    fs::create_dir_all(&staging).with_context(|| format!("cannot create {}", staging.display()))?;
    util::run(Command::new(files_bin).arg(&staging))?;
    let fmu = fmu_path(ws, spec);
    let mut list = entries(spec, &staging, library)?;
    list.extend(extra);
    write_zip(&list, &fmu)?;
    eprintln!("fmu: wrote {}", fmu.display());
    Ok(fmu)
}

/// One file of the archive: its name inside the FMU and where its bytes come from.
#[derive(Debug, PartialEq, Eq)]
pub struct Entry {
    /// Name inside the archive.
    pub name: String,
    /// File the bytes come from.
    pub source: PathBuf,
    /// Whether the entry gets mode 0755.
    pub executable: bool,
}

/// The archive's entries: `modelDescription.xml` first, then every file under
/// `staging/documentation`, then the shared library. Fails naming any required file that is
/// missing or a model description that does not declare the spec's modelIdentifier.
fn entries(spec: &FmuSpec, staging: &Path, library: &Path) -> Result<Vec<Entry>> {
    let id = spec.model_identifier;
    let md = staging.join("modelDescription.xml");
    let xml = fs::read_to_string(&md)
        .with_context(|| format!("{} did not write {}", spec.files_bin, md.display()))?;
    if !xml.contains(&format!("modelIdentifier=\"{id}\"")) {
        bail!("{} does not declare modelIdentifier=\"{id}\"", md.display());
    }
    let doc_dir = staging.join("documentation");
    if spec.documented && !doc_dir.join("index.html").is_file() {
        bail!(
            "{} did not write {}",
            spec.files_bin,
            doc_dir.join("index.html").display()
        );
    }
    let mut list = vec![Entry {
        name: "modelDescription.xml".into(),
        source: md,
        executable: false,
    }];
    if doc_dir.is_dir() {
        let mut docs = Vec::new();
        collect_files(&doc_dir, "documentation", &mut docs)?;
        docs.sort();
        list.extend(docs.into_iter().map(|(name, source)| Entry {
            name,
            source,
            executable: false,
        }));
    }
    list.push(Entry {
        name: format!("binaries/linux64/{id}.so"),
        source: library.to_path_buf(),
        executable: true,
    });
    Ok(list)
}

/// Appends `(archive name, path)` of every regular file below `dir` to `out`.
fn collect_files(dir: &Path, prefix: &str, out: &mut Vec<(String, PathBuf)>) -> Result<()> {
    for entry in fs::read_dir(dir).with_context(|| format!("cannot list {}", dir.display()))? {
        let entry = entry?;
        let name = format!("{prefix}/{}", entry.file_name().to_string_lossy());
        let kind = entry.file_type()?;
        if kind.is_dir() {
            collect_files(&entry.path(), &name, out)?;
        } else if kind.is_file() {
            out.push((name, entry.path()));
        } else {
            bail!(
                "{} is neither a file nor a directory",
                entry.path().display()
            );
        }
    }
    Ok(())
}

/// Zips `list` into `fmu` (fixed timestamps, deflated), atomically.
pub fn write_zip(list: &[Entry], fmu: &Path) -> Result<()> {
    util::write_atomic_with(fmu, |file| {
        let mut zip = ZipWriter::new(file);
        for entry in list {
            let options = SimpleFileOptions::default()
                .compression_method(CompressionMethod::Deflated)
                .last_modified_time(DateTime::default())
                .unix_permissions(if entry.executable { 0o755 } else { 0o644 });
            let bytes = fs::read(&entry.source)
                .with_context(|| format!("cannot read {}", entry.source.display()))?;
            zip.start_file(entry.name.as_str(), options)?;
            zip.write_all(&bytes)?;
        }
        zip.finish()?;
        Ok(())
    })
    .with_context(|| format!("cannot write {}", fmu.display()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::util::testutil::Scratch;
    use std::io::Read;

    /// Packages like `package` does, without cargo and the model-files binary.
    fn package(staging: &Path, library: &Path, fmu: &Path) -> Result<()> {
        write_zip(&entries(&TWO_LINK_ARM, staging, library)?, fmu)
    }

    fn staged(dir: &Path) -> (PathBuf, PathBuf) {
        let staging = dir.join("files");
        fs::create_dir_all(staging.join("documentation/img")).unwrap();
        fs::write(
            staging.join("modelDescription.xml"),
            r#"<fmiModelDescription><CoSimulation modelIdentifier="TwoLinkArm"/></fmiModelDescription>"#,
        )
        .unwrap();
        fs::write(staging.join("documentation/index.html"), "<html/>").unwrap();
        fs::write(staging.join("documentation/img/arm.svg"), "<svg/>").unwrap();
        let lib = dir.join("libplant_fmu.so");
        fs::write(&lib, b"\x7fELF fake").unwrap();
        (staging, lib)
    }

    #[test]
    fn archive_has_the_fmi_layout_and_is_reproducible() {
        let dir = Scratch::new();
        let (staging, lib) = staged(dir.path());
        let fmu = dir.path().join("out/TwoLinkArm.fmu");
        package(&staging, &lib, &fmu).unwrap();
        let first = fs::read(&fmu).unwrap();
        package(&staging, &lib, &fmu).unwrap();
        assert_eq!(first, fs::read(&fmu).unwrap(), "same inputs, same bytes");

        let mut zip = zip::ZipArchive::new(fs::File::open(&fmu).unwrap()).unwrap();
        let names: Vec<String> = zip.file_names().map(String::from).collect();
        assert_eq!(
            names,
            [
                "modelDescription.xml",
                "documentation/img/arm.svg",
                "documentation/index.html",
                "binaries/linux64/TwoLinkArm.so"
            ]
        );
        let mut so = zip.by_name("binaries/linux64/TwoLinkArm.so").unwrap();
        assert_eq!(so.unix_mode().unwrap() & 0o777, 0o755);
        let mut bytes = Vec::new();
        so.read_to_end(&mut bytes).unwrap();
        assert_eq!(bytes, b"\x7fELF fake");
    }

    #[test]
    fn missing_or_wrong_files_are_named() {
        let dir = Scratch::new();
        let (staging, lib) = staged(dir.path());
        let fmu = dir.path().join("TwoLinkArm.fmu");

        fs::write(
            staging.join("modelDescription.xml"),
            r#"<CoSimulation modelIdentifier="Other"/>"#,
        )
        .unwrap();
        let err = format!("{:#}", package(&staging, &lib, &fmu).unwrap_err());
        assert!(err.contains("does not declare modelIdentifier"), "{err}");

        fs::remove_file(staging.join("modelDescription.xml")).unwrap();
        let err = format!("{:#}", package(&staging, &lib, &fmu).unwrap_err());
        assert!(err.contains("modelDescription.xml"), "{err}");

        let (staging, lib) = staged(dir.path());
        fs::remove_file(staging.join("documentation/index.html")).unwrap();
        let err = format!("{:#}", package(&staging, &lib, &fmu).unwrap_err());
        assert!(err.contains("documentation/index.html"), "{err}");
        assert!(!fmu.exists(), "no partial FMU is left behind");
    }
}
