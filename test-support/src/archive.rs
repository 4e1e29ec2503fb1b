//! Zip archives (FMUs, SSPs) written by a test, with entries a well-behaved tool would not
//! write (symbolic links, directories, bombs) among them.

use std::io::Write;
use std::path::{Path, PathBuf};

use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipWriter};

/// One entry of a test archive.
pub enum Entry<'a> {
    /// A regular file, deflated.
    File(&'a str, &'a [u8]),
    /// A directory entry.
    Dir(&'a str),
    /// A symbolic link to `target`.
    Symlink(&'a str, &'a str),
}

/// Writes a zip archive with `entries` to `dir/name` and returns its path.
pub fn write_zip(dir: &Path, name: &str, entries: &[Entry]) -> PathBuf {
    let path = dir.join(name);
    let mut zip = ZipWriter::new(std::fs::File::create(&path).unwrap());
    let options = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .unix_permissions(0o644);
    for entry in entries {
        match entry {
            Entry::File(name, bytes) => {
                zip.start_file(*name, options).unwrap();
                zip.write_all(bytes).unwrap();
            }
            Entry::Dir(name) => zip.add_directory(*name, options).unwrap(),
            Entry::Symlink(name, target) => zip.add_symlink(*name, *target, options).unwrap(),
        }
    }
    zip.finish().unwrap();
    path
}
