//! Atomic file writes, and the list of this process's temporary paths, for every crate of
//! ilcosim that writes results (the controller's trial memory, cosim's results) or unpacks
//! archives (the FMI importer, the SSP reader). Depends on `std` only.
//!
//! [`write_atomically`] writes a temporary file in the target's directory, fsyncs it and
//! renames it over the target. Readers see either the old or the complete new file, never a
//! part. What is not a file is not replaced: a symbolic link is followed to the file it
//! names, and a device, FIFO or socket (`/dev/null`, a named pipe) is written to. A write may
//! skip the fsyncs ([`Flush::PageCache`]) when its caller makes the content durable later
//! ([`sync_file`], [`sync_dir`]), as a database commits a group of transactions with one
//! fsync.
//!
//! [`list_temporary`] lists this process's temporary files and directories: the temporary
//! file of each write in progress, and whatever else a caller lists (unpacked FMUs), so that
//! a signal handler, which exits without running destructors, can remove them first
//! ([`remove_temporary`]).
//!
//! [`read_capped`] reads an input file with a size cap, so that an endless stream is an
//! error naming the limit.

#![warn(missing_docs)]

mod bounded;
mod temporary;

pub use bounded::{read_capped, read_to_string_capped, MAX_INPUT_FILE_BYTES};

pub use temporary::{is_listed_temporary, list_temporary, remove_temporary, unlist_temporary};

use std::fmt;
use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Writing a file (atomically) failed.
#[derive(Debug)]
pub struct WriteError {
    /// The file.
    pub path: PathBuf,
    /// The underlying I/O error.
    pub source: io::Error,
}

impl fmt::Display for WriteError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "cannot write {}: {}", self.path.display(), self.source)
    }
}

impl std::error::Error for WriteError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.source)
    }
}

/// Removes the file `path`; one that does not exist is no error.
pub fn remove_if_present(path: &Path) -> io::Result<()> {
    match fs::remove_file(path) {
        Err(e) if e.kind() != io::ErrorKind::NotFound => Err(e),
        _ => Ok(()),
    }
}

/// How far an atomic write waits for its content to reach the disk.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flush {
    /// fsync the new file before it is renamed over the target, and the directory after:
    /// once the write returns, the new content survives a crash of the operating system or
    /// a power loss.
    Disk,
    /// Rename without fsync: the new content is in the page cache, so it survives the end of
    /// the process (SIGKILL included), but after a crash of the operating system or a power
    /// loss the file may hold its old content, the new one or, on some filesystems, nothing
    /// at all, until [`sync_file`] of the file and [`sync_dir`] of its directory have returned.
    PageCache,
}

/// fsyncs the file `path`: its content reaches the disk.
pub fn sync_file(path: &Path) -> io::Result<()> {
    File::open(path)?.sync_all()
}

/// fsyncs the directory `dir` (best effort: not every filesystem can), so that the names
/// created, renamed or removed in it persist.
pub fn sync_dir(dir: &Path) {
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
}

/// Writes `path` atomically with the bytes `write` produces, durably
/// ([`write_atomically_with`] and [`Flush::Disk`]).
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> Result<(), WriteError> {
    write_atomically_with(path, Flush::Disk, write)
}

/// Writes `path` atomically with the bytes `write` produces.
///
/// The content goes to a hidden temporary file `.<name>.tmp-<pid>-<n>` in the same
/// directory as the file, which is flushed and (with [`Flush::Disk`]) fsynced, then renamed
/// over it; with [`Flush::Disk`] the directory is then fsynced (best effort) so the rename
/// is durable. If `write` or any step fails, the temporary file is removed and the file is
/// left as it was. A symbolic link at `path` stays and the file it names (which need not
/// exist yet) is replaced; a device, FIFO or socket at `path` is opened and written to,
/// since it has no content to keep.
pub fn write_atomically_with(
    path: &Path,
    flush: Flush,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> Result<(), WriteError> {
    let wrap = |source| WriteError {
        path: path.to_owned(),
        source,
    };
    let target = match fs::metadata(path) {
        Ok(m) if m.is_file() => fs::canonicalize(path).map_err(wrap)?,
        // A directory stays `path`: the rename fails and names it.
        Ok(m) if !m.is_dir() => return write_in_place(path, write).map_err(wrap),
        Err(e) if e.kind() == io::ErrorKind::NotFound => link_target(path).map_err(wrap)?,
        Ok(_) | Err(_) => path.to_owned(),
    };
    replace(&target, flush, write).map_err(wrap)
}

/// Writes `path`, which is not a regular file, in place.
fn write_in_place(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> io::Result<()> {
    let mut out = BufWriter::new(OpenOptions::new().write(true).open(path)?);
    write(&mut out)?;
    out.flush()
}

/// Where a file written at `path`, which does not exist, goes: `path` itself, or the
/// (missing) file a dangling symbolic link there names.
fn link_target(path: &Path) -> io::Result<PathBuf> {
    let mut path = path.to_owned();
    // The kernel's limit (MAXSYMLINKS) on links followed in one lookup.
    for _ in 0..40 {
        match fs::symlink_metadata(&path) {
            Ok(m) if m.file_type().is_symlink() => {
                let link = fs::read_link(&path)?;
                path = match path.parent() {
                    Some(dir) => dir.join(link),
                    None => link,
                };
            }
            _ => return Ok(path),
        }
    }
    Err(io::Error::other("too many levels of symbolic links"))
}

/// Replaces the file `path` (not a link) atomically, as [`write_atomically_with`] describes.
fn replace(
    path: &Path,
    flush: Flush,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> io::Result<()> {
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "the path has no file name"))?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_owned(),
        _ => PathBuf::from("."),
    };
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let tmp = dir.join(format!(
        ".{}.tmp-{}-{}",
        name.to_string_lossy(),
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    list_temporary(&tmp);
    let result = (|| {
        let file = OpenOptions::new().write(true).create_new(true).open(&tmp)?;
        let mut out = BufWriter::new(file);
        write(&mut out)?;
        let file = out.into_inner().map_err(io::IntoInnerError::into_error)?;
        if flush == Flush::Disk {
            file.sync_all()?;
        }
        drop(file);
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        // The temporary file may not exist (open failed); nothing else to clean up.
        let _ = fs::remove_file(&tmp);
    }
    unlist_temporary(&tmp);
    result?;
    if flush == Flush::Disk {
        sync_dir(&dir);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_write_to_the_page_cache_replaces_the_file_whole_and_syncs_later() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.txt");
        std::fs::write(&path, "old").unwrap();
        write_atomically_with(&path, Flush::PageCache, |out| out.write_all(b"new")).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(names.len(), 1, "no temporary file is left");
        sync_file(&path).unwrap();
        sync_dir(dir.path());
        let missing = sync_file(&dir.path().join("nothing")).unwrap_err();
        assert_eq!(missing.kind(), io::ErrorKind::NotFound);
        // A failed write leaves the file as it was, as with Flush::Disk.
        let failed =
            write_atomically_with(&path, Flush::PageCache, |_| Err(io::Error::other("no")));
        assert!(failed.is_err());
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
    }
}
