//! Reading an FMU's shared library as a file, without loading it: is it a complete ELF
//! shared object for this machine, and which FMI functions does it export?
//!
//! [`Library::load`](crate::raw::Library::load) checks this before `dlopen`, so a truncated
//! library (which the loader would map and then fault on, SIGBUS) or one built for another
//! architecture is an [`ImportError`] naming the file; `cosim inspect` lists the exported
//! symbols from here and never runs the FMU's code.

use std::path::Path;

use object::read::elf::{ElfFile, FileHeader, ProgramHeader};
use object::{Architecture, Endianness, FileKind, Object, ObjectKind, ObjectSection, ObjectSymbol};

use super::error::{ImportError, Result};
use super::library::FMI2_CS_FUNCTIONS;

/// The architecture this importer can load libraries of.
#[cfg(target_arch = "x86_64")]
const HOST: Architecture = Architecture::X86_64;
/// The architecture this importer can load libraries of.
#[cfg(target_arch = "aarch64")]
const HOST: Architecture = Architecture::Aarch64;
/// The architecture this importer can load libraries of.
#[cfg(target_arch = "x86")]
const HOST: Architecture = Architecture::I386;

/// What the ELF file of a shared library says about it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LibraryImage {
    /// The exported (defined, global) dynamic symbols whose names start with `fmi2`, sorted.
    pub fmi_symbols: Vec<String>,
}

impl LibraryImage {
    /// The FMI 2.0 Co-Simulation functions ([`FMI2_CS_FUNCTIONS`]) the library does not
    /// export, in the standard's order.
    pub fn missing_functions(&self) -> Vec<&'static str> {
        FMI2_CS_FUNCTIONS
            .iter()
            .copied()
            .filter(|f| !self.fmi_symbols.iter().any(|s| s == f))
            .collect()
    }
}

/// Reads `file` (shown in errors as `shown`) as an ELF shared object: every loadable segment
/// and every section must lie inside the file (a truncated library is refused), and its
/// machine must be this one's.
pub fn read_library(file: &Path, shown: &str) -> Result<LibraryImage> {
    let data = std::fs::read(file).map_err(|source| ImportError::Io {
        path: file.to_owned(),
        source,
    })?;
    let unusable = |reason: String| ImportError::UnusableLibrary {
        path: shown.to_owned(),
        size: data.len() as u64,
        reason,
    };
    let image = match FileKind::parse(&*data) {
        Ok(FileKind::Elf64) => read_elf::<object::elf::FileHeader64<Endianness>>(&data, shown),
        Ok(FileKind::Elf32) => read_elf::<object::elf::FileHeader32<Endianness>>(&data, shown),
        Ok(kind) => Err(unusable(format!("it is a {kind:?} file, not ELF"))),
        Err(e) => Err(unusable(format!("it is not an ELF file ({e})"))),
    }?;
    Ok(image)
}

/// [`read_library`] for one ELF class.
fn read_elf<Elf: FileHeader<Endian = Endianness>>(
    data: &[u8],
    shown: &str,
) -> Result<LibraryImage> {
    let unusable = |reason: String| ImportError::UnusableLibrary {
        path: shown.to_owned(),
        size: data.len() as u64,
        reason,
    };
    let elf = ElfFile::<Elf>::parse(data)
        .map_err(|e| unusable(format!("its ELF headers are invalid or cut short ({e})")))?;
    if elf.architecture() != HOST {
        return Err(ImportError::ForeignArchitecture {
            path: shown.to_owned(),
            found: format!("{:?}", elf.architecture()),
            expected: format!("{HOST:?}"),
        });
    }
    if elf.kind() != ObjectKind::Dynamic {
        return Err(unusable(format!(
            "it is an ELF {:?} file, not a shared object",
            elf.kind()
        )));
    }
    let endian = elf.endian();
    for segment in elf.elf_program_headers() {
        let end = segment
            .p_offset(endian)
            .into()
            .checked_add(segment.p_filesz(endian).into());
        if end.is_none_or(|end| end > data.len() as u64) {
            return Err(unusable(format!(
                "a loadable segment ends at byte {} beyond the end of the file (truncated?)",
                end.map_or("overflow".to_owned(), |e| e.to_string())
            )));
        }
    }
    for section in elf.sections() {
        if let Err(e) = section.data() {
            return Err(unusable(format!(
                "section {} lies outside the file (truncated?): {e}",
                section.name().unwrap_or("?")
            )));
        }
    }
    let mut fmi_symbols: Vec<String> = elf
        .dynamic_symbols()
        .filter(|s| s.is_definition() && s.is_global())
        .filter_map(|s| s.name().ok().map(str::to_owned))
        .filter(|name| name.starts_with("fmi2"))
        .collect();
    fmi_symbols.sort();
    fmi_symbols.dedup();
    Ok(LibraryImage { fmi_symbols })
}
