//! [`WorkerChannel`]: the worker's side. It takes the shared memory its master passed
//! (`shared`) before any FMU code is loaded, and points file descriptor 1 at stderr and 0
//! at `/dev/null`, so that an FMU that prints (or reads) goes to stderr; then it greets the
//! master and serves its batches of requests on an [`EndingSlave`] until the master closes
//! the mailbox, telling the master through the shared progress which call it is in.

use super::mailbox::{self, Mailbox};
use super::progress::Progress;
use super::protocol::{self, Greeting};
use super::shared::{self, Mapping};
use crate::EndingSlave;
use serde::Serialize;
use std::fs::File;
use std::io;
use std::os::fd::AsRawFd;
use std::sync::Arc;

/// The shared memory of a worker process.
pub struct WorkerChannel {
    mailbox: Mailbox,
    /// What this worker is doing, shared with the master.
    progress: Progress,
}

impl WorkerChannel {
    /// Takes the shared memory its master passed, and stdin and stdout of this process (see
    /// the module docs). Call it first, before opening the FMU; it fails in a process that
    /// no [`super::IsolatedSlave`] started.
    pub fn take_stdio() -> io::Result<Self> {
        let map = Mapping::inherited(mailbox::LEN)?.ok_or_else(|| {
            io::Error::other(format!(
                "{} is not set: an isolated FMU process is started by its master (--isolate)",
                shared::ENV
            ))
        })?;
        let map = Arc::new(map);
        quiet_stdio()?;
        let progress = Progress::new(map.clone());
        // The set-up is call 0.
        progress.begin(0);
        Ok(Self {
            mailbox: Mailbox::new(map),
            progress,
        })
    }

    /// Tells the master that the slave could not be set up, with `message` (it reports it
    /// as its own error).
    pub fn refuse(self, message: &str) -> io::Result<()> {
        let mut answer = Vec::new();
        protocol::put_failure(&mut answer, 0, message)?;
        self.mailbox.post_answer(mailbox::SET_UP_BATCH, &answer)
    }

    /// Greets the master with the slave's shape and `command`, then serves its batches of
    /// requests on `slave` until the master closes the mailbox. A batch runs until its first
    /// call that fails; the answer is that failure, or the last call's result when it
    /// returns something (outputs, the end), or nothing.
    pub fn serve<S, T>(self, slave: &mut S, command: T) -> io::Result<()>
    where
        S: EndingSlave + ?Sized,
        T: Serialize,
    {
        let (n_in, n_out) = (slave.n_inputs(), slave.n_outputs());
        let most = mailbox::MOST_VALUES;
        if n_in.max(n_out) > most {
            let message = format!(
                "the slave has {n_in} inputs and {n_out} outputs; an isolated one can have at \
                 most {most} of each"
            );
            return self.refuse(&message);
        }
        let greeting = Greeting {
            n_inputs: n_in,
            n_outputs: n_out,
            command,
        };
        let json = serde_json::to_vec(&greeting)?;
        if json.len() > protocol::MAX_MESSAGE {
            let message = format!(
                "the slave's greeting has {} bytes, more than the limit of {}",
                json.len(),
                protocol::MAX_MESSAGE
            );
            return self.refuse(&message);
        }
        let mut answer = Vec::new();
        protocol::put_ok_message(&mut answer, &json)?;
        self.mailbox.post_answer(mailbox::SET_UP_BATCH, &answer)?;
        let mut values = vec![0.0; n_in.max(n_out).max(2)];
        let mut requests = Vec::new();
        let mut last = mailbox::SET_UP_BATCH;
        while let Some((batch, first)) = self.mailbox.wait_requests(last, &mut requests)? {
            last = batch;
            answer.clear();
            self.run_batch(slave, &requests, first, &mut values, &mut answer)?;
            self.mailbox.post_answer(batch, &answer)?;
        }
        Ok(())
    }

    /// Runs the calls of one batch (`requests`, the first numbered `first`) on `slave`
    /// until one fails, and writes the answer into `answer`.
    fn run_batch<S: EndingSlave + ?Sized>(
        &self,
        slave: &mut S,
        requests: &[u8],
        first: u64,
        values: &mut [f64],
        answer: &mut Vec<u8>,
    ) -> io::Result<()> {
        let (n_in, n_out) = (slave.n_inputs(), slave.n_outputs());
        let mut rest = requests;
        let mut seq = first;
        while let Some((&tag, after)) = rest.split_first() {
            // Read before the call begins, so that the master's view of it is the call's.
            let arguments = match tag {
                protocol::SET_INPUTS => n_in,
                protocol::DO_STEP => 2,
                _ => 0,
            };
            let Some((bytes, after)) = after.split_at_checked(8 * arguments) else {
                let message = format!("request {seq} (byte {tag}) is cut short");
                return protocol::put_failure(answer, seq, &message);
            };
            protocol::get_f64s(bytes, &mut values[..arguments]);
            rest = after;
            self.progress.begin(seq);
            let result = match tag {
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
            if let Err(e) = result {
                // The calls after it in the batch are not made, as in process the master
                // would not have made them.
                return protocol::put_failure(answer, seq, &chain(&*e));
            }
            // Only the last call of a batch returns something.
            if rest.is_empty() {
                match tag {
                    protocol::GET_OUTPUTS => {
                        answer.push(protocol::OK);
                        protocol::put_f64s(answer, &values[..n_out]);
                    }
                    protocol::END => answer.push(protocol::OK),
                    _ => {}
                }
            }
            seq += 1;
        }
        Ok(())
    }
}

/// Points descriptor 1 at stderr and 0 at `/dev/null`, so that an FMU that prints (or
/// reads) goes to stderr (and reads nothing).
pub(super) fn quiet_stdio() -> io::Result<()> {
    let null = File::open("/dev/null")?;
    // SAFETY: plain descriptor operations on descriptors this process owns.
    unsafe {
        if libc::dup2(2, 1) < 0 || libc::dup2(null.as_raw_fd(), 0) < 0 {
            return Err(io::Error::last_os_error());
        }
    }
    Ok(())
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
