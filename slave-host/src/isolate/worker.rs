//! [`WorkerChannel`]: the worker's side. It takes the process's stdin and stdout for the
//! protocol before any FMU code is loaded, and points file descriptor 1 at stderr and 0 at
//! `/dev/null`, so that an FMU that prints (or reads) cannot corrupt the exchange; then it
//! greets the master and serves its requests on a [`EndingSlave`] until the master closes
//! the pipe, telling the master through the shared progress which call it is in.

use super::pipe::{set_nonblocking, RetryingReader};
use super::progress::Progress;
use super::protocol::{self, Greeting};
use crate::EndingSlave;
use serde::Serialize;
use std::fs::File;
use std::io::{self, BufReader, BufWriter, Read, Write};
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd};

/// The protocol's pipes of a worker process.
pub struct WorkerChannel {
    requests: BufReader<RetryingReader<File>>,
    answers: BufWriter<File>,
    /// What this worker is doing, shared with the master (none when run by hand).
    progress: Option<Progress>,
}

impl WorkerChannel {
    /// Takes stdin and stdout of this process for the protocol (see the module docs). Call
    /// it first, before opening the FMU.
    pub fn take_stdio() -> io::Result<Self> {
        // First, before any descriptor is opened: the mapping at progress::FD.
        let progress = Progress::inherited()?;
        let requests = duplicate(0)?;
        let answers = duplicate(1)?;
        let null = File::open("/dev/null")?;
        // SAFETY: plain descriptor operations on descriptors this process owns.
        unsafe {
            if libc::dup2(2, 1) < 0 || libc::dup2(null.as_raw_fd(), 0) < 0 {
                return Err(io::Error::last_os_error());
            }
        }
        set_nonblocking(&requests)?;
        // The set-up is call 0.
        if let Some(progress) = &progress {
            progress.begin();
        }
        Ok(Self {
            progress,
            requests: BufReader::new(RetryingReader(File::from(requests))),
            answers: BufWriter::new(File::from(answers)),
        })
    }

    /// Tells the master that the slave could not be set up, with `message` (it reports it
    /// as its own error).
    pub fn refuse(mut self, message: &str) -> io::Result<()> {
        protocol::put_failure(&mut self.answers, 0, message)?;
        self.answers.flush()
    }

    /// Greets the master with the slave's shape and `command`, then serves its requests on
    /// `slave` until the master closes the pipe. An error of the slave is sent as the
    /// answer; an error of the pipes ends the worker.
    pub fn serve<S, T>(mut self, slave: &mut S, command: T) -> io::Result<()>
    where
        S: EndingSlave + ?Sized,
        T: Serialize,
    {
        let (n_in, n_out) = (slave.n_inputs(), slave.n_outputs());
        let greeting = Greeting {
            n_inputs: n_in,
            n_outputs: n_out,
            command,
        };
        let json = serde_json::to_vec(&greeting)?;
        protocol::put_ok_message(&mut self.answers, &json)?;
        self.answers.flush()?;
        let mut values = vec![0.0; n_in.max(n_out).max(2)];
        let mut bytes = vec![0u8; 8 * values.len()];
        let mut seq = 0u64;
        loop {
            // The answers go out when no request is waiting, i.e. when the master waits.
            if self.requests.buffer().is_empty() {
                self.answers.flush()?;
            }
            let mut tag = [0u8; 1];
            if self.requests.read(&mut tag)? == 0 {
                return Ok(());
            }
            seq += 1;
            // Read before the call begins, so that the master's view of it is the call's.
            let arguments = match tag[0] {
                protocol::SET_INPUTS => n_in,
                protocol::DO_STEP => 2,
                _ => 0,
            };
            self.read_f64s(&mut bytes, &mut values[..arguments])?;
            if let Some(progress) = &self.progress {
                progress.begin();
            }
            let result = match tag[0] {
                protocol::SET_INPUTS => slave.set_inputs(&values[..n_in]),
                protocol::DO_STEP => slave.do_step(values[0], values[1]),
                protocol::GET_OUTPUTS => {
                    values[..n_out].fill(f64::NAN);
                    slave.get_outputs(&mut values[..n_out])
                }
                protocol::RESTART => slave.restart(),
                protocol::END => slave.end(),
                other => Err(format!("unknown request byte {other}").into()),
            };
            match (result, tag[0]) {
                (Ok(()), protocol::GET_OUTPUTS) => {
                    bytes.clear();
                    bytes.push(protocol::OK);
                    protocol::put_f64s(&mut bytes, &values[..n_out]);
                    self.answers.write_all(&bytes)?;
                }
                (Ok(()), protocol::END) => self.answers.write_all(&[protocol::OK])?,
                // The other calls are answered only when they fail.
                (Ok(()), _) => {}
                (Err(e), _) => protocol::put_failure(&mut self.answers, seq, &chain(&*e))?,
            }
        }
    }

    /// Reads `out.len()` f64 arguments, using `bytes` as the buffer.
    fn read_f64s(&mut self, bytes: &mut Vec<u8>, out: &mut [f64]) -> io::Result<()> {
        bytes.resize(8 * out.len(), 0);
        self.requests.read_exact(bytes)?;
        protocol::get_f64s(bytes, out);
        Ok(())
    }
}

/// A copy of descriptor `fd` that is closed on exec.
fn duplicate(fd: i32) -> io::Result<OwnedFd> {
    // SAFETY: F_DUPFD_CLOEXEC returns a new descriptor this process then owns.
    let copy = unsafe { libc::fcntl(fd, libc::F_DUPFD_CLOEXEC, 3) };
    if copy < 0 {
        return Err(io::Error::last_os_error());
    }
    // SAFETY: `copy` is a fresh descriptor nobody else owns.
    Ok(unsafe { OwnedFd::from_raw_fd(copy) })
}

/// `e` and its sources, joined by ": ", leaving out a source its parent already ends with.
fn chain(e: &(dyn std::error::Error + 'static)) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(cause) = source {
        let part = cause.to_string();
        if !text.ends_with(&part) {
            text.push_str(": ");
            text.push_str(&part);
        }
        source = cause.source();
    }
    text
}
