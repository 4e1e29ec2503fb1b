//! [`WorkerProcess`]: the child process that hosts an FMU instance, as the master sees it:
//! started in a process group of its own (a terminal's Ctrl-C reaches only the master, which
//! decides when the worker ends) with `PR_SET_PDEATHSIG` = SIGKILL (a master that dies, even
//! by SIGKILL, takes it along), its `TMPDIR` a directory of the master's (listed with
//! [`atomic_write::list_temporary`]), so that whatever the worker leaves there, e.g. the FMU
//! it unpacked when it was killed, is removed by the master; the shared memory it talks
//! through (`mailbox`, `progress`), with waits for its answers that notice its end and a
//! call's timeout, or, for a service (`service`), pipes on its stdin and stdout; and its
//! end, waited for with a deadline and forced by SIGKILL.

use super::mailbox::{self, Mailbox, WaitFailure};
use super::progress::Progress;
use super::shared::{self, Mapping};
use std::ffi::OsString;
use std::io;
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::Path;
use std::process::{Child, ChildStdin, ChildStdout, Command, ExitStatus, Stdio};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// How long the master sleeps at most, waiting for an answer, before it looks whether the
/// worker ended or the call timed out: how late a crash is noticed.
const MASTER_SLICE: Duration = Duration::from_millis(10);

/// What the worker's stdin and stdout are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum WorkerStdio {
    /// `/dev/null`: it talks through the mailbox.
    Null,
    /// Pipes, which the master takes ([`WorkerProcess::take_pipes`]).
    Piped,
}

/// The running worker: the shared memory, its temporary directory and the process.
pub(super) struct WorkerProcess {
    child: Child,
    mailbox: Mailbox,
    /// What it is doing.
    progress: Progress,
    /// Whether the worker was told to end.
    closed: bool,
    /// The worker's `TMPDIR`, removed once the worker has ended.
    tmpdir: Option<tempfile::TempDir>,
    /// How it ended, once known.
    status: Option<ExitStatus>,
}

