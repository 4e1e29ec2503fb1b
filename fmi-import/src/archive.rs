//! Safe unpacking of `.fmu` zip archives into a temporary directory.
//!
//! Entries that would escape the directory (`..` components, absolute paths, drive letters, NUL
//! bytes), symbolic links and other special files are rejected, and sizes are limited by
//! [`ArchiveLimits`]. Sizes are checked twice: the sizes declared in the archive's headers before
//! anything is written, and the bytes actually produced while decompressing, so an archive whose
//! headers lie cannot bypass the limits.

use std::fs::{self, File, OpenOptions};
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};

use super::unpacked::{self, UnpackedDir};
use zip::ZipArchive;

use super::error::{ImportError, Result};

/// Limits applied while unpacking an FMU.
///
/// The defaults accept every real FMU we know of (binaries compress about 3:1, XML about 20:1)
/// while refusing archives that would fill the disk.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ArchiveLimits {
    /// Maximum number of entries (files and directories). Default 10 000.
    pub max_entries: usize,
    /// Maximum uncompressed size of one entry in bytes. Default 512 MiB.
    pub max_entry_size: u64,
    /// Maximum uncompressed size of all entries together in bytes. Default 1 GiB.
    pub max_total_size: u64,
    /// Maximum ratio of uncompressed to compressed size of an entry. Default 200.
    pub max_compression_ratio: u64,
    /// The ratio limit applies only to entries that have produced more than this many bytes, so
    /// small, very regular files (a few kilobytes of zeros) are accepted. Default 16 MiB.
    pub ratio_threshold: u64,
}

impl Default for ArchiveLimits {
    fn default() -> Self {
        Self {
            max_entries: 10_000,
            max_entry_size: 512 << 20,
            max_total_size: 1 << 30,
            max_compression_ratio: 200,
            ratio_threshold: 16 << 20,
        }
    }
}

/// Size of the chunks in which entries are decompressed and checked.
const CHUNK: usize = 64 << 10;

/// Unpacks the archive at `path` into a new temporary directory, which is removed when the
/// returned [`UnpackedDir`] is dropped (also when unpacking fails half-way).
pub fn unpack(path: &Path, limits: &ArchiveLimits) -> Result<UnpackedDir> {
    let io_error = |source| ImportError::Io {
        path: path.to_owned(),
        source,
    };
    // Looked at before opening: opening a FIFO waits for a writer.
    let metadata = std::fs::metadata(path).map_err(io_error)?;
    if !metadata.is_file() {
        // A device (/dev/zero), FIFO or directory: a zip archive is read from its end.
        return Err(ImportError::NotAFile {
            path: path.to_owned(),
        });
    }
    let file = File::open(path).map_err(io_error)?;
    if metadata.len() == 0 {
        return Err(ImportError::EmptyFile {
            path: path.to_owned(),
        });
    }
    let mut archive =
        ZipArchive::new(io::BufReader::new(file)).map_err(|e| ImportError::NotAZip {
            path: path.to_owned(),
            reason: e.to_string(),
        })?;
    if archive.len() > limits.max_entries {
        return Err(ImportError::TooManyEntries {
            count: archive.len(),
            limit: limits.max_entries,
        });
    }
    let dir = tempfile::Builder::new()
        .prefix(&unpacked::prefix())
        .tempdir()
        .map(UnpackedDir::new)
        .map_err(|source| ImportError::Io {
            path: std::env::temp_dir(),
            source,
        })?;
    if let (Some(temp), Ok(meta)) = (dir.path().parent(), fs::metadata(dir.path())) {
        for stale in unpacked::remove_stale(temp, std::os::unix::fs::MetadataExt::uid(&meta)) {
            log::info!(
                "removed {}: an unpacked archive of a process that ended without removing it",
                stale.display()
            );
        }
    }
    check_headers(&mut archive, path, limits)?;
    let mut total = 0u64;
    for index in 0..archive.len() {
        let mut entry = archive.by_index(index).map_err(|e| ImportError::NotAZip {
            path: path.to_owned(),
            reason: e.to_string(),
        })?;
        let name = entry.name().to_owned();
        let target = dir.path().join(relative_path(&name)?);
        let extract_error = |reason: String| ImportError::Extract {
            entry: name.clone(),
            reason,
        };
        if entry.is_dir() {
            fs::create_dir_all(&target).map_err(|e| extract_error(e.to_string()))?;
            continue;
        }
        if let Some(parent) = target.parent() {
            fs::create_dir_all(parent).map_err(|e| extract_error(e.to_string()))?;
        }
        let mut out = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&target)
            .map_err(|e| match e.kind() {
                io::ErrorKind::AlreadyExists => extract_error("duplicate entry".to_owned()),
                _ => extract_error(e.to_string()),
            })?;
        let compressed = entry.compressed_size();
        copy_limited(&mut entry, &mut out, &name, compressed, &mut total, limits)?;
    }
    Ok(dir)
}

/// Checks names, file types and declared sizes of all entries before anything is extracted.
fn check_headers<R: Read + io::Seek>(
    archive: &mut ZipArchive<R>,
    path: &Path,
    limits: &ArchiveLimits,
) -> Result<()> {
    let mut declared_total = 0u64;
    for index in 0..archive.len() {
        let entry = archive
            .by_index_raw(index)
            .map_err(|e| ImportError::NotAZip {
                path: path.to_owned(),
                reason: e.to_string(),
            })?;
        let name = entry.name();
        relative_path(name)?;
        if let Some(mode) = entry.unix_mode() {
            check_file_type(name, mode)?;
        }
        if entry.size() > limits.max_entry_size {
            return Err(ImportError::EntryTooLarge {
                entry: name.to_owned(),
                size: entry.size(),
                limit: limits.max_entry_size,
            });
        }
        declared_total = declared_total.saturating_add(entry.size());
        if declared_total > limits.max_total_size {
            return Err(ImportError::ArchiveTooLarge {
                entry: name.to_owned(),
                size: declared_total,
                limit: limits.max_total_size,
            });
        }
    }
    Ok(())
}

