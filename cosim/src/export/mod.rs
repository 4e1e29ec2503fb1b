//! Export of a learned controller as an FMU: `cosim ilc --export-controller FILE.fmu`.
//!
//! The exported FMU is a copy of an `IlcController.fmu` template (as `cargo xtask fmu` builds
//! it) with two entries replaced:
//!
//! - `resources/memory.json`: the [`TrialMemory`] to replay, which the controller FMU reads at
//!   instantiation;
//! - `resources/trajectory.csv`, for a run with `--trajectory FILE`: that file, byte for
//!   byte, which the controller FMU reads at instantiation and interpolates as the run did
//!   (the same [`CsvTrajectory`]); a run on the paper's trajectory has none (the template's,
//!   if any, is dropped);
//! - `modelDescription.xml`: the template's, with the start values of the parameters `kp1`
//!   `kp2` `kv1` `kv2` (feedback gains), `h` (step of the table) and `trajectory` (`csv` or
//!   `paper`), and the `DefaultExperiment` step size, set from the run. The controller FMU
//!   takes the same values from the memory and its resources as its defaults, so the exported
//!   FMU reproduces the run with no parameter set. The GUID stays the template's: it
//!   identifies the binary, which checks it at `fmi2Instantiate`.
//!
//! Every other entry (binaries, documentation) is copied unchanged (raw, without
//! recompressing), and the archive is written atomically.
//!
//! # Which memory
//!
//! `cosim ilc` exports the memory the **last trial of the run ran with**, i.e. the
//! feedforward before that trial's learning update
//! ([`IlcExperiment::last_trial_memory`](crate::master::IlcExperiment::last_trial_memory)),
//! so that the exported controller in closed loop with the plant (`examples/ilc_system.ssd`,
//! Gauss-Seidel) reproduces the last row of `summary.csv`. Its trial count is one less than
//! that trial's number. The alternative, the memory after the last update (`DIR/memory.json`,
//! what a resumed run continues from), would control the *next* trial, which no run has
//! measured; to export that one, resume with `--memory DIR/memory.json --trials N+1` and
//! export from that run. A run stopped by SIGINT exports the memory of the last trial it
//! completed (the last row of `summary.csv`); a run that completes no trial (e.g. resumed
//! with `--trials` already reached) exports nothing and is an error.

use controller::{CsvTrajectory, PaperTrajectory, Trajectory, TrialMemory};
use fmi_import::PLATFORM;
use model_description::{DefaultExperiment, ModelDescription, VariableType};
use std::io::{Cursor, Read, Write};
use std::path::{Path, PathBuf};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipArchive, ZipWriter};

/// `modelIdentifier` (Co-Simulation) a template must have.
pub const MODEL_IDENTIFIER: &str = "IlcController";

/// The learned memory inside the FMU (as the controller FMU reads it).
pub const MEMORY_ENTRY: &str = "resources/memory.json";

/// The sampled reference trajectory inside the FMU (as the controller FMU reads it).
pub const TRAJECTORY_ENTRY: &str = "resources/trajectory.csv";

/// The model description inside the FMU.
const DESCRIPTION_ENTRY: &str = "modelDescription.xml";

/// The Enumeration parameter selecting the reference trajectory.
const TRAJECTORY_PARAMETER: &str = "trajectory";

/// The largest modelDescription.xml read from a template (the real one is about 10 kB).
const MAX_DESCRIPTION_BYTES: u64 = 16 << 20;

/// The Real parameters whose start values come from the memory, in the order of
/// [`start_values`].
const PARAMETERS: [&str; 5] = ["kp1", "kp2", "kv1", "kv2", "h"];

