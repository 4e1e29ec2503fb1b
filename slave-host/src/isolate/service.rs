//! A worker process that answers requests of one kind, each a vector of f64 answered by a
//! vector of f64 of a length the master knows (`cosim ilc --isolate` with norm-optimal ILC:
//! the feedforward about which to linearise in, the model's sensitivity G out, 32 MB for the
//! 2000 × 2000 G of the reference task). [`IsolatedService`] is the master's side,
//! [`ServiceChannel`] the worker's. The worker process is the one [`super::IsolatedSlave`]
//! runs in (`child`: its own process group, its death with the master, its own `TMPDIR`),
//! with the same shared progress words (`progress`, in the mapping at `shared::FD`), so a
//! crash, an exit or a timeout of a request is reported as the slave's are: naming the FMU,
//! the request and the signal or exit status. Its requests and answers cross the worker's
//! stdin and stdout (`pipe`), not the mailbox, whose area is smaller than such an answer.
//! The set-up is call 0 of the progress, request `n` call `n`.
//!
//! The messages, all little-endian: the worker's greeting first, as the slave's
//! (`protocol`: [`protocol::OK`], a u32 length and JSON, or a failure of request 0). A
//! request is [`REQUEST`], a u64 count and that many f64. Its answer is [`protocol::OK`],
//! the u64 nanoseconds the worker took to compute it, a u64 count and that many f64, sent
//! in pieces of [`PIECE`] values; or a failure ([`protocol::FAILED`], the request's number
//! as u64, a u32 length and the message), after which the worker serves the next request.
//! The master reads an answer only when its count is the one it expects, and at most
//! [`protocol::MAX_MESSAGE`] bytes of a message, so a worker whose memory the FMU corrupted
//! cannot make it allocate without bound; the worker refuses a request longer than the
//! limit its command gives.

use super::child::{describe, WorkerProcess, WorkerStdio};
use super::mailbox;
use super::pipe::{set_nonblocking, AnswerPipe, ReadFailure, RetryingReader};
use super::progress::Progress;
use super::protocol;
use super::proxy::{IsolateError, Isolation};
use super::shared::Mapping;
use super::worker::quiet_stdio;
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::ffi::OsString;
use std::fs::File;
use std::io::{self, BufReader, BufWriter, Read, Write};
use std::os::fd::{FromRawFd, OwnedFd};
use std::path::Path;
use std::process::ChildStdin;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// A request: a u64 count and that many f64 follow.
pub const REQUEST: u8 = b'Q';

/// How many values an answer is encoded and decoded in at a time (64 KiB).
const PIECE: usize = 8192;

/// The master's side: a worker that serves requests ([`ServiceChannel::serve`]). Dropping it
/// closes the requests pipe, on which the worker ends (it is killed if it has not within a
/// second), and removes the worker's `TMPDIR`.
pub struct IsolatedService {
    /// The worker's stdin, `None` once closed (which tells the worker to end); declared
    /// before `process`, so that it is closed before the process is waited for on drop.
    requests: Option<BufWriter<ChildStdin>>,
    answers: AnswerPipe,
    process: WorkerProcess,
    fmu: String,
    timeout: Option<Duration>,
    /// The requests sent so far (the set-up is 0).
    sent: u64,
    bytes: Vec<u8>,
    /// Why the worker is gone, once it is.
    gone: Option<String>,
}

impl IsolatedService {
    /// Starts `isolation.program args` (a command that ends in [`ServiceChannel::serve`])
    /// and waits for its greeting, whose command part is returned; `fmu` names the FMU in
    /// errors, `setup` what the worker does before it greets (its set-up counts as one call
    /// for [`Isolation::call_timeout`]).
    pub fn spawn<T: DeserializeOwned>(
        isolation: &Isolation,
        args: &[OsString],
        fmu: &Path,
        setup: &str,
    ) -> Result<(Self, T), IsolateError> {
        let fmu = fmu.display().to_string();
        let start = |source| IsolateError::Start {
            fmu: fmu.clone(),
            source,
        };
        let mut process =
            WorkerProcess::spawn(&isolation.program, args, WorkerStdio::Piped).map_err(start)?;
        let (requests, answers) = process.take_pipes().expect("the worker's stdio is piped");
        let answers = AnswerPipe::new(answers).map_err(start)?;
        let mut service = Self {
            requests: Some(BufWriter::new(requests)),
            answers,
            process,
            fmu,
            timeout: isolation.call_timeout,
            sent: 0,
            bytes: Vec::new(),
            gone: None,
        };
        let mut tag = [0u8; 1];
        service.read(&mut tag, setup)?;
        match tag[0] {
            protocol::OK => {
                service.read_message(setup)?;
                let greeting = serde_json::from_slice(&service.bytes)
                    .map_err(|e| service.broken(setup, format!("greeting: {e}")))?;
                Ok((service, greeting))
            }
            protocol::FAILED => Err(service.read_failure(setup)),
            other => Err(service.broken(setup, format!("unknown answer byte {other}"))),
        }
    }

