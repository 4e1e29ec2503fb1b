//! The list of this process's temporary files and directories, which a signal handler
//! removes before it ends the process ([`remove_temporary`]).

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

/// The temporary files and directories of this process.
static TEMPORARY: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn temporary() -> MutexGuard<'static, Vec<PathBuf>> {
    // A panic while the list was locked leaves it usable: it holds only paths.
    TEMPORARY
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Lists `path`, a file or directory this process removes when done with it, for
/// [`remove_temporary`]; [`unlist_temporary`] when it is removed or kept after all.
pub fn list_temporary(path: &Path) {
    temporary().push(path.to_owned());
}

/// Takes `path` off the list of [`list_temporary`].
pub fn unlist_temporary(path: &Path) {
    temporary().retain(|p| p != path);
}

/// Whether `path` is on the list of [`list_temporary`].
pub fn is_listed_temporary(path: &Path) -> bool {
    temporary().iter().any(|p| p == path)
}

/// Removes every listed file and directory (best effort: what cannot be removed stays, as
/// after SIGKILL), for a signal handler that exits the process next. A write in progress
/// loses its temporary file and its target keeps what it held; removing the directory of a
/// loaded library is safe on Unix, where the library stays mapped until the exit.
pub fn remove_temporary() {
    for path in temporary().drain(..) {
        let _ = if path.is_dir() {
            fs::remove_dir_all(path)
        } else {
            fs::remove_file(path)
        };
    }
}

#[cfg(test)]
mod tests {
    // `remove_temporary` removes the listed paths of every test in the binary (those of
    // every atomic write in progress among them), so its tests are the only unit tests of
    // this crate: no other test's write is abandoned.
    use crate::write_atomically;
    use std::fs;
    use std::io::Write;
    use std::path::Path;

    #[test]
    fn writes_in_progress_can_be_abandoned_leaving_their_targets_as_they_were() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("summary.csv");
        fs::write(&target, "old").unwrap();
        let (started, wait) = (
            std::sync::mpsc::channel::<()>(),
            std::sync::mpsc::channel::<()>(),
        );
        let (tell, proceed) = (started.0, wait.1);
        let writer = {
            let target = target.clone();
            std::thread::spawn(move || {
                write_atomically(&target, |out: &mut dyn Write| {
                    out.write_all(b"half")?;
                    tell.send(()).unwrap();
                    proceed.recv().unwrap();
                    Ok(())
                })
            })
        };
        started.1.recv().unwrap();
        let temporary = |dir: &Path| {
            fs::read_dir(dir)
                .unwrap()
                .filter(|e| {
                    e.as_ref()
                        .unwrap()
                        .file_name()
                        .to_string_lossy()
                        .contains(".tmp-")
                })
                .count()
        };
        assert_eq!(temporary(dir.path()), 1, "the write has its temporary file");
        // A listed directory (as cosim lists an unpacked FMU) goes too, with its content.
        let unpacked = dir.path().join("unpacked");
        fs::create_dir_all(unpacked.join("binaries")).unwrap();
        crate::list_temporary(&unpacked);
        crate::remove_temporary();
        assert_eq!(temporary(dir.path()), 0);
        assert!(!unpacked.exists());
        assert!(!crate::is_listed_temporary(&unpacked));
        wait.0.send(()).unwrap();
        // The abandoned write cannot complete; its target is untouched.
        assert!(writer.join().unwrap().is_err());
        assert_eq!(fs::read_to_string(&target).unwrap(), "old");
    }
}
