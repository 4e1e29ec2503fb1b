//! [`Fmu`]: an opened FMU (unpacked archive, parsed model description, loaded library).

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicUsize;
use std::sync::Arc;

use super::unpacked::UnpackedDir;
use model_description::{CoSimulation, Finding, ModelDescription, ScalarVariable};

use super::archive::{self, ArchiveLimits};
use super::described::Described;
use super::elf::{read_library, LibraryImage};
use super::error::{ImportError, Result};
use super::instance::{Instance, InstanceOptions};
use super::library::{Library, PLATFORM};
use super::variables::{Assignment, Value, ValueType, VariableRefs};

/// An opened FMI 2.0 Co-Simulation FMU.
///
/// Cloning is cheap (the FMU is shared). The unpacked directory and the loaded library live
/// until the last `Fmu` clone and the last [`Instance`] are dropped; then the library is
/// unloaded and the directory removed.
#[derive(Clone)]
pub struct Fmu {
    pub(crate) shared: Arc<Shared>,
}

/// What an `Fmu` and its instances share. Field order is drop order: the library is unloaded
/// before the directory holding it is removed.
pub(crate) struct Shared {
    pub(crate) library: Library,
    pub(crate) described: Described,
    pub(crate) path: PathBuf,
    pub(crate) co_simulation: CoSimulation,
    pub(crate) resource_uri: String,
    /// What validation found that does not refuse the FMU.
    pub(crate) findings: Vec<Finding>,
    /// Number of live instances (for `canBeInstantiatedOnlyOncePerProcess`).
    pub(crate) instances: AtomicUsize,
    dir: UnpackedDir,
}

impl Fmu {
    /// Opens the `.fmu` at `path` with the default [`ArchiveLimits`].
    ///
    /// Unpacks it into a temporary directory, parses and validates `modelDescription.xml`,
    /// requires a `CoSimulation` element and FMI 2.0, loads
    /// `binaries/<platform>/<modelIdentifier>.<ext>` (`linux64`, `.so` here) and resolves all 34
    /// FMI 2.0 CS functions. Every failure is an [`ImportError`] naming the problem.
    pub fn open(path: impl AsRef<Path>) -> Result<Self> {
        Self::open_with_limits(path, &ArchiveLimits::default())
    }

    /// Like [`Fmu::open`], with explicit limits for unpacking.
    pub fn open_with_limits(path: impl AsRef<Path>, limits: &ArchiveLimits) -> Result<Self> {
        Self::open_with(
            path,
            &OpenOptions {
                limits: *limits,
                ..OpenOptions::default()
            },
        )
    }

    /// Like [`Fmu::open`], with explicit [`OpenOptions`]. A model description that breaks
    /// a rule of FMI 2.0 which makes a simulation impossible or unsafe is refused; one that
    /// breaks only other rules opens, with each finding logged as a warning that names the
    /// rule and the variable (see [`Fmu::findings`]; not logged when `quiet`), unless
    /// `strict` refuses it too.
    pub fn open_with(path: impl AsRef<Path>, options: &OpenOptions) -> Result<Self> {
        let path = path.as_ref();
        let (dir, description, findings, co_simulation) = unpack_and_describe(path, options)?;
        let (binary, file) = binary_path(&dir, &co_simulation)?;
        let library = Library::load(&file, &binary)?;
        Ok(Self {
            shared: Arc::new(Shared {
                library,
                described: Described::new(description),
                findings,
                co_simulation,
                instances: AtomicUsize::new(0),
                path: path.to_owned(),
                resource_uri: file_uri(&dir.path().join("resources")),
                dir,
            }),
        })
    }

    /// The parsed and validated model description.
    pub fn model_description(&self) -> &ModelDescription {
        &self.shared.described.description
    }

    /// What validation found in the model description that did not refuse the FMU (broken
    /// rules of FMI 2.0 that leave a simulation well defined), in document order.
    pub fn findings(&self) -> &[Finding] {
        &self.shared.findings
    }

    /// The `CoSimulation` capabilities (always present in an opened FMU).
    pub fn co_simulation(&self) -> &CoSimulation {
        &self.shared.co_simulation
    }

    /// The `.fmu` file this was opened from.
    pub fn path(&self) -> &Path {
        &self.shared.path
    }

    /// The temporary directory the archive was unpacked into (removed when the FMU and all its
    /// instances are dropped).
    pub fn unpacked_dir(&self) -> &Path {
        self.shared.dir.path()
    }

    /// The `fmuResourceLocation` URI passed to `fmi2Instantiate` (`file:///…/resources`).
    pub fn resource_uri(&self) -> &str {
        &self.shared.resource_uri
    }

    /// The model description with its variables indexed: every lookup and check of a
    /// variable, name or `NAME=VALUE` assignment, without this FMU's library.
    pub fn described(&self) -> &Described {
        &self.shared.described
    }

    /// The variable with this name, or an error naming it ([`Described::variable`]).
    pub fn variable(&self, name: &str) -> Result<&ScalarVariable> {
        self.shared.described.variable(name)
    }