    /// Sends `request` and reads its answer into `answer`, which must be exactly as long as
    /// the worker's; `call` names the request in errors. Returns how long the worker took to
    /// compute the answer (without the transfer). A failure of the request (the worker's
    /// message) leaves the worker serving; a crash, an exit, a timeout or a malformed answer
    /// ends it, and every later call fails naming that first failure.
    pub fn call(
        &mut self,
        call: &str,
        request: &[f64],
        answer: &mut [f64],
    ) -> Result<Duration, IsolateError> {
        if let Some(reason) = &self.gone {
            return Err(IsolateError::Gone {
                fmu: self.fmu.clone(),
                reason: reason.clone(),
            });
        }
        self.sent += 1;
        let mut head = [0u8; 9];
        head[0] = REQUEST;
        head[1..].copy_from_slice(&(request.len() as u64).to_le_bytes());
        if self.send(&head, request).is_err() {
            return Err(self.died(call));
        }
        let mut tag = [0u8; 1];
        self.read(&mut tag, call)?;
        match tag[0] {
            protocol::OK => {}
            protocol::FAILED => return Err(self.read_failure(call)),
            other => return Err(self.broken(call, format!("unknown answer byte {other}"))),
        }
        let mut head = [0u8; 16];
        self.read(&mut head, call)?;
        let nanos = u64::from_le_bytes(head[..8].try_into().expect("8 bytes"));
        let count = u64::from_le_bytes(head[8..].try_into().expect("8 bytes"));
        if count != answer.len() as u64 {
            let what = format!("{count} values, where {} were expected", answer.len());
            return Err(self.broken(call, what));
        }
        let mut bytes = std::mem::take(&mut self.bytes);
        let mut read = Ok(());
        for piece in answer.chunks_mut(PIECE) {
            bytes.resize(8 * piece.len(), 0);
            read = self.read(&mut bytes, call);
            if read.is_err() {
                break;
            }
            protocol::get_f64s(&bytes, piece);
        }
        self.bytes = bytes;
        read.map(|()| Duration::from_nanos(nanos))
    }

    /// Writes `head` and `values` to the requests pipe and flushes it.
    fn send(&mut self, head: &[u8], values: &[f64]) -> io::Result<()> {
        let requests = self.requests.as_mut().ok_or(io::ErrorKind::BrokenPipe)?;
        requests.write_all(head)?;
        for piece in values.chunks(PIECE) {
            self.bytes.clear();
            protocol::put_f64s(&mut self.bytes, piece);
            requests.write_all(&self.bytes)?;
        }
        requests.flush()
    }

    /// The failure the worker sends after [`protocol::FAILED`]: its message, unless the
    /// failure is not of the request in progress.
    fn read_failure(&mut self, call: &str) -> IsolateError {
        let mut seq = [0u8; 8];
        if let Err(e) = self.read(&mut seq, call) {
            return e;
        }
        let seq = u64::from_le_bytes(seq);
        if let Err(e) = self.read_message(call) {
            return e;
        }
        if seq != self.sent {
            let what = format!("a failure of request {seq} while request {} ran", self.sent);
            return self.broken(call, what);
        }
        IsolateError::Failed(String::from_utf8_lossy(&self.bytes).into_owned())
    }

