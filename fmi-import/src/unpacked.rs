//! [`UnpackedDir`]: the temporary directory an archive (an FMU or an SSP) was unpacked into.
//! It is removed when dropped, and listed while it lives
//! ([`atomic_write::list_temporary`]) so that a signal handler, which ends the process
//! without running destructors, can remove it first
//! ([`atomic_write::remove_temporary`]).
//!
//! A process that dies inside FMU code (a segfault, an abort, `exit` from `fmi2DoStep`) runs
//! neither. Its directory is named for its process id ([`prefix`]), so the next process that
//! unpacks an archive in the same temporary directory removes it ([`remove_stale`]).

use atomic_write::{list_temporary, unlist_temporary};
use std::os::unix::fs::MetadataExt;
use std::path::Path;
use tempfile::TempDir;

/// What every unpacked directory's name starts with.
const PREFIX: &str = "ilcosim-fmu-";

/// The prefix of this process's unpacked directories: `ilcosim-fmu-<pid>-`.
pub(crate) fn prefix() -> String {
    format!("{PREFIX}{}-", std::process::id())
}

/// Removes the directories `ilcosim-fmu-<pid>-*` in `temp` that belong to user `uid` and
/// whose process no longer runs, and returns them. Best effort: what cannot be read or
/// removed stays. Without `/proc` nothing is removed, as no process could be told alive.
pub(crate) fn remove_stale(temp: &Path, uid: u32) -> Vec<std::path::PathBuf> {
    let proc = Path::new("/proc");
    if !proc.join("self").exists() {
        return Vec::new();
    }
    let Ok(entries) = std::fs::read_dir(temp) else {
        return Vec::new();
    };
    let mut removed = Vec::new();
    for entry in entries.flatten() {
        let name = entry.file_name();
        let pid = name
            .to_str()
            .and_then(|n| n.strip_prefix(PREFIX))
            .and_then(|rest| rest.split_once('-'))
            .and_then(|(pid, _)| pid.parse::<u32>().ok());
        let Some(pid) = pid else { continue };
        let path = entry.path();
        let ours = std::fs::symlink_metadata(&path).is_ok_and(|m| m.is_dir() && m.uid() == uid);
        if ours && !proc.join(pid.to_string()).exists() && std::fs::remove_dir_all(&path).is_ok() {
            removed.push(path);
        }
    }
    removed
}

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

    #[test]
    fn directories_of_ended_processes_are_removed_and_others_kept() {
        let temp = tempfile::tempdir().unwrap();
        let uid = std::fs::metadata(temp.path()).unwrap().uid();
        // A process that has ended: its id is free until the kernel reuses it.
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let ended = child.id();
        child.wait().unwrap();
        let make = |name: String| {
            let path = temp.path().join(name);
            std::fs::create_dir_all(path.join("binaries")).unwrap();
            std::fs::write(path.join("binaries/m.so"), b"x").unwrap();
            path
        };
        let stale = make(format!("{PREFIX}{ended}-a1b2c3"));
        let live = make(format!("{}x9y8z7", prefix()));
        let old_style = make(format!("{PREFIX}Ab3dE9"));
        let other = make(format!("other-{ended}-a1b2c3"));
        let file = temp.path().join(format!("{PREFIX}{ended}-file"));
        std::fs::write(&file, b"not a directory").unwrap();

        assert_eq!(
            remove_stale(temp.path(), uid + 1),
            Vec::<std::path::PathBuf>::new()
        );
        assert!(stale.exists(), "another user's directory stays");
        assert_eq!(remove_stale(temp.path(), uid), vec![stale.clone()]);
        assert!(!stale.exists());
        for kept in [&live, &old_style, &other, &file] {
            assert!(kept.exists(), "{} was removed", kept.display());
        }
    }
}
