//! `remove_temporary`, which removes the listed temporary files and directories of the
//! process (those of every atomic write in progress among them): alone in its test binary,
//! so that no other test's write is abandoned.

use controller::atomic::write_atomically;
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
    controller::atomic::list_temporary(&unpacked);
    controller::atomic::remove_temporary();
    assert_eq!(temporary(dir.path()), 0);
    assert!(!unpacked.exists());
    assert!(!controller::atomic::is_listed_temporary(&unpacked));
    wait.0.send(()).unwrap();
    // The abandoned write cannot complete; its target is untouched.
    assert!(writer.join().unwrap().is_err());
    assert_eq!(fs::read_to_string(&target).unwrap(), "old");
}