    /// The variable of base type `value_type` with this value reference
    /// ([`Described::variable_by_value_reference`]).
    pub fn variable_by_value_reference(
        &self,
        value_type: ValueType,
        value_reference: u32,
    ) -> Result<&ScalarVariable> {
        self.shared
            .described
            .variable_by_value_reference(value_type, value_reference)
    }

    /// [`VariableRefs`] of these names ([`Described::refs`]).
    pub fn refs(&self, value_type: ValueType, names: &[&str]) -> Result<VariableRefs> {
        self.shared.described.refs(value_type, names)
    }

    /// [`VariableRefs`] of these value references ([`Described::refs_by_value_reference`]).
    pub fn refs_by_value_reference(
        &self,
        value_type: ValueType,
        value_references: &[u32],
    ) -> Result<VariableRefs> {
        self.shared
            .described
            .refs_by_value_reference(value_type, value_references)
    }

    /// Parses a `NAME=VALUE` assignment ([`Described::parse_assignment`]).
    pub fn parse_assignment(&self, text: &str) -> Result<Assignment> {
        self.shared.described.parse_assignment(text)
    }

    /// Parses `text` as a value of the named variable ([`Described::parse_value`]).
    pub fn parse_value(&self, name: &str, text: &str) -> Result<Value> {
        self.shared.described.parse_value(name, text)
    }

    /// Instantiates the FMU as a Co-Simulation slave named `name`, with debug logging on or off
    /// and default [`InstanceOptions`] otherwise.
    pub fn instantiate(&self, name: &str, logging_on: bool) -> Result<Instance> {
        self.instantiate_with(
            name,
            InstanceOptions {
                logging_on,
                ..InstanceOptions::default()
            },
        )
    }

    /// Instantiates the FMU with explicit options (log hook, visibility, pending timeout).
    pub fn instantiate_with(&self, name: &str, options: InstanceOptions) -> Result<Instance> {
        Instance::new(Arc::clone(&self.shared), name, options)
    }
}

impl std::fmt::Debug for Fmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fmu")
            .field("path", &self.shared.path)
            .field("model", &self.shared.described.description.model_name)
            .field("unpacked_dir", &self.shared.dir.path())
            .finish()
    }
}

/// What [`inspect`] reads from an FMU without running any of its code.
#[derive(Debug)]
pub struct Inspection {
    /// The parsed and validated model description.
    pub description: ModelDescription,
    /// What validation found that does not refuse the FMU.
    pub findings: Vec<Finding>,
    /// The binary's path inside the archive (`binaries/linux64/<modelIdentifier>.so`).
    pub binary: String,
    /// The binary read as an ELF file (never loaded), or why it cannot be used.
    pub library: Result<LibraryImage>,
}

/// Unpacks the FMU at `path` and reads its model description and the ELF file of its
/// binary, without loading the library: inspecting an untrusted FMU runs none of its code.
/// A missing, truncated or foreign library is reported in [`Inspection::library`].
pub fn inspect(path: impl AsRef<Path>, options: &OpenOptions) -> Result<Inspection> {
    let (dir, description, findings, co_simulation) = unpack_and_describe(path.as_ref(), options)?;
    let (binary, library) = match binary_path(&dir, &co_simulation) {
        Ok((binary, file)) => {
            let library = read_library(&file, &binary);
            (binary, library)
        }
        Err(e) => (expected_binary(&co_simulation), Err(e)),
    };
    Ok(Inspection {
        description,
        findings,
        binary,
        library,
    })
}

impl Inspection {
    /// The model description, indexed, when the binary is a library [`Fmu::open`] would load
    /// as far as its file tells: an intact ELF shared object for this machine that exports
    /// all 34 FMI 2.0 CS functions. Otherwise the error `Fmu::open` gives for it, found
    /// without loading the library.
    pub fn into_described(self) -> Result<Described> {
        let image = self.library?;
        if let Some(&symbol) = image.missing_functions().first() {
            return Err(ImportError::MissingSymbol {
                path: self.binary,
                symbol,
            });
        }
        Ok(Described::new(self.description))
    }
}

/// Unpacks `path`, reads its model description (logging the findings unless `quiet`) and
/// requires Co-Simulation.
fn unpack_and_describe(
    path: &Path,
    options: &OpenOptions,
) -> Result<(UnpackedDir, ModelDescription, Vec<Finding>, CoSimulation)> {
    let dir = archive::unpack(path, &options.limits)?;
    let (description, findings) = read_description(path, dir.path(), options.strict)?;
    if !options.quiet {
        for finding in &findings {
            log::warn!("{}: {finding}", path.display());
        }
    }
    let Some(co_simulation) = description.co_simulation().cloned() else {
        return Err(ImportError::NotCoSimulation {
            path: path.to_owned(),
            model: description.model_name.clone(),
            model_exchange: description.model_exchange.is_some(),
        });
    };
    Ok((dir, description, findings, co_simulation))
}

/// `binaries/<platform>/<modelIdentifier>.<ext>`.
fn expected_binary(co_simulation: &CoSimulation) -> String {
    let (platform, extension) = PLATFORM;
    format!(
        "binaries/{platform}/{}.{extension}",
        co_simulation.model_identifier
    )
}

