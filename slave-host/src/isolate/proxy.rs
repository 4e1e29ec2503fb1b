//! [`IsolatedSlave`]: the master's side of a slave that lives in a worker process.
//!
//! Requests whose answer carries nothing (set inputs, step, restart) are queued and sent
//! with the next one that returns something (get outputs, end), and the worker answers only
//! those and the calls that fail (with the call's sequence number), so a communication step
//! costs one write each way; a failure of a queued call is returned by the call that waits.
//! Which call a crash or a hang is in, and since when, the master reads from the worker's
//! shared [`Progress`](super::progress::Progress); a call is allowed
//! [`Isolation::call_timeout`] from the moment the worker began it.

use super::child::{describe, WorkerProcess};
use super::pipe::ReadFailure;
use super::protocol::{self, Greeting};
use crate::{EndingSlave, Slave, SlaveError};
use serde::de::DeserializeOwned;
use std::collections::VecDeque;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// How to isolate slaves.
#[derive(Debug, Clone, PartialEq)]
pub struct Isolation {
    /// The program to run as the worker (the `cosim` binary).
    pub program: PathBuf,
    /// Longest time one call may take before the worker is killed (`--call-timeout`); the
    /// worker's set-up (opening the FMU, instantiation, initialization) counts as one call.
    pub call_timeout: Option<Duration>,
}

/// Why an isolated slave failed.
#[derive(Debug, thiserror::Error)]
pub enum IsolateError {
    /// The worker process could not be started.
    #[error("cannot start the isolated process of FMU {fmu}")]
    Start {
        /// The FMU.
        fmu: String,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The worker ended (crashed, aborted, exited) during a call.
    #[error("the isolated process of FMU {fmu} died in {call} ({how})")]
    Died {
        /// The FMU.
        fmu: String,
        /// The call in progress (`fmi2DoStep (t = 0.05)`).
        call: String,
        /// How it ended (`killed by signal 11 (SIGSEGV)`).
        how: String,
    },
    /// A call took longer than the timeout; the worker was killed.
    #[error(
        "FMU {fmu}: {call} exceeded --call-timeout {} s; its isolated process was killed",
        seconds.as_secs_f64()
    )]
    TimedOut {
        /// The FMU.
        fmu: String,
        /// The call that did not return.
        call: String,
        /// The timeout.
        seconds: Duration,
    },
    /// The FMU refused a call (the worker's message).
    #[error("{0}")]
    Failed(String),
    /// The worker sent something that is not an answer of the protocol.
    #[error("the isolated process of FMU {fmu} sent a malformed answer to {call}: {what}")]
    Protocol {
        /// The FMU.
        fmu: String,
        /// The call.
        call: String,
        /// What was wrong.
        what: String,
    },
    /// The worker was already killed or had died; no call can be made.
    #[error("the isolated process of FMU {fmu} has ended earlier ({reason})")]
    Gone {
        /// The FMU.
        fmu: String,
        /// The earlier failure.
        reason: String,
    },
}

/// A call whose answer has not been read yet.
#[derive(Debug, Clone, Copy)]
enum Call {
    SetUp,
    SetInputs,
    DoStep(f64),
    GetOutputs,
    Restart,
    End,
}

impl Call {
    /// The FMI functions behind the call, as errors name them.
    fn name(self) -> String {
        match self {
            Call::SetUp => {
                "the set-up (opening the FMU, fmi2Instantiate ... fmi2ExitInitializationMode)"
                    .into()
            }
            Call::SetInputs => "fmi2SetReal (inputs)".into(),
            Call::DoStep(t) => format!("fmi2DoStep (t = {t})"),
            Call::GetOutputs => "fmi2GetReal (outputs)".into(),
            Call::Restart => "the restart (fmi2SetFMUstate or fmi2Reset)".into(),
            Call::End => "fmi2Terminate".into(),
        }
    }

    /// Whether the worker answers the call when it succeeds.
    fn answered(self) -> bool {
        matches!(self, Call::SetUp | Call::GetOutputs | Call::End)
    }
}

/// A [`Slave`] whose FMU instance lives in a worker process ([`super::WorkerChannel`]).
pub struct IsolatedSlave {
    process: WorkerProcess,
    fmu: String,
    timeout: Option<Duration>,
    n_inputs: usize,
    n_outputs: usize,
    /// The calls sent and not settled, with their sequence numbers (the set-up is 0).
    pending: VecDeque<(u64, Call)>,
    next: u64,
    request: Vec<u8>,
    answer: Vec<u8>,
    /// Why the worker is gone, once it is.
    gone: Option<String>,
}

