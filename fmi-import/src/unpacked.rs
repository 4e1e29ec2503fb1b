//! [`UnpackedDir`]: the temporary directory an archive (an FMU or an SSP) was unpacked into.
//! It is removed when dropped, and listed while it lives
//! ([`atomic_write::list_temporary`]) so that a signal handler, which ends the process
//! without running destructors, can remove it first
//! ([`atomic_write::remove_temporary`]).

use atomic_write::{list_temporary, unlist_temporary};
use std::path::Path;
use tempfile::TempDir;

/// An unpacked archive's directory, removed on drop.
#[derive(Debug)]
pub struct UnpackedDir {
    dir: TempDir,
}

impl UnpackedDir {
    /// Takes over `dir` and lists it.
    pub(crate) fn new(dir: TempDir) -> Self {
        list_temporary(dir.path());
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
        unlist_temporary(self.dir.path());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use atomic_write::is_listed_temporary;

    // `remove_temporary` removes the listed paths of every test in the binary, so its tests
    // are processes of their own: `atomic-write/src/temporary.rs` and
    // `cosim/tests/cosim/ilc_resume.rs` (a signal to `cosim simulate`).
    #[test]
    fn live_directories_are_listed_until_dropped() {
        let dir = UnpackedDir::new(tempfile::tempdir().unwrap());
        let path = dir.path().to_owned();
        assert!(is_listed_temporary(&path));
        drop(dir);
        assert!(!path.exists() && !is_listed_temporary(&path));
    }
}