/// Rejects symbolic links and special files by their Unix mode (entries written on systems
/// without Unix modes have none and are regular files or directories).
fn check_file_type(name: &str, mode: u32) -> Result<()> {
    const TYPE_MASK: u32 = 0o170_000;
    const REGULAR: u32 = 0o100_000;
    const DIRECTORY: u32 = 0o040_000;
    const SYMLINK: u32 = 0o120_000;
    match mode & TYPE_MASK {
        0 | REGULAR | DIRECTORY => Ok(()),
        SYMLINK => Err(ImportError::LinkEntry {
            entry: name.to_owned(),
            kind: "symbolic link".to_owned(),
        }),
        other => Err(ImportError::LinkEntry {
            entry: name.to_owned(),
            kind: format!("special file (mode {other:#o})"),
        }),
    }
}

/// The entry's path relative to the extraction directory, or an error if it could leave it.
pub fn relative_path(name: &str) -> Result<PathBuf> {
    let reject = |reason| {
        Err(ImportError::UnsafeEntryName {
            entry: name.to_owned(),
            reason,
        })
    };
    if name.is_empty() {
        return reject("empty name");
    }
    if name.contains('\0') {
        return reject("the name contains a NUL byte");
    }
    if name.starts_with('/') || name.starts_with('\\') {
        return reject("absolute path");
    }
    let bytes = name.as_bytes();
    if bytes.len() >= 2 && bytes[0].is_ascii_alphabetic() && bytes[1] == b':' {
        return reject("absolute path (drive letter)");
    }
    let mut relative = PathBuf::new();
    for component in name.split(['/', '\\']) {
        match component {
            ".." => {
                return reject("the path contains '..' and could escape the extraction directory")
            }
            "" | "." => {}
            normal => relative.push(normal),
        }
    }
    if relative.as_os_str().is_empty() {
        return reject("the name has no file name component");
    }
    Ok(relative)
}

/// Copies one entry, enforcing the entry, total and ratio limits on the bytes actually produced.
fn copy_limited(
    entry: &mut impl Read,
    out: &mut File,
    name: &str,
    compressed: u64,
    total: &mut u64,
    limits: &ArchiveLimits,
) -> Result<()> {
    let extract_error = |reason: String| ImportError::Extract {
        entry: name.to_owned(),
        reason,
    };
    let mut buffer = vec![0u8; CHUNK];
    let mut written = 0u64;
    loop {
        let n = match entry.read(&mut buffer) {
            Ok(0) => return Ok(()),
            Ok(n) => n,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(extract_error(e.to_string())),
        };
        written += n as u64;
        *total += n as u64;
        if written > limits.max_entry_size {
            return Err(ImportError::EntryTooLarge {
                entry: name.to_owned(),
                size: written,
                limit: limits.max_entry_size,
            });
        }
        if *total > limits.max_total_size {
            return Err(ImportError::ArchiveTooLarge {
                entry: name.to_owned(),
                size: *total,
                limit: limits.max_total_size,
            });
        }
        let ratio = written / compressed.max(1);
        if written > limits.ratio_threshold && ratio > limits.max_compression_ratio {
            return Err(ImportError::CompressionRatio {
                entry: name.to_owned(),
                size: written,
                compressed,
                ratio,
                limit: limits.max_compression_ratio,
            });
        }
        out.write_all(&buffer[..n])
            .map_err(|e| extract_error(e.to_string()))?;
    }
}

/// The names of the entries of `dir` (e.g. of an unpacked archive), sorted; empty if it does
/// not exist. For error messages that say what an archive holds instead.
pub fn entry_names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entry_names_that_leave_the_directory_are_rejected() {
        for bad in [
            "../x",
            "a/../../x",
            "a/..",
            "/etc/passwd",
            "\\x",
            "C:/x",
            "c:x",
            "a\0b",
            "",
            "./",
            "..\\x",
        ] {
            assert!(
                matches!(relative_path(bad), Err(ImportError::UnsafeEntryName { .. })),
                "{bad:?} accepted"
            );
        }
        assert_eq!(
            relative_path("binaries/linux64/M.so").unwrap(),
            Path::new("binaries").join("linux64").join("M.so")
        );
        assert_eq!(
            relative_path("./resources//a.txt").unwrap(),
            Path::new("resources").join("a.txt")
        );
    }

    #[test]
    fn only_regular_files_and_directories_pass_the_type_check() {
        assert!(check_file_type("f", 0o100_644).is_ok());
        assert!(check_file_type("d", 0o040_755).is_ok());
        assert!(check_file_type("dos", 0o644).is_ok());
        let link = check_file_type("l", 0o120_777).unwrap_err().to_string();
        assert!(
            link.contains("'l'") && link.contains("symbolic link"),
            "{link}"
        );
        let fifo = check_file_type("p", 0o010_644).unwrap_err().to_string();
        assert!(fifo.contains("special file (mode 0o10000)"), "{fifo}");
    }
}