/// What can go wrong exporting a controller.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The template cannot be read or is not a usable IlcController FMU.
    #[error("controller template {path}: {reason}")]
    Template {
        /// The template.
        path: PathBuf,
        /// What is wrong, e.g. the modelIdentifier found.
        reason: String,
    },
    /// The memory cannot be replayed by the controller FMU.
    #[error("cannot export the controller: {0}")]
    Memory(String),
    /// The target cannot be written (its directory is checked before the run, the file is
    /// written atomically after it).
    #[error("cannot write the exported controller {path}: {reason}")]
    Target {
        /// The target.
        path: PathBuf,
        /// Why.
        reason: String,
    },
}

/// A checked `IlcController.fmu` template, the run's trajectory as the FMU is to know it,
/// and the target of the export.
#[derive(Debug)]
pub struct ControllerExport {
    template: PathBuf,
    archive: Vec<u8>,
    description: ModelDescription,
    /// The start value of `trajectory`: the template's item `paper` or `csv`.
    trajectory_item: i32,
    /// The content of `resources/trajectory.csv`, for a sampled trajectory.
    trajectory_csv: Option<Vec<u8>>,
    target: PathBuf,
}

impl ControllerExport {
    /// Reads and checks the template (a zip with a valid modelDescription.xml whose
    /// Co-Simulation modelIdentifier is `IlcController` and which has the parameters
    /// `kp1` … `h` and `trajectory`), checks that the controller FMU can follow the run's
    /// `trajectory` and that `target`'s directory exists and is writable; all before a run,
    /// so that a long run does not end in an error.
    ///
    /// `trajectory_file` is the CSV file `trajectory` was read from (`None`: the trajectory
    /// must be the paper's, which the FMU has built in). The file is read now, and must still
    /// hold `trajectory` (the same [`Trajectory::id`]) with two joints, and the template must
    /// know the item `csv`.
    pub fn prepare(
        template: &Path,
        target: &Path,
        trajectory: &dyn Trajectory,
        trajectory_file: Option<&Path>,
    ) -> Result<Self, ExportError> {
        let bad = |reason: String| ExportError::Template {
            path: template.to_owned(),
            reason,
        };
        let archive = atomic_write::read_capped(template, atomic_write::MAX_INPUT_FILE_BYTES)
            .map_err(|e| bad(format!("cannot read it: {e}")))?;
        let mut zip = ZipArchive::new(Cursor::new(archive.as_slice()))
            .map_err(|e| bad(format!("not an FMU (zip archive): {e}")))?;
        let mut xml = Vec::new();
        zip.by_name(DESCRIPTION_ENTRY)
            .map_err(|e| bad(format!("no {DESCRIPTION_ENTRY}: {e}")))?
            .take(MAX_DESCRIPTION_BYTES)
            .read_to_end(&mut xml)
            .map_err(|e| bad(format!("cannot read {DESCRIPTION_ENTRY}: {e}")))?;
        let description = ModelDescription::parse_bytes(&xml)
            .map_err(|e| bad(format!("invalid {DESCRIPTION_ENTRY}: {e}")))?;
        let identifier = description
            .co_simulation
            .as_ref()
            .map(|cs| cs.model_identifier.as_str());
        if identifier != Some(MODEL_IDENTIFIER) {
            let found = identifier.map_or("no Co-Simulation modelIdentifier".to_owned(), |id| {
                format!("modelIdentifier is `{id}`")
            });
            return Err(bad(format!(
                "{found}, not `{MODEL_IDENTIFIER}`: the template must be IlcController.fmu as \
                 `cargo xtask fmu` builds it"
            )));
        }
        let (platform, extension) = PLATFORM;
        let binary = format!("binaries/{platform}/{MODEL_IDENTIFIER}.{extension}");
        match zip.by_name(&binary) {
            Ok(entry) if entry.size() > 0 => {}
            _ => {
                return Err(bad(format!(
                    "no {binary}: the exported FMU could not run on this platform"
                )))
            }
        }
        for name in PARAMETERS.iter().chain(&[TRAJECTORY_PARAMETER]) {
            if description.variable(name).is_none() {
                return Err(bad(format!(
                    "no parameter `{name}` (an IlcController FMU of another version?)"
                )));
            }
        }
        let trajectory_csv = trajectory_file
            .map(|file| sampled_trajectory(file, trajectory))
            .transpose()?;
        let item = if trajectory_csv.is_some() {
            "csv"
        } else {
            let paper = PaperTrajectory::new().id();
            if trajectory.id() != paper {
                return Err(ExportError::Memory(format!(
                    "the controller FMU has only the paper's trajectory ({paper}) built in; \
                     this run follows {}, and no CSV file was given for it",
                    trajectory.id()
                )));
            }
            "paper"
        };
        let trajectory_item = trajectory_item(&description, item).map_err(bad)?;
        if target.is_dir() {
            return Err(ExportError::Target {
                path: target.to_owned(),
                reason: "it is a directory".into(),
            });
        }
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        tempfile::Builder::new()
            .prefix(".ilcosim-export-check")
            .tempfile_in(dir)
            .map_err(|e| ExportError::Target {
                path: target.to_owned(),
                reason: format!("cannot create a file in {}: {e}", dir.display()),
            })?;
        Ok(Self {
            template: template.to_owned(),
            archive,
            description,
            trajectory_item,
            trajectory_csv,
            target: target.to_owned(),
        })
    }