impl IsolatedSlave {
    /// Starts `isolation.program args` (a command that ends in
    /// [`super::WorkerChannel::serve`]) and waits for its greeting; `fmu` names the FMU in
    /// errors. The greeting's command part is returned.
    pub fn spawn<T: DeserializeOwned>(
        isolation: &Isolation,
        args: &[OsString],
        fmu: &Path,
    ) -> Result<(Self, T), IsolateError> {
        let fmu = fmu.display().to_string();
        let process = WorkerProcess::spawn(&isolation.program, args).map_err(|source| {
            IsolateError::Start {
                fmu: fmu.clone(),
                source,
            }
        })?;
        let mut slave = Self {
            process,
            fmu,
            timeout: isolation.call_timeout,
            n_inputs: 0,
            n_outputs: 0,
            pending: VecDeque::from([(0, Call::SetUp)]),
            next: 1,
            request: Vec::new(),
            answer: Vec::new(),
            gone: None,
        };
        slave.settle(None)?;
        let greeting: Greeting<T> = serde_json::from_slice(&slave.answer)
            .map_err(|e| slave.broken(format!("greeting: {e}")))?;
        slave.n_inputs = greeting.n_inputs;
        slave.n_outputs = greeting.n_outputs;
        Ok((slave, greeting.command))
    }

    /// Queues a request of `call` with `args` after its tag.
    fn queue(&mut self, call: Call, tag: u8, args: &[f64]) -> Result<(), IsolateError> {
        self.check_alive()?;
        self.request.clear();
        self.request.push(tag);
        protocol::put_f64s(&mut self.request, args);
        self.pending.push_back((self.next, call));
        self.next += 1;
        if self.process.send(&self.request).is_err() {
            return Err(self.died());
        }
        Ok(())
    }

    fn check_alive(&self) -> Result<(), IsolateError> {
        match &self.gone {
            Some(reason) => Err(IsolateError::Gone {
                fmu: self.fmu.clone(),
                reason: reason.clone(),
            }),
            None => Ok(()),
        }
    }

    /// Sends the queue and reads the answers until every pending call is settled: the
    /// outputs of a [`Call::GetOutputs`] go into `outputs`, a greeting's message into
    /// `self.answer`; returns the first failure.
    fn settle(&mut self, mut outputs: Option<&mut [f64]>) -> Result<(), IsolateError> {
        if self.process.flush().is_err() {
            return Err(self.died());
        }
        let mut first_failure = None;
        while self.pending.iter().any(|(_, call)| call.answered()) {
            let mut tag = [0u8; 1];
            self.read(&mut tag)?;
            match tag[0] {
                protocol::OK => {
                    // The calls before the first answered one succeeded silently.
                    while let Some((_, call)) = self.pending.pop_front() {
                        if !call.answered() {
                            continue;
                        }
                        match call {
                            Call::GetOutputs => {
                                let mut bytes = std::mem::take(&mut self.answer);
                                bytes.resize(8 * self.n_outputs, 0);
                                let read = self.read(&mut bytes);
                                if let (Ok(()), Some(y)) = (&read, outputs.take()) {
                                    protocol::get_f64s(&bytes, y);
                                }
                                self.answer = bytes;
                                read?;
                            }
                            Call::SetUp => self.read_message()?,
                            _ => {}
                        }
                        break;
                    }
                }
                protocol::FAILED => {
                    let mut seq = [0u8; 8];
                    self.read(&mut seq)?;
                    let seq = u64::from_le_bytes(seq);
                    self.read_message()?;
                    if !self.pending.iter().any(|&(s, _)| s == seq) {
                        return Err(self.broken(format!("a failure of call {seq}, not pending")));
                    }
                    // The calls before it succeeded silently; it is settled.
                    while self.pending.pop_front().is_some_and(|(s, _)| s != seq) {}
                    let message = String::from_utf8_lossy(&self.answer).into_owned();
                    first_failure.get_or_insert(IsolateError::Failed(message));
                }
                other => return Err(self.broken(format!("unknown answer byte {other}"))),
            }
        }
        self.pending.clear();
        first_failure.map_or(Ok(()), Err)
    }

    /// Reads a u32 length and that many bytes into `self.answer`.
    fn read_message(&mut self) -> Result<(), IsolateError> {
        let mut len = [0u8; 4];
        self.read(&mut len)?;
        let len = u32::from_le_bytes(len) as usize;
        if len > protocol::MAX_MESSAGE {
            return Err(self.broken(format!("a message of {len} bytes, more than the limit")));
        }
        let mut bytes = std::mem::take(&mut self.answer);
        bytes.resize(len, 0);
        let read = self.read(&mut bytes);
        self.answer = bytes;
        read
    }

