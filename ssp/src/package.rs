//! Opening an SSP: an `.ssp` archive (unpacked with the importer's safe unpacking) or a plain
//! `.ssd` file, and resolving the relative URIs of component and parameter sources.

use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};

use fmi_import::UnpackedDir;

use super::error::{Result, SspError};
use super::model::SystemStructure;
use super::read::read_ssd;
use fmi_import::{archive_entry_names, archive_entry_path, unpack_archive, ArchiveLimits};

/// The name of the default SSD at the root of an `.ssp` archive.
pub const SYSTEM_STRUCTURE: &str = "SystemStructure.ssd";

/// An opened system: its structure, the warnings of reading it (ignored content, never
/// silently), and the unpacked archive its paths point into, which lives as long as this.
#[derive(Debug)]
pub struct Ssp {
    /// The system structure with sources resolved.
    pub structure: SystemStructure,
    /// What was read but ignored, one message each (file, line and element named).
    pub warnings: Vec<String>,
    /// The unpacked `.ssp` (`None` for a plain `.ssd`).
    unpacked: Option<UnpackedDir>,
}

impl Ssp {
    /// The directory an `.ssp` was unpacked into (removed when this is dropped); `None` for a
    /// plain `.ssd` file.
    pub fn unpacked_dir(&self) -> Option<&Path> {
        self.unpacked.as_ref().map(UnpackedDir::path)
    }
}

/// Reads the system at `path`: an `.ssp` archive (recognized by its zip signature, whatever
/// its extension) whose `SystemStructure.ssd` is read, or an `.ssd` file.
///
/// Relative sources resolve against the SSD's directory: inside the unpacked archive for an
/// `.ssp` (where they must stay inside it), next to the file for an `.ssd` (where `..` and
/// absolute paths are allowed: the files are the user's own).
pub fn read(path: impl AsRef<Path>) -> Result<Ssp> {
    let path = path.as_ref();
    let mut warnings = Vec::new();
    if is_zip(path)? {
        let dir = unpack_archive(path, &ArchiveLimits::default()).map_err(|source| {
            SspError::Archive {
                path: path.to_owned(),
                source: Box::new(source),
            }
        })?;
        let ssd = dir.path().join(SYSTEM_STRUCTURE);
        if !ssd.is_file() {
            return Err(SspError::MissingSsd {
                path: path.to_owned(),
                entries: list_dir(dir.path()),
            });
        }
        let base = Base {
            dir: dir.path().to_owned(),
            archive: true,
        };
        let structure = read_ssd(&ssd, &base, &mut warnings)?;
        Ok(Ssp {
            structure,
            warnings,
            unpacked: Some(dir),
        })
    } else {
        let dir = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .to_owned();
        let base = Base {
            dir,
            archive: false,
        };
        let structure = read_ssd(path, &base, &mut warnings)?;
        Ok(Ssp {
            structure,
            warnings,
            unpacked: None,
        })
    }
}

/// Whether the file starts with a zip signature (local file header or empty archive).
fn is_zip(path: &Path) -> Result<bool> {
    let mut head = [0u8; 4];
    let mut file = fs::File::open(path).map_err(|source| SspError::Io {
        path: path.to_owned(),
        source,
    })?;
    let n = file.read(&mut head).map_err(|source| SspError::Io {
        path: path.to_owned(),
        source,
    })?;
    Ok(n == 4 && (head == *b"PK\x03\x04" || head == *b"PK\x05\x06"))
}

/// The sorted top-level entries of `dir`, comma-separated.
fn list_dir(dir: &Path) -> String {
    let names = archive_entry_names(dir);
    if names.is_empty() {
        "none".to_owned()
    } else {
        names.join(", ")
    }
}

/// What relative URIs resolve against.
#[derive(Debug, Clone)]
pub(crate) struct Base {
    /// The SSD's directory.
    pub dir: PathBuf,
    /// Whether `dir` is an unpacked archive (sources must stay inside).
    pub archive: bool,
}

impl Base {
    /// The existing file `uri` refers to, or the reason it cannot be used (to follow
    /// "source '…' ").
    pub(crate) fn resolve(&self, uri: &str) -> std::result::Result<PathBuf, String> {
        if uri.is_empty() {
            return Err("is empty".to_owned());
        }
        if let Some(scheme) = scheme(uri) {
            return Err(format!(
                "is an absolute URI (scheme '{scheme}:'); only relative paths are supported"
            ));
        }
        if uri.contains('#') || uri.contains('?') {
            return Err(
                "has a fragment or query ('#', '?'), which is not supported: reference a file"
                    .to_owned(),
            );
        }
        let decoded = percent_decode(uri)?;
        let path = if self.archive {
            let relative = archive_entry_path(&decoded).map_err(|e| e.to_string())?;
            self.dir.join(relative)
        } else {
            self.dir.join(&decoded)
        };
        if path.is_file() {
            Ok(path)
        } else {
            Err(format!("does not exist (looked for {})", path.display()))
        }
    }
}

/// The scheme of an absolute URI (`http` in `http://…`), if `uri` has one.
fn scheme(uri: &str) -> Option<&str> {
    let (scheme, _) = uri.split_once(':')?;
    let mut chars = scheme.chars();
    let first = chars.next()?;
    (first.is_ascii_alphabetic()
        && chars.all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.')))
    .then_some(scheme)
}

/// Decodes `%XX` escapes (RFC 3986); the result must be UTF-8.
fn percent_decode(uri: &str) -> std::result::Result<String, String> {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok())
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| format!("has an invalid percent escape at byte {i}"))?;
            out.push(hex);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| "decodes to invalid UTF-8".to_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uris_are_relative_paths_with_percent_escapes() {
        let dir = tempfile::tempdir().unwrap();
        fs::create_dir(dir.path().join("resources")).unwrap();
        fs::write(dir.path().join("resources/a b.fmu"), b"x").unwrap();
        let archive = Base {
            dir: dir.path().to_owned(),
            archive: true,
        };
        assert_eq!(
            archive.resolve("resources/a%20b.fmu").unwrap(),
            dir.path().join("resources/a b.fmu")
        );
        for (uri, why) in [
            ("http://x/a.fmu", "scheme 'http:'"),
            ("file:///a.fmu", "scheme 'file:'"),
            ("#sub", "fragment"),
            ("../a.fmu", "could escape"),
            ("/etc/passwd", "absolute path"),
            ("resources/missing.fmu", "does not exist"),
            ("a%2", "invalid percent escape"),
            ("", "is empty"),
        ] {
            let err = archive.resolve(uri).unwrap_err();
            assert!(err.contains(why), "{uri}: {err}");
        }
        let plain = Base {
            dir: dir.path().join("resources"),
            archive: false,
        };
        assert_eq!(
            plain.resolve("../resources/a%20b.fmu").unwrap(),
            dir.path().join("resources/../resources/a b.fmu")
        );
    }
}
