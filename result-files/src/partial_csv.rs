//! A results CSV that reaches disk row by row under a name that says it is partial
//! (`FILE.partial`), renamed to `FILE` only when the run completes: a crash, a kill or an
//! FMU that ends the process keeps the rows computed so far, and never leaves them under
//! the name of a complete result.

use std::fs::{self, File};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use super::result_csv::{header_line, push_row, ColumnKind, RealFormat};

/// `FILE.partial` for `FILE`.
pub fn partial_path(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(".partial");
    PathBuf::from(name)
}

/// A results file being written (see the module documentation).
pub struct PartialCsv {
    file: File,
    partial: PathBuf,
    path: PathBuf,
    kinds: Vec<ColumnKind>,
    format: RealFormat,
    line: String,
}

impl PartialCsv {
    /// Creates `path.partial` with the header of `names` (a result already at `path` is
    /// removed first, so that it cannot pass for this run's).
    pub fn create(
        path: &Path,
        names: &[String],
        kinds: &[ColumnKind],
        format: RealFormat,
    ) -> io::Result<Self> {
        atomic_write::remove_if_present(path)?;
        let partial = partial_path(path);
        let mut file = File::create(&partial)?;
        file.write_all(header_line(names).as_bytes())?;
        Ok(Self {
            file,
            partial,
            path: path.to_owned(),
            kinds: kinds.to_vec(),
            format,
            line: String::new(),
        })
    }

    /// Where the rows are until [`PartialCsv::finish`].
    pub fn partial(&self) -> &Path {
        &self.partial
    }

    /// Appends one row; it is in the file (the page cache) when this returns.
    pub fn push(&mut self, row: &[f64]) -> io::Result<()> {
        self.line.clear();
        push_row(&mut self.line, row, &self.kinds, self.format);
        self.file.write_all(self.line.as_bytes())
    }

    /// The run completed: syncs the file and renames it to its final name.
    pub fn finish(self) -> io::Result<()> {
        self.file.sync_all()?;
        fs::rename(&self.partial, &self.path)?;
        if let Some(dir) = self.path.parent() {
            atomic_write::sync_dir(if dir.as_os_str().is_empty() {
                Path::new(".")
            } else {
                dir
            });
        }
        Ok(())
    }
}
