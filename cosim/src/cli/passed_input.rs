//! The `--input` CSV of `cosim simulate --isolate` and `cosim run --isolate`, and the
//! `--trajectory` CSV of `cosim ilc --isolate`'s plant, read once, by the master, and passed
//! to its workers.
//!
//! The workers parse the master's own arguments again, but they must not read such a file
//! again: a FIFO, `/dev/stdin` or `<(cmd)` is empty (or gone) after the master read it, and a
//! file changed in between would give a worker other values than the master checked. So the
//! master reads the file once ([`read`]), parses it, and puts the text it read into a sealed
//! `memfd` ([`PassedInput`]: writing, growing, shrinking and further seals are refused, so no
//! process, not even an FMU in an earlier component's worker, can change it), which the
//! workers it spawns inherit at the descriptor `--input-fd N` names. Each worker reads that
//! text ([`receive`], [`received`]) and parses it as the master did, naming the file's path
//! in any message, so its table (or trajectory) is the master's. Nothing is on a file system: nothing is left
//! behind however the master or a worker ends, and the master closes its descriptor once
//! its workers have greeted it (they read the text during their set-up).

use anyhow::Context;
use clap::Args;
use cosim::master::InputTable;
use std::ffi::OsString;
use std::fs::File;
use std::io::Write;
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd};
use std::os::unix::fs::FileExt;
use std::path::Path;

/// The lowest descriptor the workers inherit the input at: above those the worker's spawn
/// sets up itself (0–2, and the shared memory at 3, `slave_host::isolate`).
const LOWEST_FD: libc::c_int = 10;

/// The seals of the input's `memfd`: its content can no longer change.
const SEALS: libc::c_int =
    libc::F_SEAL_SEAL | libc::F_SEAL_SHRINK | libc::F_SEAL_GROW | libc::F_SEAL_WRITE;

/// An `--input` CSV as the master read it: its text and the table parsed from it.
pub(super) struct ReadInput {
    /// The bytes read, for the workers.
    pub(super) text: String,
    /// The table parsed from them.
    pub(super) table: InputTable,
}

/// Reads and parses the `--input` CSV at `path`, once.
pub(super) fn read(path: Option<&Path>) -> anyhow::Result<Option<ReadInput>> {
    let Some(path) = path else {
        return Ok(None);
    };
    let text = InputTable::read_csv_text(path)?;
    let table = InputTable::from_csv_text(&text, path)?;
    Ok(Some(ReadInput { text, table }))
}

/// The worker's hidden option naming the descriptor of the input the master passed.
#[derive(Debug, Clone, Args)]
pub struct InputFdArg {
    /// The descriptor at which the master passed the text of `--input` (ilc: `--trajectory`)
    /// (internal).
    #[arg(long = "input-fd", value_name = "FD", hide = true)]
    input_fd: Option<libc::c_int>,
}

/// The content of a file the master read in a sealed `memfd` that the processes the master
/// spawns while it lives inherit; closed when dropped.
pub(super) struct PassedInput {
    /// Not closed on exec, at [`LOWEST_FD`] or above.
    inherited: OwnedFd,
}

impl PassedInput {
    /// Puts `bytes` into a new sealed `memfd` with a descriptor the workers inherit.
    pub(super) fn new(bytes: &[u8]) -> anyhow::Result<Self> {
        let cannot = "cannot pass the file the master read to the isolated processes";
        // SAFETY: memfd_create with a static name; the descriptor is then owned.
        let fd = unsafe {
            libc::memfd_create(
                c"cosim-input".as_ptr(),
                libc::MFD_CLOEXEC | libc::MFD_ALLOW_SEALING,
            )
        };
        if fd < 0 {
            return Err(std::io::Error::last_os_error()).context(cannot);
        }
        // SAFETY: a fresh descriptor nobody else owns.
        let mut file = File::from(unsafe { OwnedFd::from_raw_fd(fd) });
        file.write_all(bytes).context(cannot)?;
        // SAFETY: fcntl on the descriptor `file` owns; F_DUPFD returns a new one, owned below.
        let inherited = unsafe {
            if libc::fcntl(file.as_raw_fd(), libc::F_ADD_SEALS, SEALS) != 0 {
                return Err(std::io::Error::last_os_error()).context(cannot);
            }
            // F_DUPFD, unlike F_DUPFD_CLOEXEC, leaves the copy open across exec.
            let copy = libc::fcntl(file.as_raw_fd(), libc::F_DUPFD, LOWEST_FD);
            if copy < 0 {
                return Err(std::io::Error::last_os_error()).context(cannot);
            }
            OwnedFd::from_raw_fd(copy)
        };
        Ok(Self { inherited })
    }

    /// The worker's arguments naming it: `--input-fd N`.
    pub(super) fn args(&self) -> [OsString; 2] {
        [
            "--input-fd".into(),
            self.inherited.as_raw_fd().to_string().into(),
        ]
    }
}

/// The worker's side: the table of `--input` `path` from the text the master passed at
/// `fd`'s descriptor (read there, not from `path`, which only names it in messages), or
/// `None` when the master's command had no `--input`.
pub(super) fn receive(path: Option<&Path>, fd: &InputFdArg) -> anyhow::Result<Option<InputTable>> {
    received("--input", path, fd)?
        .map(|(path, bytes)| Ok(InputTable::from_csv_text(&String::from_utf8(bytes)?, path)?))
        .transpose()
}

