//! [`UnpackedDir`]: the temporary directory an archive (an FMU or an SSP) was unpacked into.
//! It is removed when dropped, and listed while it lives so that a signal handler, which
//! ends the process without running destructors, can remove it first
//! ([`remove_unpacked`]).

use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};
use tempfile::TempDir;

/// The directories of the live [`UnpackedDir`]s of this process.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn live() -> MutexGuard<'static, Vec<PathBuf>> {
    // A panic while the list was locked leaves it usable: it holds only paths.
    LIVE.lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// An unpacked archive's directory, removed on drop.
#[derive(Debug)]
pub struct UnpackedDir {
    dir: TempDir,
}

impl UnpackedDir {
    /// Takes over `dir` and lists it.
    pub(crate) fn new(dir: TempDir) -> Self {
        live().push(dir.path().to_owned());
        Self { dir }
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        self.dir.path()
    }
}

impl Drop for UnpackedDir {
    /// Unlists the directory; the `TempDir` then removes it.
    fn drop(&mut self) {
        live().retain(|p| p != self.dir.path());
    }
}

/// Removes the directory of every live [`UnpackedDir`] of this process (best effort: an
/// error leaves a directory as SIGKILL would). For a signal handler that exits the process
/// next; removing the directory of a loaded FMU is safe on Unix, where its library stays
/// mapped until the exit.
pub fn remove_unpacked() {
    for dir in live().drain(..) {
        let _ = std::fs::remove_dir_all(dir);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // `remove_unpacked` removes the directories of every test in the binary, so its test is
    // a process of its own: `cosim/tests/ilc_resume.rs` (a signal to `cosim simulate`).
    #[test]
    fn live_directories_are_listed_until_dropped() {
        let dir = UnpackedDir::new(tempfile::tempdir().unwrap());
        let path = dir.path().to_owned();
        assert!(live().contains(&path));
        drop(dir);
        assert!(!path.exists() && !live().contains(&path));
    }
}