/// The binary's path inside the archive and on disk, or an error if it is missing.
fn binary_path(dir: &UnpackedDir, co_simulation: &CoSimulation) -> Result<(String, PathBuf)> {
    let binary = expected_binary(co_simulation);
    let file = dir.path().join(&binary);
    if !file.is_file() {
        return Err(ImportError::MissingBinary {
            path: binary,
            platforms: archive::entry_names(&dir.path().join("binaries")),
            files: archive::entry_names(&dir.path().join("binaries").join(PLATFORM.0)),
        });
    }
    Ok((binary, file))
}

/// How [`Fmu::open_with`] opens an FMU.
#[derive(Debug, Clone, Default)]
pub struct OpenOptions {
    /// Limits for unpacking the archive.
    pub limits: ArchiveLimits,
    /// Refuse a model description that breaks any rule of FMI 2.0, not only one that makes
    /// a simulation impossible or unsafe.
    pub strict: bool,
    /// Do not log the findings (they are still in [`Fmu::findings`] and
    /// [`Inspection::findings`]): for a process whose findings another one logs, such as an
    /// isolated worker whose master read the same model description.
    pub quiet: bool,
}

impl OpenOptions {
    /// The default options with `quiet` set: for a process whose findings another logs.
    pub fn quiet() -> Self {
        Self {
            quiet: true,
            ..Self::default()
        }
    }
}

/// Reads, version-checks and parses `modelDescription.xml` from the unpacked directory;
/// returns the findings that do not refuse it (none when `strict`, which refuses any).
fn read_description(
    fmu: &Path,
    dir: &Path,
    strict: bool,
) -> Result<(ModelDescription, Vec<Finding>)> {
    let xml = read_description_text(fmu, dir)?;
    let read = if strict {
        ModelDescription::parse(&xml).map(|md| (md, Vec::new()))
    } else {
        ModelDescription::read(&xml)
    };
    read.map_err(|source| ImportError::ModelDescription {
        path: fmu.to_owned(),
        source,
    })
}

/// The text of `modelDescription.xml` in the unpacked directory `dir` of `fmu`, checked to
/// be UTF-8 and, when it declares one, of an FMI 2.x `fmiVersion`.
pub(crate) fn read_description_text(fmu: &Path, dir: &Path) -> Result<String> {
    let file = dir.join("modelDescription.xml");
    if !file.is_file() {
        return Err(ImportError::MissingModelDescription {
            path: fmu.to_owned(),
        });
    }
    let bytes = fs::read(&file).map_err(|source| ImportError::Io {
        path: file.clone(),
        source,
    })?;
    let xml = String::from_utf8(bytes).map_err(|e| ImportError::ModelDescriptionEncoding {
        path: fmu.to_owned(),
        reason: e.utf8_error().to_string(),
    })?;
    if let Some(version) = declared_fmi_version(&xml) {
        if !version.starts_with("2.") {
            return Err(ImportError::UnsupportedFmiVersion {
                path: fmu.to_owned(),
                version: version.to_owned(),
            });
        }
    }
    Ok(xml)
}

/// The `fmiVersion` attribute of the root element, found without a full parse so that FMI 1.0
/// and 3.0 files (which the FMI 2.0 parser would reject for other reasons first) get a clear
/// message.
fn declared_fmi_version(xml: &str) -> Option<&str> {
    let start = xml.find("<fmiModelDescription")?;
    let tag = &xml[start..start + xml[start..].find('>')?];
    let after = &tag[tag.find("fmiVersion")? + "fmiVersion".len()..];
    let value = after.trim_start().strip_prefix('=')?.trim_start();
    let quote = value.chars().next().filter(|c| *c == '"' || *c == '\'')?;
    let value = &value[1..];
    Some(&value[..value.find(quote)?])
}

/// A `file://` URI for an absolute path, percent-encoding everything but unreserved characters
/// and `/` (RFC 3986).
fn file_uri(path: &Path) -> String {
    let mut uri = String::from("file://");
    for byte in path.to_string_lossy().bytes() {
        if byte.is_ascii_alphanumeric() || b"-._~/".contains(&byte) {
            uri.push(char::from(byte));
        } else {
            uri.push_str(&format!("%{byte:02X}"));
        }
    }
    uri
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fmi_version_is_read_from_the_root_element() {
        let xml = r#"<?xml version="1.0" encoding="UTF-8"?>
            <!-- comment -->
            <fmiModelDescription modelName="M" fmiVersion = '3.0' guid="x">"#;
        assert_eq!(declared_fmi_version(xml), Some("3.0"));
        assert_eq!(
            declared_fmi_version(r#"<fmiModelDescription fmiVersion="1.0">"#),
            Some("1.0")
        );
        assert_eq!(
            declared_fmi_version("<fmiModelDescription guid=\"x\">"),
            None
        );
        assert_eq!(declared_fmi_version("<other fmiVersion=\"2.0\">"), None);
    }

    #[test]
    fn file_uris_encode_special_characters() {
        assert_eq!(
            file_uri(Path::new("/tmp/a b/ü/resources")),
            "file:///tmp/a%20b/%C3%BC/resources"
        );
    }
}