impl WorkerProcess {
    /// Starts `program args` as a worker with `stdio` on its stdin and stdout.
    pub(super) fn spawn(program: &Path, args: &[OsString], stdio: WorkerStdio) -> io::Result<Self> {
        let tmpdir = tempfile::Builder::new()
            .prefix("cosim-isolated-")
            .tempdir()?;
        atomic_write::list_temporary(tmpdir.path());
        let parent = std::process::id();
        let map = match Mapping::create(mailbox::LEN) {
            Ok(map) => Arc::new(map),
            Err(e) => {
                atomic_write::unlist_temporary(tmpdir.path());
                return Err(e);
            }
        };
        let mailbox = Mailbox::new(map.clone());
        // The set-up's batch, empty: the worker answers it with its greeting. The set-up is
        // call 0 from now on (the worker begins it again once it runs), so that a worker
        // that hangs before it can say so is timed too.
        mailbox.post_requests(mailbox::SET_UP_BATCH, 0, &[]);
        let progress = Progress::new(map.clone());
        progress.begin(0);
        let map_fd = map.raw_fd();
        let mut command = Command::new(program);
        command
            .args(args)
            .env("TMPDIR", tmpdir.path())
            .env(shared::ENV, shared::FD.to_string())
            .stdin(piped_if(stdio))
            .stdout(piped_if(stdio))
            .stderr(Stdio::inherit())
            .process_group(0);
        // SAFETY: dup2, fcntl, prctl and getppid are async-signal-safe and touch no memory
        // of the parent.
        unsafe {
            command.pre_exec(move || {
                // The copy at FD is not closed on exec, unlike the original (dup2 onto
                // itself would keep the close-on-exec flag: clear it instead).
                let kept = if map_fd == shared::FD {
                    libc::fcntl(map_fd, libc::F_SETFD, 0)
                } else {
                    libc::dup2(map_fd, shared::FD)
                };
                if kept < 0 {
                    return Err(io::Error::last_os_error());
                }
                if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL) != 0 {
                    return Err(io::Error::last_os_error());
                }
                // The master may have died before the prctl: then nobody waits for us.
                if libc::getppid() as u32 != parent {
                    libc::_exit(1);
                }
                Ok(())
            });
        }
        let child = match command.spawn() {
            Ok(child) => child,
            Err(e) => {
                atomic_write::unlist_temporary(tmpdir.path());
                return Err(e);
            }
        };
        Ok(Self {
            child,
            mailbox,
            progress,
            closed: false,
            tmpdir: Some(tmpdir),
            status: None,
        })
    }

    /// The worker's stdin and stdout, once, if it was spawned with [`WorkerStdio::Piped`].
    pub(super) fn take_pipes(&mut self) -> Option<(ChildStdin, ChildStdout)> {
        Some((self.child.stdin.take()?, self.child.stdout.take()?))
    }

    /// Sends batch `batch` of requests (`bytes`, at most [`mailbox::AREA`]) whose first call
    /// is number `first`.
    pub(super) fn post(&mut self, batch: u32, first: u64, bytes: &[u8]) {
        self.mailbox.post_requests(batch, first, bytes);
    }

    /// What the worker is doing.
    pub(super) fn progress(&self) -> &Progress {
        &self.progress
    }

    /// Waits for the answer to `batch` (at most `limit` bytes) and copies it into `out`,
    /// until `timeout` after the worker began its latest call (a wait outlasts the timeout
    /// while the worker goes on beginning calls), or until the worker ends.
    pub(super) fn wait_answer(
        &mut self,
        batch: u32,
        limit: usize,
        timeout: Option<Duration>,
        out: &mut Vec<u8>,
    ) -> Result<(), WaitFailure> {
        let (child, progress) = (&mut self.child, &self.progress);
        let mut ended = None;
        let check = || {
            match child.try_wait() {
                Ok(None) => {}
                Ok(Some(status)) => {
                    ended = Some(status);
                    return Err(WaitFailure::Ended);
                }
                Err(_) => return Err(WaitFailure::Ended),
            }
            let Some(timeout) = timeout else {
                return Ok(MASTER_SLICE);
            };
            let left = (progress.last_began() + timeout).saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Err(WaitFailure::TimedOut);
            }
            Ok(left.min(MASTER_SLICE))
        };
        let answer = self.mailbox.wait_answer(batch, limit, check, out);
        if let Some(status) = ended {
            self.status = Some(status);
            self.remove_tmpdir();
        }
        answer
    }

    /// Tells the worker to end and waits for it until `deadline`, killing it when the
    /// deadline passes; returns how it ended and whether it had to be killed.
    pub(super) fn close(&mut self, deadline: Option<Instant>) -> io::Result<(ExitStatus, bool)> {
        if !std::mem::replace(&mut self.closed, true) {
            self.mailbox.close();
        }
        if let Some(status) = self.status {
            return Ok((status, false));
        }
        let mut killed = false;
        let status = loop {
            if let Some(status) = self.child.try_wait()? {
                break status;
            }
            match deadline {
                Some(deadline) if Instant::now() >= deadline => {
                    self.kill();
                    killed = true;
                }
                Some(_) => std::thread::sleep(Duration::from_millis(1)),
                None => break self.child.wait()?,
            }
        };
        self.status = Some(status);
        self.remove_tmpdir();
        Ok((status, killed))
    }

    /// Kills the worker (SIGKILL) and reaps it.
    pub(super) fn kill(&mut self) {
        self.closed = true;
        let _ = self.child.kill();
        if let Ok(status) = self.child.wait() {
            self.status = Some(status);
        }
        self.remove_tmpdir();
    }

    /// Removes the worker's `TMPDIR` (and unlists it), once the worker has ended.
    fn remove_tmpdir(&mut self) {
        if let Some(dir) = self.tmpdir.take() {
            atomic_write::unlist_temporary(dir.path());
        }
    }
}

impl Drop for WorkerProcess {
    /// A worker still running is told to end, and killed if it has not after a second: no
    /// worker outlives its master's proxy, and its `TMPDIR` goes with it.
    fn drop(&mut self) {
        if self.status.is_none() {
            let _ = self.close(Some(Instant::now() + Duration::from_secs(1)));
        }
        self.remove_tmpdir();
    }
}

/// A pipe for [`WorkerStdio::Piped`], else `/dev/null`.
fn piped_if(stdio: WorkerStdio) -> Stdio {
    match stdio {
        WorkerStdio::Null => Stdio::null(),
        WorkerStdio::Piped => Stdio::piped(),
    }
}

/// How a process ended: `killed by signal 11 (SIGSEGV)` or `exit status 70`.
pub(super) fn describe(status: ExitStatus) -> String {
    match (status.signal(), status.code()) {
        (Some(signal), _) => {
            let name = match signal {
                libc::SIGILL => "SIGILL",
                libc::SIGABRT => "SIGABRT",
                libc::SIGBUS => "SIGBUS",
                libc::SIGFPE => "SIGFPE",
                libc::SIGKILL => "SIGKILL",
                libc::SIGSEGV => "SIGSEGV",
                libc::SIGTERM => "SIGTERM",
                libc::SIGINT => "SIGINT",
                _ => "another signal",
            };
            format!("killed by signal {signal} ({name})")
        }
        (None, Some(code)) => format!("exit status {code}"),
        (None, None) => "unknown end".to_owned(),
    }
}
