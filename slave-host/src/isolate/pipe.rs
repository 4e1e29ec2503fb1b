//! Reading the pipes of a service (`service`): the descriptor is non-blocking, and a read that finds it
//! empty retries for up to [`SPIN`], yielding the processor between tries (the other side
//! usually answers within microseconds, and a process asleep in `poll` must be woken and
//! scheduled, which costs more than the FMU's step; yielding rather than spinning hands the
//! core to the other side when both share it, as on a loaded machine), then waits in
//! `poll(2)`, until a deadline if there is one. [`AnswerPipe`] is the master's end, timed
//! by the worker's progress. The figures are in docs/reliability.md.

use super::progress::Progress;
use std::io::{self, Read};
use std::os::fd::AsRawFd;
use std::process::ChildStdout;
use std::time::{Duration, Instant};

/// How long a read retries (yielding) before it sleeps.
const SPIN: Duration = Duration::from_micros(50);

/// How a read ended short.
#[derive(Debug)]
pub(super) enum ReadFailure {
    /// The other side closed its end, or the pipe failed.
    Closed,
    /// The deadline passed.
    TimedOut,
}

/// The master's end of the answers pipe, buffered.
pub(super) struct AnswerPipe {
    answers: ChildStdout,
    /// Bytes read from `answers` and not yet taken: `buffer[start..end]`.
    buffer: Vec<u8>,
    start: usize,
    end: usize,
}

impl AnswerPipe {
    /// Reads `answers` (made non-blocking).
    pub(super) fn new(answers: ChildStdout) -> io::Result<Self> {
        set_nonblocking(&answers)?;
        Ok(Self {
            answers,
            buffer: vec![0; 1 << 16],
            start: 0,
            end: 0,
        })
    }

    /// Reads exactly `out.len()` bytes of answers, waiting at most until `timeout` after the
    /// worker began its latest call (`progress`; a wait outlasts the timeout while the worker
    /// goes on beginning calls).
    pub(super) fn read_exact(
        &mut self,
        out: &mut [u8],
        progress: &Progress,
        timeout: Option<Duration>,
    ) -> Result<(), ReadFailure> {
        let mut filled = 0;
        while filled < out.len() {
            if self.start == self.end {
                self.fill(progress, timeout)?;
            }
            let n = (self.end - self.start).min(out.len() - filled);
            out[filled..filled + n].copy_from_slice(&self.buffer[self.start..self.start + n]);
            self.start += n;
            filled += n;
        }
        Ok(())
    }

    /// Reads what the worker has written into the empty buffer (see
    /// [`AnswerPipe::read_exact`] for how long it waits).
    fn fill(&mut self, progress: &Progress, timeout: Option<Duration>) -> Result<(), ReadFailure> {
        loop {
            let begun = progress.begun();
            let deadline = timeout.map(|t| progress.last_began() + t);
            match read_some(&mut self.answers, &mut self.buffer, deadline) {
                Ok(n) => {
                    (self.start, self.end) = (0, n);
                    return Ok(());
                }
                // The worker began another call meanwhile: that one's time starts anew.
                Err(ReadFailure::TimedOut) if progress.begun() != begun => continue,
                Err(failure) => return Err(failure),
            }
        }
    }
}

/// Makes `fd` non-blocking.
pub(super) fn set_nonblocking(fd: &impl AsRawFd) -> io::Result<()> {
    let fd = fd.as_raw_fd();
    // SAFETY: fcntl on a descriptor the caller owns.
    unsafe {
        let flags = libc::fcntl(fd, libc::F_GETFL);
        if flags < 0 || libc::fcntl(fd, libc::F_SETFL, flags | libc::O_NONBLOCK) < 0 {
            return Err(io::Error::last_os_error());
        }
    }
    Ok(())
}

/// Reads at least one byte into `buffer` from the non-blocking `pipe` (retrying, then
/// waiting until `deadline`); returns how many.
fn read_some(
    pipe: &mut (impl Read + AsRawFd),
    buffer: &mut [u8],
    deadline: Option<Instant>,
) -> Result<usize, ReadFailure> {
    let mut retry_until = None;
    loop {
        match pipe.read(buffer) {
            Ok(0) => return Err(ReadFailure::Closed),
            Ok(n) => return Ok(n),
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            Err(e) if e.kind() == io::ErrorKind::WouldBlock => {
                let now = Instant::now();
                if now < *retry_until.get_or_insert(now + SPIN) {
                    std::thread::yield_now();
                    continue;
                }
                wait_readable(pipe.as_raw_fd(), deadline)?;
            }
            Err(_) => return Err(ReadFailure::Closed),
        }
    }
}

/// Waits until `fd` can be read (data, or the other end closed) or `deadline` passes.
fn wait_readable(fd: i32, deadline: Option<Instant>) -> Result<(), ReadFailure> {
    loop {
        let ms = match deadline {
            None => -1,
            Some(deadline) => {
                let left = deadline.saturating_duration_since(Instant::now());
                if left.is_zero() {
                    return Err(ReadFailure::TimedOut);
                }
                // Rounded up, so that the wait never ends before the deadline.
                left.as_micros().div_ceil(1000).min(i32::MAX as u128) as i32
            }
        };
        let mut poll = libc::pollfd {
            fd,
            events: libc::POLLIN,
            revents: 0,
        };
        // SAFETY: one valid pollfd.
        match unsafe { libc::poll(&mut poll, 1, ms) } {
            n if n > 0 => return Ok(()),
            0 => continue,
            _ if io::Error::last_os_error().kind() == io::ErrorKind::Interrupted => continue,
            _ => return Err(ReadFailure::Closed),
        }
    }
}

/// A non-blocking pipe read as a blocking [`Read`] (retrying, then waiting without a
/// deadline): what the worker reads its requests through.
pub(super) struct RetryingReader<R>(pub(super) R);

impl<R: Read + AsRawFd> Read for RetryingReader<R> {
    fn read(&mut self, buffer: &mut [u8]) -> io::Result<usize> {
        if buffer.is_empty() {
            return Ok(0);
        }
        match read_some(&mut self.0, buffer, None) {
            Ok(n) => Ok(n),
            // The master closed its end: the end of the requests.
            Err(_) => Ok(0),
        }
    }
}