    /// Reads a u32 length and that many bytes into `self.bytes`.
    fn read_message(&mut self, call: &str) -> Result<(), IsolateError> {
        let mut len = [0u8; 4];
        self.read(&mut len, call)?;
        let len = u32::from_le_bytes(len) as usize;
        if len > protocol::MAX_MESSAGE {
            let what = format!("a message of {len} bytes, more than the limit");
            return Err(self.broken(call, what));
        }
        let mut bytes = std::mem::take(&mut self.bytes);
        bytes.resize(len, 0);
        let read = self.read(&mut bytes, call);
        self.bytes = bytes;
        read
    }

    /// Reads answer bytes of `call`; a worker that ended or exceeded the timeout is an error
    /// naming the call.
    fn read(&mut self, out: &mut [u8], call: &str) -> Result<(), IsolateError> {
        match self
            .answers
            .read_exact(out, self.process.progress(), self.timeout)
        {
            Ok(()) => Ok(()),
            Err(ReadFailure::Closed) => Err(self.died(call)),
            Err(ReadFailure::TimedOut) => {
                self.kill();
                let error = IsolateError::TimedOut {
                    fmu: self.fmu.clone(),
                    call: call.to_owned(),
                    seconds: self.timeout.unwrap_or_default(),
                };
                self.gone = Some(error.to_string());
                Err(error)
            }
        }
    }

    /// Kills a worker that broke the protocol (`what`) in `call`, and returns the error.
    fn broken(&mut self, call: &str, what: String) -> IsolateError {
        self.kill();
        let error = IsolateError::Protocol {
            fmu: self.fmu.clone(),
            call: call.to_owned(),
            what,
        };
        self.gone = Some(error.to_string());
        error
    }

    /// Closes the requests pipe and kills the worker.
    fn kill(&mut self) {
        self.requests = None;
        self.process.kill();
    }

    /// The error of a worker that ended during `call`, with how it ended (it is told to end
    /// by the requests pipe's close).
    fn died(&mut self, call: &str) -> IsolateError {
        // A worker that died cannot take the rest; how it ended is what counts.
        if let Some(mut requests) = self.requests.take() {
            let _ = requests.flush();
        }
        let deadline = self.timeout.map(|t| Instant::now() + t);
        let how = match self.process.close(deadline) {
            Ok((status, false)) => describe(status),
            Ok((_, true)) => "its pipe closed, and it was killed when it did not end".into(),
            Err(e) => format!("cannot wait for it: {e}"),
        };
        let error = IsolateError::Died {
            fmu: self.fmu.clone(),
            call: call.to_owned(),
            how,
        };
        self.gone = Some(error.to_string());
        error
    }
}

/// The worker's side of an [`IsolatedService`].
pub struct ServiceChannel {
    requests: BufReader<RetryingReader<File>>,
    answers: BufWriter<File>,
    /// What this worker is doing, shared with the master (none when run by hand).
    progress: Option<Progress>,
}

impl ServiceChannel {
    /// Takes stdin and stdout of this process for the requests and answers, and points
    /// descriptor 1 at stderr and 0 at `/dev/null`, so that an FMU that prints (or reads)
    /// cannot corrupt the exchange. Call it first, before opening the FMU.
    pub fn take_stdio() -> io::Result<Self> {
        let (requests, answers, progress) = take_protocol_stdio()?;
        Ok(Self {
            requests: BufReader::new(RetryingReader(requests)),
            answers: BufWriter::new(answers),
            progress,
        })
    }

    /// Tells the master that the worker could not be set up, with `message` (it reports it
    /// as its own error).
    pub fn refuse(mut self, message: &str) -> io::Result<()> {
        protocol::put_failure(&mut self.answers, 0, message)?;
        self.answers.flush()
    }