    /// Reads answer bytes; a worker that ended or timed out is an error naming the call in
    /// progress.
    fn read(&mut self, out: &mut [u8]) -> Result<(), IsolateError> {
        match self.process.read_exact(out, self.timeout) {
            Ok(()) => Ok(()),
            Err(ReadFailure::Closed) => Err(self.died()),
            Err(ReadFailure::TimedOut) => {
                let call = self.in_progress();
                self.process.kill();
                let error = IsolateError::TimedOut {
                    fmu: self.fmu.clone(),
                    call: call.name(),
                    seconds: self.timeout.unwrap_or_default(),
                };
                self.gone = Some(error.to_string());
                self.pending.clear();
                Err(error)
            }
        }
    }

    /// The call the worker is in: the last it began, if it is pending, else the first
    /// pending one.
    fn in_progress(&self) -> Call {
        let begun = self.process.progress().begun();
        let last = begun.checked_sub(1);
        self.pending
            .iter()
            .find(|&&(seq, _)| Some(seq) == last)
            .or(self.pending.front())
            .map_or(Call::End, |&(_, call)| call)
    }

    /// Kills a worker that broke the protocol (`what`), and returns the error.
    fn broken(&mut self, what: String) -> IsolateError {
        let error = IsolateError::Protocol {
            fmu: self.fmu.clone(),
            call: self.in_progress().name(),
            what,
        };
        self.gone = Some(error.to_string());
        self.process.kill();
        self.pending.clear();
        error
    }

    /// The error of a worker that ended during the call in progress, with how it ended.
    fn died(&mut self) -> IsolateError {
        let call = self.in_progress();
        let deadline = self.timeout.map(|t| Instant::now() + t);
        let how = match self.process.close(deadline) {
            Ok((status, false)) => describe(status),
            Ok((_, true)) => "its pipe closed, and it was killed when it did not end".into(),
            Err(e) => format!("cannot wait for it: {e}"),
        };
        let error = IsolateError::Died {
            fmu: self.fmu.clone(),
            call: call.name(),
            how,
        };
        self.gone = Some(error.to_string());
        self.pending.clear();
        error
    }
}

impl Slave for IsolatedSlave {
    fn n_inputs(&self) -> usize {
        self.n_inputs
    }

    fn n_outputs(&self) -> usize {
        self.n_outputs
    }

    fn set_inputs(&mut self, u: &[f64]) -> Result<(), SlaveError> {
        if u.len() != self.n_inputs {
            return Err(
                format!("{} inputs given, the slave has {}", u.len(), self.n_inputs).into(),
            );
        }
        Ok(self.queue(Call::SetInputs, protocol::SET_INPUTS, u)?)
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), SlaveError> {
        Ok(self.queue(Call::DoStep(t), protocol::DO_STEP, &[t, h])?)
    }

    fn get_outputs(&mut self, y: &mut [f64]) -> Result<(), SlaveError> {
        if y.len() != self.n_outputs {
            return Err(format!(
                "{} outputs asked for, the slave has {}",
                y.len(),
                self.n_outputs
            )
            .into());
        }
        self.queue(Call::GetOutputs, protocol::GET_OUTPUTS, &[])?;
        Ok(self.settle(Some(y))?)
    }

    fn restart(&mut self) -> Result<(), SlaveError> {
        Ok(self.queue(Call::Restart, protocol::RESTART, &[])?)
    }
}

impl EndingSlave for IsolatedSlave {
    /// fmi2Terminate in the worker, then the worker's end (which frees the instance): a
    /// crash there is an error naming fmi2FreeInstance and how the worker ended.
    fn end(&mut self) -> Result<(), SlaveError> {
        self.queue(Call::End, protocol::END, &[])?;
        self.settle(None)?;
        let deadline = self.timeout.map(|t| Instant::now() + t);
        let (status, killed) = self.process.close(deadline)?;
        if killed {
            return Err(IsolateError::TimedOut {
                fmu: self.fmu.clone(),
                call: "fmi2FreeInstance".into(),
                seconds: self.timeout.unwrap_or_default(),
            }
            .into());
        }
        if !status.success() {
            return Err(IsolateError::Died {
                fmu: self.fmu.clone(),
                call: "fmi2FreeInstance (after fmi2Terminate)".into(),
                how: describe(status),
            }
            .into());
        }
        Ok(())
    }
}
