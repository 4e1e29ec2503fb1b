//! `write_atomically` on what is not a plain file: a symbolic link is followed and stays, a
//! dangling one gets its file, and a device or FIFO is written to instead of being replaced
//! by a regular file.

use atomic_write::write_atomically;
use std::fs;
use std::io::{Read, Write};
use std::os::unix::fs::{symlink, FileTypeExt};
use std::path::Path;

fn write(path: &Path, text: &str) {
    write_atomically(path, |out: &mut dyn Write| out.write_all(text.as_bytes())).unwrap();
}

#[test]
fn a_link_stays_and_the_file_it_names_is_replaced() {
    let dir = tempfile::tempdir().unwrap();
    let (file, link) = (dir.path().join("result.csv"), dir.path().join("latest.csv"));
    fs::write(&file, "old").unwrap();
    symlink("result.csv", &link).unwrap();
    write(&link, "new");
    assert!(fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(fs::read_to_string(&file).unwrap(), "new");
    // A dangling link (through a second link) gets the file it names.
    let (missing, chain) = (
        dir.path().join("sub").join("run.csv"),
        dir.path().join("chain"),
    );
    fs::create_dir(dir.path().join("sub")).unwrap();
    symlink("sub/link", &chain).unwrap();
    symlink("run.csv", dir.path().join("sub").join("link")).unwrap();
    write(&chain, "first");
    assert!(fs::symlink_metadata(&chain)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(fs::read_to_string(&missing).unwrap(), "first");
    let mut names: Vec<_> = fs::read_dir(dir.path().join("sub"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["link", "run.csv"], "no temporary file is left");
}

#[test]
fn a_device_or_fifo_is_written_to_not_replaced() {
    let dir = tempfile::tempdir().unwrap();
    // /dev/null through a link, so that a regression replaces the link, not the device.
    let null = dir.path().join("null");
    symlink("/dev/null", &null).unwrap();
    write(&null, "discarded");
    assert!(fs::symlink_metadata(&null)
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(fs::metadata("/dev/null")
        .unwrap()
        .file_type()
        .is_char_device());
    let fifo = dir.path().join("pipe");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(made.success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || {
            let mut text = String::new();
            fs::File::open(&fifo)
                .unwrap()
                .read_to_string(&mut text)
                .unwrap();
            text
        })
    };
    write(&fifo, "through the pipe");
    assert_eq!(reader.join().unwrap(), "through the pipe");
    assert!(fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());
}