/// The worker's side: `path`, the file of the master's `option`, with its content as the
/// master read it and passed it at `fd`'s descriptor, or `None` when the master's command had
/// no such file.
pub(super) fn received<'a>(
    option: &str,
    path: Option<&'a Path>,
    fd: &InputFdArg,
) -> anyhow::Result<Option<(&'a Path, Vec<u8>)>> {
    let (path, fd) = match (path, fd.input_fd) {
        (None, None) => return Ok(None),
        (Some(path), Some(fd)) => (path, fd),
        (Some(_), None) => anyhow::bail!("{option} needs --input-fd in an isolated process"),
        (None, Some(_)) => anyhow::bail!("--input-fd without {option}"),
    };
    let bytes = read_sealed(fd).with_context(|| {
        format!("cannot read the {option} file the master passed at descriptor {fd}")
    })?;
    Ok(Some((path, bytes)))
}

/// The content of the sealed `memfd` at descriptor `fd`, which this process then closes.
fn read_sealed(fd: libc::c_int) -> anyhow::Result<Vec<u8>> {
    // SAFETY: F_GET_SEALS only reads the seals of `fd` (an error when it is not open or not a
    // memfd that allows sealing).
    let seals = unsafe { libc::fcntl(fd, libc::F_GET_SEALS) };
    if seals < 0 {
        return Err(std::io::Error::last_os_error().into());
    }
    anyhow::ensure!(
        seals & SEALS == SEALS,
        "it is not sealed against changes (seals {seals:#x})"
    );
    // SAFETY: an open descriptor (F_GET_SEALS succeeded) that the master passed to this
    // process alone, which nothing else here uses.
    let file = File::from(unsafe { OwnedFd::from_raw_fd(fd) });
    let len = file.metadata()?.len();
    anyhow::ensure!(
        len <= atomic_write::MAX_INPUT_FILE_BYTES,
        "{len} bytes, more than the limit of {}",
        atomic_write::MAX_INPUT_FILE_BYTES
    );
    let mut bytes = vec![0; usize::try_from(len)?];
    // At offset 0 whatever the shared file offset (the master's write moved it).
    file.read_exact_at(&mut bytes, 0)?;
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A copy of the passed input's descriptor, as a worker inherits one of its own.
    fn inherited_copy(passed: &PassedInput) -> libc::c_int {
        // SAFETY: duplicates a descriptor `passed` owns; the copy is the caller's.
        let copy = unsafe { libc::fcntl(passed.inherited.as_raw_fd(), libc::F_DUPFD, LOWEST_FD) };
        assert!(copy >= LOWEST_FD, "{}", std::io::Error::last_os_error());
        copy
    }

    #[test]
    fn the_workers_read_the_text_the_master_passed_and_nobody_can_change_it() {
        let text = "time,u\n0,1\n0.5,2\n";
        let passed = PassedInput::new(text.as_bytes()).unwrap();
        let fd: libc::c_int = passed.args()[1].to_str().unwrap().parse().unwrap();
        assert!(fd >= LOWEST_FD);
        // SAFETY: F_GETFD of the descriptor `passed` owns.
        let flags = unsafe { libc::fcntl(fd, libc::F_GETFD) };
        assert_eq!(flags & libc::FD_CLOEXEC, 0, "inherited across exec");
        // Two workers each read it whole, whatever the file offset.
        assert_eq!(
            read_sealed(inherited_copy(&passed)).unwrap(),
            text.as_bytes()
        );
        assert_eq!(
            read_sealed(inherited_copy(&passed)).unwrap(),
            text.as_bytes()
        );
        // Writing (as a hostile FMU in a worker might) and resizing are refused.
        let copy = inherited_copy(&passed);
        // SAFETY: the copy is this test's.
        let file = File::from(unsafe { OwnedFd::from_raw_fd(copy) });
        let write = file.write_at(b"x", 0).unwrap_err();
        assert_eq!(write.raw_os_error(), Some(libc::EPERM), "{write}");
        assert!(file.set_len(1).is_err());
        assert_eq!(
            read_sealed(inherited_copy(&passed)).unwrap(),
            text.as_bytes()
        );
        let table = receive(
            Some(Path::new("in.csv")),
            &InputFdArg {
                input_fd: Some(inherited_copy(&passed)),
            },
        )
        .unwrap()
        .unwrap();
        assert_eq!(table.names(), ["u"]);
    }

    #[test]
    fn a_descriptor_that_is_no_sealed_memfd_is_refused() {
        // SAFETY: memfd_create with a static name; the descriptor is then owned by `file`.
        let unsealed = unsafe { libc::memfd_create(c"test".as_ptr(), libc::MFD_ALLOW_SEALING) };
        assert!(unsealed >= 0);
        // SAFETY: as above.
        let file = File::from(unsafe { OwnedFd::from_raw_fd(unsealed) });
        // SAFETY: a copy for read_sealed to own.
        let copy = unsafe { libc::fcntl(file.as_raw_fd(), libc::F_DUPFD_CLOEXEC, LOWEST_FD) };
        let error = read_sealed(copy).unwrap_err().to_string();
        assert!(error.contains("not sealed against changes"), "{error}");
        // SAFETY: the copy is still open (read_sealed refused it before taking it).
        unsafe { libc::close(copy) };
        // A descriptor that is not open.
        assert!(read_sealed(1_000_000).is_err());
        // --input and --input-fd come together.
        let none = InputFdArg { input_fd: None };
        assert!(receive(None, &none).unwrap().is_none());
        let error = receive(Some(Path::new("in.csv")), &none).unwrap_err();
        assert!(error.to_string().contains("needs --input-fd"), "{error}");
    }
}
