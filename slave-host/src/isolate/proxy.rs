//! [`IsolatedSlave`]: the master's side of a slave that lives in a worker process.
//!
//! Requests whose answer carries nothing (set inputs, step, restart) are queued and sent
//! with the next one that returns something (get outputs, end) as one batch through the
//! shared mailbox, and the worker answers the batch once (the outputs, or the failure with
//! the call's sequence number), so a communication step is one batch and one answer; a
//! failure of a queued call is returned by the call that waits.
//! Which call a crash or a hang is in, and since when, the master reads from the worker's
//! shared [`Progress`](super::progress::Progress); a call is allowed
//! [`Isolation::call_timeout`] from the moment the worker began it.

use super::child::{describe, WorkerProcess, WorkerStdio};
use super::mailbox::{self, WaitFailure};
use super::protocol::{self, Answer, Expected, Greeting};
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

    /// What the worker answers when the call, last in its batch, succeeds.
    fn expected(self, n_outputs: usize) -> Expected {
        match self {
            Call::SetUp => Expected::Message,
            Call::GetOutputs => Expected::Outputs(n_outputs),
            Call::End => Expected::Ok,
            Call::SetInputs | Call::DoStep(_) | Call::Restart => Expected::Nothing,
        }
    }
}

/// A [`Slave`] whose FMU instance lives in a worker process ([`super::WorkerChannel`]).
pub struct IsolatedSlave {
    process: WorkerProcess,
    fmu: String,
    timeout: Option<Duration>,
    n_inputs: usize,
    n_outputs: usize,
    /// The calls queued or sent and not settled, with their sequence numbers (the set-up
    /// is 0).
    pending: VecDeque<(u64, Call)>,
    next: u64,
    /// The number of the last batch sent ([`mailbox::SET_UP_BATCH`]: the set-up).
    batch: u32,
    /// The queued requests, the next batch.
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
        let process = WorkerProcess::spawn(&isolation.program, args, WorkerStdio::Null).map_err(
            |source| IsolateError::Start {
                fmu: fmu.clone(),
                source,
            },
        )?;
        let mut slave = Self {
            process,
            fmu,
            timeout: isolation.call_timeout,
            n_inputs: 0,
            n_outputs: 0,
            pending: VecDeque::from([(0, Call::SetUp)]),
            next: 1,
            batch: mailbox::SET_UP_BATCH,
            request: Vec::new(),
            answer: Vec::new(),
            gone: None,
        };
        slave.settle(None)?;
        let greeting: Greeting<T> = serde_json::from_slice(&slave.answer)
            .map_err(|e| slave.broken(format!("greeting: {e}")))?;
        let most = mailbox::MOST_VALUES;
        if greeting.n_inputs.max(greeting.n_outputs) > most {
            return Err(slave.broken(format!(
                "greeting: {} inputs and {} outputs, more than the {most} of each it can have",
                greeting.n_inputs, greeting.n_outputs
            )));
        }
        slave.n_inputs = greeting.n_inputs;
        slave.n_outputs = greeting.n_outputs;
        Ok((slave, greeting.command))
    }

    /// Queues a request of `call` with `args` after its tag (sending the queue first, and
    /// returning its failure, if the request would not fit in the batch).
    fn queue(&mut self, call: Call, tag: u8, args: &[f64]) -> Result<(), IsolateError> {
        self.check_alive()?;
        if self.request.len() + 1 + 8 * args.len() > mailbox::AREA {
            self.settle(None)?;
        }
        self.request.push(tag);
        protocol::put_f64s(&mut self.request, args);
        self.pending.push_back((self.next, call));
        self.next += 1;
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

    /// Sends the queue as a batch and waits for its answer, which settles every pending
    /// call: the outputs of a last [`Call::GetOutputs`] go into `outputs`, a greeting's
    /// message into `self.answer`; returns the failure.
    fn settle(&mut self, outputs: Option<&mut [f64]>) -> Result<(), IsolateError> {
        let Some(&(first, _)) = self.pending.front() else {
            return Ok(());
        };
        let (_, last) = *self.pending.back().expect("a call is pending");
        // The set-up's answer comes unasked.
        if !self.request.is_empty() {
            self.batch = self.batch.wrapping_add(1);
            self.process.post(self.batch, first, &self.request);
            self.request.clear();
        }
        let limit = (1 + 8 * self.n_outputs).max(13 + protocol::MAX_MESSAGE);
        let mut answer = std::mem::take(&mut self.answer);
        let waited = self
            .process
            .wait_answer(self.batch, limit, self.timeout, &mut answer);
        let settled = match waited {
            Ok(()) => self
                .read_answer(&answer, last, outputs)
                .map(|message| message.map(<[u8]>::to_vec)),
            Err(failure) => Err(self.wait_failed(failure)),
        };
        self.answer = answer;
        self.pending.clear();
        if let Some(message) = settled? {
            self.answer = message;
        }
        Ok(())
    }

    /// Checks the `answer` to the pending calls (the last being `last`) and takes it: the
    /// outputs into `outputs`; returns the greeting's message.
    fn read_answer<'a>(
        &mut self,
        answer: &'a [u8],
        last: Call,
        outputs: Option<&mut [f64]>,
    ) -> Result<Option<&'a [u8]>, IsolateError> {
        match protocol::parse_answer(answer, last.expected(self.n_outputs)) {
            Err(what) => Err(self.broken(what)),
            Ok(Answer::Done) => Ok(None),
            Ok(Answer::Outputs(bytes)) => {
                if let Some(y) = outputs {
                    protocol::get_f64s(bytes, y);
                }
                Ok(None)
            }
            Ok(Answer::Message(message)) => Ok(Some(message)),
            Ok(Answer::Failed { seq, message }) => {
                if !self.pending.iter().any(|&(s, _)| s == seq) {
                    return Err(self.broken(format!("a failure of call {seq}, not pending")));
                }
                Err(IsolateError::Failed(
                    String::from_utf8_lossy(message).into_owned(),
                ))
            }
        }
    }

    /// The error of a wait that ended without an answer; a worker that ended or timed out
    /// is an error naming the call in progress.
    fn wait_failed(&mut self, failure: WaitFailure) -> IsolateError {
        match failure {
            WaitFailure::Ended => self.died(),
            WaitFailure::Malformed(what) => self.broken(what),
            WaitFailure::TimedOut => {
                let call = self.in_progress();
                self.process.kill();
                let error = IsolateError::TimedOut {
                    fmu: self.fmu.clone(),
                    call: call.name(),
                    seconds: self.timeout.unwrap_or_default(),
                };
                self.gone = Some(error.to_string());
                self.pending.clear();
                error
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
            Ok((_, true)) => {
                "it could not be waited for, and was killed when it did not end".into()
            }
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

#[cfg(test)]
mod tests {
    //! The master's side against workers that are shell commands: one that exits, one that
    //! hangs, one that writes a hostile answer into the shared memory (at descriptor 3).
    use super::*;

    fn spawn_sh(script: &str, timeout: Option<f64>) -> (Result<(), IsolateError>, Duration) {
        let isolation = Isolation {
            program: "/bin/sh".into(),
            call_timeout: timeout.map(Duration::from_secs_f64),
        };
        let args = [OsString::from("-c"), OsString::from(script)];
        let start = Instant::now();
        let spawned =
            IsolatedSlave::spawn::<serde_json::Value>(&isolation, &args, Path::new("X.fmu"));
        (spawned.map(|_| ()), start.elapsed())
    }

    #[test]
    fn a_worker_that_exits_is_named_with_its_status() {
        let (result, _) = spawn_sh("exit 3", None);
        let err = result.unwrap_err().to_string();
        assert!(
            err.starts_with("the isolated process of FMU X.fmu died in the set-up")
                && err.ends_with("(exit status 3)"),
            "{err}"
        );
    }

    #[test]
    fn a_worker_that_hangs_before_it_starts_is_ended_by_the_timeout() {
        let (result, took) = spawn_sh("exec sleep 60", Some(0.3));
        let err = result.unwrap_err().to_string();
        assert!(
            err.starts_with("FMU X.fmu: the set-up")
                && err.ends_with("exceeded --call-timeout 0.3 s; its isolated process was killed"),
            "{err}"
        );
        assert!(
            took >= Duration::from_millis(300) && took < Duration::from_secs(30),
            "{took:?}"
        );
    }

    #[test]
    fn an_answer_longer_than_the_limit_is_refused_without_reading_it() {
        // The answer's length word, then its batch number (little-endian, through the file).
        let script = format!(
            "printf '\\377\\377\\377\\377' | dd of=/proc/self/fd/3 bs=1 seek={} conv=notrunc 2>/dev/null; \
             printf '\\001\\000\\000\\000' | dd of=/proc/self/fd/3 bs=1 seek={} conv=notrunc 2>/dev/null; \
             exec sleep 60",
            mailbox::ANSWER_LEN,
            mailbox::ANSWER_BATCH
        );
        let (result, took) = spawn_sh(&script, None);
        let err = result.unwrap_err().to_string();
        assert!(
            err.starts_with(
                "the isolated process of FMU X.fmu sent a malformed answer to the set-up"
            ) && err.contains(": an answer of 4294967295 bytes, more than the limit of"),
            "{err}"
        );
        // The worker was killed, not waited for.
        assert!(took < Duration::from_secs(30), "{took:?}");
    }
}
