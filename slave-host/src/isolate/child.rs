//! [`WorkerProcess`]: the child process that hosts an FMU instance, as the master sees it:
//! started in a process group of its own (a terminal's Ctrl-C reaches only the master, which
//! decides when the worker ends) with `PR_SET_PDEATHSIG` = SIGKILL (a master that dies, even
//! by SIGKILL, takes it along), its `TMPDIR` a directory of the master's (listed with
//! [`atomic_write::list_temporary`]), so that whatever the worker leaves there, e.g. the FMU
//! it unpacked when it was killed, is removed by the master; reads of its answers with a
//! deadline (`pipe`); and its end, waited for with a deadline and forced by SIGKILL.

use super::pipe::{read_some, set_nonblocking, ReadFailure};
use super::progress::{self, Progress};
use std::ffi::OsString;
use std::io::{self, BufWriter, Write};
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::Path;
use std::process::{Child, ChildStdin, ChildStdout, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// The running worker: its pipes, its temporary directory and the process.
pub(super) struct WorkerProcess {
    child: Child,
    /// `None` once closed, which tells the worker to end.
    requests: Option<BufWriter<ChildStdin>>,
    answers: ChildStdout,
    /// Bytes read from `answers` and not yet taken: `buffer[start..end]`.
    buffer: Vec<u8>,
    start: usize,
    end: usize,
    /// The worker's `TMPDIR`, removed once the worker has ended.
    tmpdir: Option<tempfile::TempDir>,
    /// How it ended, once known.
    status: Option<ExitStatus>,
    /// What it is doing.
    progress: Progress,
}

impl WorkerProcess {
    /// Starts `program args` as a worker.
    pub(super) fn spawn(program: &Path, args: &[OsString]) -> io::Result<Self> {
        let tmpdir = tempfile::Builder::new()
            .prefix("cosim-isolated-")
            .tempdir()?;
        atomic_write::list_temporary(tmpdir.path());
        let parent = std::process::id();
        let progress = Progress::create()?;
        let progress_fd = progress.raw_fd();
        let mut command = Command::new(program);
        command
            .args(args)
            .env("TMPDIR", tmpdir.path())
            .env(progress::ENV, progress::FD.to_string())
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .process_group(0);
        // SAFETY: dup2, prctl and getppid are async-signal-safe and touch no memory of the
        // parent.
        unsafe {
            command.pre_exec(move || {
                // The copy at FD is not closed on exec, unlike the original (dup2 onto
                // itself would keep the close-on-exec flag: clear it instead).
                let kept = if progress_fd == progress::FD {
                    libc::fcntl(progress_fd, libc::F_SETFD, 0)
                } else {
                    libc::dup2(progress_fd, progress::FD)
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
        let mut child = match command.spawn() {
            Ok(child) => child,
            Err(e) => {
                atomic_write::unlist_temporary(tmpdir.path());
                return Err(e);
            }
        };
        let requests = child.stdin.take().map(BufWriter::new);
        let answers = child.stdout.take().expect("stdout is piped");
        set_nonblocking(&answers)?;
        Ok(Self {
            child,
            requests,
            answers,
            buffer: vec![0; 1 << 16],
            start: 0,
            end: 0,
            tmpdir: Some(tmpdir),
            status: None,
            progress,
        })
    }

    /// Queues `bytes` for the worker (sent by [`WorkerProcess::flush`]).
    pub(super) fn send(&mut self, bytes: &[u8]) -> io::Result<()> {
        match &mut self.requests {
            Some(requests) => requests.write_all(bytes),
            None => Err(io::ErrorKind::BrokenPipe.into()),
        }
    }

    /// Sends what is queued.
    pub(super) fn flush(&mut self) -> io::Result<()> {
        match &mut self.requests {
            Some(requests) => requests.flush(),
            None => Err(io::ErrorKind::BrokenPipe.into()),
        }
    }

    /// What the worker is doing.
    pub(super) fn progress(&self) -> &Progress {
        &self.progress
    }

    /// Reads exactly `out.len()` bytes of answers, waiting at most until `timeout` after the
    /// worker began its latest call (a wait outlasts the timeout while the worker goes on
    /// beginning calls).
    pub(super) fn read_exact(
        &mut self,
        out: &mut [u8],
        timeout: Option<Duration>,
    ) -> Result<(), ReadFailure> {
        let mut filled = 0;
        while filled < out.len() {
            if self.start == self.end {
                self.fill(timeout)?;
            }
            let n = (self.end - self.start).min(out.len() - filled);
            out[filled..filled + n].copy_from_slice(&self.buffer[self.start..self.start + n]);
            self.start += n;
            filled += n;
        }
        Ok(())
    }

    /// Reads what the worker has written into the empty buffer (see
    /// [`WorkerProcess::read_exact`] for how long it waits).
    fn fill(&mut self, timeout: Option<Duration>) -> Result<(), ReadFailure> {
        loop {
            let begun = self.progress.begun();
            let deadline = timeout.map(|t| self.progress.last_began() + t);
            match read_some(&mut self.answers, &mut self.buffer, deadline) {
                Ok(n) => {
                    (self.start, self.end) = (0, n);
                    return Ok(());
                }
                // The worker began another call meanwhile: that one's time starts anew.
                Err(ReadFailure::TimedOut) if self.progress.begun() != begun => continue,
                Err(failure) => return Err(failure),
            }
        }
    }

    /// Closes the requests pipe (the worker then ends) and waits for the worker until
    /// `deadline`, killing it when the deadline passes; returns how it ended and whether it
    /// had to be killed.
    pub(super) fn close(&mut self, deadline: Option<Instant>) -> io::Result<(ExitStatus, bool)> {
        if let Some(mut requests) = self.requests.take() {
            // A worker that died cannot take the rest; how it ended is what counts.
            let _ = requests.flush();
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
        drop(self.requests.take());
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
