//! Reading a pipe of the protocol: the descriptor is non-blocking, and a read that finds it
//! empty retries for up to [`SPIN`], yielding the processor between tries (the other side
//! usually answers within microseconds, and a process asleep in `poll` must be woken and
//! scheduled, which costs more than the FMU's step; yielding rather than spinning hands the
//! core to the other side when both share it, as on a loaded machine), then waits in
//! `poll(2)`, until a deadline if there is one. The figures are in docs/reliability.md.

use std::io::{self, Read};
use std::os::fd::AsRawFd;
use std::time::{Duration, Instant};

/// How long a read retries (yielding) before it sleeps.
pub(super) const SPIN: Duration = Duration::from_micros(50);

/// How a read ended short.
#[derive(Debug)]
pub(super) enum ReadFailure {
    /// The other side closed its end, or the pipe failed.
    Closed,
    /// The deadline passed.
    TimedOut,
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
pub(super) fn read_some(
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