    /// The target file.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Writes the template with `memory` and its start values to the target, atomically.
    pub fn write(&self, memory: &TrialMemory) -> Result<(), ExportError> {
        let bytes = self.archive_with(memory)?;
        atomic_write::write_atomically(&self.target, |out| out.write_all(&bytes)).map_err(|e| {
            ExportError::Target {
                path: self.target.clone(),
                reason: e.to_string(),
            }
        })
    }

    /// The model description with the start values of `memory`.
    fn description_for(&self, memory: &TrialMemory) -> Result<ModelDescription, ExportError> {
        let mut description = self.description.clone();
        for (name, value) in PARAMETERS.iter().zip(start_values(memory)?) {
            match &mut checked_parameter(&mut description, name).ty {
                VariableType::Real(real) => real.start = Some(value),
                other => {
                    return Err(ExportError::Template {
                        path: self.template.clone(),
                        reason: format!("parameter `{name}` is {}, not Real", other.kind()),
                    })
                }
            }
        }
        // An Enumeration: `trajectory_item` checked it in prepare.
        if let VariableType::Enumeration(enumeration) =
            &mut checked_parameter(&mut description, TRAJECTORY_PARAMETER).ty
        {
            enumeration.start = Some(self.trajectory_item);
        }
        let experiment = description
            .default_experiment
            .get_or_insert_with(DefaultExperiment::default);
        experiment.step_size = Some(memory.step());
        description
            .validate()
            .map_err(|e| ExportError::Memory(format!("the start values are invalid: {e}")))?;
        Ok(description)
    }

    /// The exported archive in memory: the template's entries, the new model description
    /// and the memory.
    fn archive_with(&self, memory: &TrialMemory) -> Result<Vec<u8>, ExportError> {
        let template = |reason: String| ExportError::Template {
            path: self.template.clone(),
            reason,
        };
        let xml = self
            .description_for(memory)?
            .to_xml()
            .map_err(|e| ExportError::Memory(format!("cannot write the model description: {e}")))?;
        let json = memory
            .to_json()
            .map_err(|e| ExportError::Memory(format!("cannot write the memory: {e}")))?;
        let mut zip = ZipArchive::new(Cursor::new(self.archive.as_slice()))
            .map_err(|e| template(e.to_string()))?;
        let mut out = ZipWriter::new(Cursor::new(Vec::new()));
        let deflated = SimpleFileOptions::default().compression_method(CompressionMethod::Deflated);
        let zip_error = |e: zip::result::ZipError| template(format!("cannot copy an entry: {e}"));
        for i in 0..zip.len() {
            let entry = zip.by_index_raw(i).map_err(zip_error)?;
            match entry.name() {
                DESCRIPTION_ENTRY => {
                    out.start_file(DESCRIPTION_ENTRY, deflated)
                        .map_err(zip_error)?;
                    out.write_all(xml.as_bytes())
                        .map_err(|e| template(e.to_string()))?;
                }
                // Replaced by the run's memory and trajectory below.
                MEMORY_ENTRY | TRAJECTORY_ENTRY => {}
                _ => out.raw_copy_file(entry).map_err(zip_error)?,
            }
        }
        out.start_file(MEMORY_ENTRY, deflated).map_err(zip_error)?;
        out.write_all(&json).map_err(|e| template(e.to_string()))?;
        out.write_all(b"\n").map_err(|e| template(e.to_string()))?;
        if let Some(csv) = &self.trajectory_csv {
            out.start_file(TRAJECTORY_ENTRY, deflated)
                .map_err(zip_error)?;
            out.write_all(csv).map_err(|e| template(e.to_string()))?;
        }
        Ok(out.finish().map_err(zip_error)?.into_inner())
    }
}