    /// Greets the master with `greeting`, then answers each request of at most
    /// `max_request` values with what `answer` returns for it, until the master closes the
    /// pipe. An error of `answer` is sent as the request's failure; an error of the pipes, or
    /// a request that breaks the protocol, ends the worker.
    pub fn serve<T, A>(
        mut self,
        greeting: &T,
        max_request: usize,
        mut answer: impl FnMut(&[f64]) -> Result<A, String>,
    ) -> io::Result<()>
    where
        T: Serialize,
        A: AsRef<[f64]>,
    {
        let json = serde_json::to_vec(greeting)?;
        protocol::put_ok_message(&mut self.answers, &json)?;
        self.answers.flush()?;
        let mut request = Vec::new();
        let mut bytes = Vec::new();
        let mut seq = 0u64;
        loop {
            let mut tag = [0u8; 1];
            if self.requests.read(&mut tag)? == 0 {
                return Ok(());
            }
            seq += 1;
            let mut count = [0u8; 8];
            self.requests.read_exact(&mut count)?;
            let count = u64::from_le_bytes(count);
            if tag[0] != REQUEST || count > max_request as u64 {
                return Err(io::Error::new(
                    io::ErrorKind::InvalidData,
                    format!(
                        "request {seq}: tag {} with {count} values (a request is {REQUEST} \
                         with at most {max_request})",
                        tag[0]
                    ),
                ));
            }
            bytes.resize(8 * count as usize, 0);
            self.requests.read_exact(&mut bytes)?;
            request.resize(count as usize, 0.0);
            protocol::get_f64s(&bytes, &mut request);
            if let Some(progress) = &self.progress {
                progress.begin(seq);
            }
            let started = Instant::now();
            match answer(&request) {
                Ok(values) => {
                    let elapsed = started.elapsed().as_nanos().min(u64::MAX as u128) as u64;
                    let values = values.as_ref();
                    self.answers.write_all(&[protocol::OK])?;
                    self.answers.write_all(&elapsed.to_le_bytes())?;
                    self.answers
                        .write_all(&(values.len() as u64).to_le_bytes())?;
                    for piece in values.chunks(PIECE) {
                        bytes.clear();
                        protocol::put_f64s(&mut bytes, piece);
                        self.answers.write_all(&bytes)?;
                    }
                }
                Err(message) => protocol::put_failure(&mut self.answers, seq, &message)?,
            }
            self.answers.flush()?;
        }
    }
}

