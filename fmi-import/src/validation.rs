//! [`validate`]: everything the FMI 2.0 rules find in an FMU's model description, refusing
//! and merely non-conforming alike (what `cosim validate` lists), and whether the FMU would
//! open, judged from its files: its library is read as an ELF file, never loaded.

use std::path::Path;

use model_description::{Finding, ModelDescription, Severity};

use super::archive::{self, ArchiveLimits};
use super::error::{ImportError, Result};
use super::fmu::{inspect, read_description_text, Inspection, OpenOptions};

/// What [`validate`] found in one FMU.
#[derive(Debug)]
pub struct Validation {
    /// The model description as read (well-formed and of the schema).
    pub description: ModelDescription,
    /// Every broken rule, in document order.
    pub findings: Vec<Finding>,
    /// Why the FMU does not open although no finding refuses it (no CoSimulation; a
    /// binary that is missing, truncated, for another machine or lacking an FMI function),
    /// if it does not.
    pub open_error: Option<ImportError>,
}

impl Validation {
    /// Whether `cosim simulate` would run the FMU (no refusing finding, and it opens).
    pub fn opens(&self) -> bool {
        self.open_error.is_none()
            && self
                .findings
                .iter()
                .all(|f| f.severity() != Severity::Refuse)
    }
}

/// Unpacks the FMU at `path` and reads its model description, listing every rule it
/// breaks; then, when none refuses it, inspects it as [`Inspection::into_described`] does
/// (what [`Fmu::open`](crate::Fmu::open) checks before it loads the library, without
/// loading it: validating an FMU runs none of its code). Errors are what stops the reading:
/// an unreadable archive, no modelDescription.xml, XML that is not well-formed or not of
/// the schema (with line and column).
pub fn validate(path: &Path) -> Result<Validation> {
    let dir = archive::unpack(path, &ArchiveLimits::default())?;
    let xml = read_description_text(path, dir.path())?;
    let description = ModelDescription::read_unvalidated(&xml).map_err(|source| {
        ImportError::ModelDescription {
            path: path.to_owned(),
            source,
        }
    })?;
    let findings = description.findings();
    let refused = findings.iter().any(|f| f.severity() == Severity::Refuse);
    let open_error = match refused {
        true => None,
        false => inspect(path, &OpenOptions::default())
            .and_then(Inspection::into_described)
            .err(),
    };
    Ok(Validation {
        description,
        findings,
        open_error,
    })
}