/// The start values of [`PARAMETERS`] for `memory`: its gains Kp, Kv and its step h; an
/// error if the memory is not for the controller FMU's two joints.
fn start_values(memory: &TrialMemory) -> Result<[f64; 5], ExportError> {
    let s = memory.settings();
    match (s.kp.as_slice(), s.kv.as_slice()) {
        ([kp1, kp2], [kv1, kv2]) if memory.n_joints() == 2 => {
            Ok([*kp1, *kp2, *kv1, *kv2, memory.step()])
        }
        _ => Err(ExportError::Memory(format!(
            "the controller FMU has two joints, the memory {}",
            memory.n_joints()
        ))),
    }
}

/// The variable `name` of `description`, which [`ControllerExport::prepare`] checked exists.
fn checked_parameter<'a>(
    description: &'a mut ModelDescription,
    name: &str,
) -> &'a mut model_description::ScalarVariable {
    description
        .model_variables
        .iter_mut()
        .find(|v| v.name == name)
        .expect("checked in prepare")
}

/// The content of `file`, checked to hold `trajectory` (as the run read it) with the
/// controller FMU's two joints.
fn sampled_trajectory(file: &Path, trajectory: &dyn Trajectory) -> Result<Vec<u8>, ExportError> {
    let bad =
        |reason: String| ExportError::Memory(format!("trajectory {}: {reason}", file.display()));
    let bytes = atomic_write::read_capped(file, atomic_write::MAX_INPUT_FILE_BYTES)
        .map_err(|e| bad(format!("cannot read it: {e}")))?;
    let read =
        CsvTrajectory::from_reader(file, bytes.as_slice()).map_err(|e| bad(e.to_string()))?;
    if read.id() != trajectory.id() {
        return Err(bad(format!(
            "it changed since the run read it (now {}, the run follows {})",
            read.id(),
            trajectory.id()
        )));
    }
    if read.n_joints() != 2 {
        return Err(bad(format!(
            "{} joint(s); the controller FMU has two",
            read.n_joints()
        )));
    }
    Ok(bytes)
}

/// The value of the item `name` of the template's `trajectory` Enumeration.
fn trajectory_item(description: &ModelDescription, name: &str) -> Result<i32, String> {
    let variable = description
        .variable(TRAJECTORY_PARAMETER)
        .ok_or_else(|| format!("no parameter `{TRAJECTORY_PARAMETER}`"))?;
    let VariableType::Enumeration(enumeration) = &variable.ty else {
        return Err(format!(
            "parameter `{TRAJECTORY_PARAMETER}` is {}, not Enumeration",
            variable.ty.kind()
        ));
    };
    description
        .enumeration_type(&enumeration.declared_type)
        .and_then(|ty| ty.item_by_name(name))
        .map(|item| item.value)
        .ok_or_else(|| {
            format!(
                "its `{TRAJECTORY_PARAMETER}` has no item `{name}` (an IlcController FMU of \
                 another version?)"
            )
        })
}