/// Takes this process's stdin and stdout for a protocol (requests, answers) and the progress
/// in the shared mapping its master passed, pointing descriptor 1 at stderr and 0 at
/// `/dev/null`; the requests are read non-blocking (as [`RetryingReader`] reads them).
fn take_protocol_stdio() -> io::Result<(File, File, Option<Progress>)> {
    // First, before any descriptor is opened: the mapping at shared::FD.
    let progress = Mapping::inherited(mailbox::LEN)?.map(|map| Progress::new(Arc::new(map)));
    let requests = duplicate(0)?;
    let answers = duplicate(1)?;
    quiet_stdio()?;
    set_nonblocking(&requests)?;
    // The set-up is call 0.
    if let Some(progress) = &progress {
        progress.begin(0);
    }
    Ok((File::from(requests), File::from(answers), progress))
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

#[cfg(test)]
mod tests {
    use super::*;

    /// `bytes` as `printf` escapes.
    fn escaped(bytes: &[u8]) -> String {
        bytes.iter().map(|b| format!("\\{b:03o}")).collect()
    }

    /// The greeting `7` (a u32 as JSON).
    fn greeting() -> Vec<u8> {
        let mut bytes = vec![protocol::OK];
        bytes.extend_from_slice(&1u32.to_le_bytes());
        bytes.push(b'7');
        bytes
    }

    /// The head of an answer: OK, `nanos`, `count`.
    fn answer_head(nanos: u64, count: u64) -> Vec<u8> {
        let mut bytes = vec![protocol::OK];
        bytes.extend_from_slice(&nanos.to_le_bytes());
        bytes.extend_from_slice(&count.to_le_bytes());
        bytes
    }

    /// A worker that is the shell `script` (`printf`, `head -c`), greeted with 7.
    fn spawn(script: &str) -> Result<(IsolatedService, u32), IsolateError> {
        spawn_timed(script, Duration::from_secs(20))
    }

    /// [`spawn`] with a call timeout of `timeout`.
    fn spawn_timed(
        script: &str,
        timeout: Duration,
    ) -> Result<(IsolatedService, u32), IsolateError> {
        let isolation = Isolation {
            program: "/bin/sh".into(),
            call_timeout: Some(timeout),
        };
        let args = ["-c".into(), OsString::from(script)];
        IsolatedService::spawn(&isolation, &args, Path::new("Fake.fmu"), "the set-up")
    }

    #[test]
    fn a_worker_that_hangs_before_it_greets_is_ended_by_the_timeout() {
        // The shell never begins a call in the shared progress: the set-up is timed from
        // the spawn.
        let started = Instant::now();
        let error = spawn_timed("exec sleep 60", Duration::from_millis(300))
            .map(|_| ())
            .unwrap_err()
            .to_string();
        let took = started.elapsed();
        assert!(
            error.starts_with("FMU Fake.fmu: the set-up")
                && error
                    .ends_with("exceeded --call-timeout 0.3 s; its isolated process was killed"),
            "{error}"
        );
        assert!(
            took >= Duration::from_millis(300) && took < Duration::from_secs(30),
            "{took:?}"
        );
    }

    #[test]
    fn a_request_and_its_answer_cross_bit_for_bit_with_the_workers_time() {
        // The worker skips the request's head and sends its 4 values back.
        let script = format!(
            "printf '{}'; head -c 9 >/dev/null; printf '{}'; head -c 32; cat >/dev/null",
            escaped(&greeting()),
            escaped(&answer_head(1234, 4))
        );
        let (mut service, greeting) = spawn(&script).unwrap();
        assert_eq!(greeting, 7);
        let request = [f64::from_bits(0x7ff8_0000_dead_beef), -0.0, 5e-324, -1e308];
        let mut answer = [0.0; 4];
        let took = service.call("echo", &request, &mut answer).unwrap();
        assert_eq!(took, Duration::from_nanos(1234));
        for (a, b) in request.iter().zip(answer) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
    }

    #[test]
    fn an_answer_of_another_length_is_refused_before_it_is_read_and_ends_the_worker() {
        let script = format!(
            "printf '{}'; head -c 17 >/dev/null; printf '{}'; cat >/dev/null",
            escaped(&greeting()),
            escaped(&answer_head(1, 1 << 40))
        );
        let (mut service, _) = spawn(&script).unwrap();
        let mut answer = [0.0; 4];
        let error = service.call("the G", &[1.0], &mut answer).unwrap_err();
        assert_eq!(
            error.to_string(),
            "the isolated process of FMU Fake.fmu sent a malformed answer to the G: \
             1099511627776 values, where 4 were expected"
        );
        let later = service.call("the G", &[1.0], &mut answer).unwrap_err();
        assert!(
            later.to_string().contains("has ended earlier (")
                && later.to_string().contains("1099511627776"),
            "{later}"
        );
    }

    #[test]
    fn a_worker_that_dies_in_its_answer_is_named_with_its_status() {
        // Half of the answer, then exit 3.
        let script = format!(
            "printf '{}'; head -c 17 >/dev/null; printf '{}'; exit 3",
            escaped(&greeting()),
            escaped(&[answer_head(1, 2), vec![0; 8]].concat())
        );
        let (mut service, _) = spawn(&script).unwrap();
        let error = service.call("the G", &[1.0], &mut [0.0; 2]).unwrap_err();
        assert_eq!(
            error.to_string(),
            "the isolated process of FMU Fake.fmu died in the G (exit status 3)"
        );
    }

    #[test]
    fn a_refused_request_is_the_workers_message_and_the_worker_serves_on() {
        let mut failure = Vec::new();
        protocol::put_failure(&mut failure, 1, "no such feedforward").unwrap();
        let script = format!(
            "printf '{}'; head -c 17 >/dev/null; printf '{}'; head -c 9 >/dev/null; \
             printf '{}'; head -c 8; cat >/dev/null",
            escaped(&greeting()),
            escaped(&failure),
            escaped(&answer_head(5, 1))
        );
        let (mut service, _) = spawn(&script).unwrap();
        let mut answer = [0.0];
        let error = service.call("the G", &[1.0], &mut answer).unwrap_err();
        assert_eq!(error.to_string(), "no such feedforward");
        service.call("the G", &[2.5], &mut answer).unwrap();
        assert_eq!(answer, [2.5]);
    }

    #[test]
    fn a_refused_set_up_is_the_workers_message() {
        let mut failure = Vec::new();
        protocol::put_failure(&mut failure, 0, "cannot open the model FMU").unwrap();
        let script = format!("printf '{}'", escaped(&failure));
        let error = spawn(&script).map(|_| ()).unwrap_err();
        assert_eq!(error.to_string(), "cannot open the model FMU");
    }
}
