//! Out-of-process slaves: a [`Slave`](crate::Slave) (an FMU instance) hosted in a
//! child process, so that a crash, an abort, an `exit()` or a hang of the FMU's code ends
//! only the child, and the master reports it (the FMU, the FMI function, the signal or exit
//! status, or the timeout) and keeps what it computed. After the Open Simulation Platform's
//! proxy-fmu.
//!
//! - [`IsolatedSlave`] (`proxy`): the master's side, a `Slave` and
//!   [`EndingSlave`](crate::EndingSlave) like the in-process one, so every master
//!   algorithm runs on it unchanged. Calls without an answer are queued and sent with the
//!   next that has one: a communication step is one batch of requests and one answer.
//! - [`WorkerChannel`] (`worker`): the child's side, which serves any `EndingSlave`.
//! - [`IsolatedService`] and [`ServiceChannel`] (`service`): the same child process
//!   answering requests of one kind, a vector of f64 for a vector of f64 (norm-optimal
//!   ILC's model: a feedforward in, its sensitivity out), over the worker's stdin and
//!   stdout (`pipe`: reads that retry briefly, then wait, until a deadline), since an answer
//!   can be far larger than the mailbox.
//! - `protocol`: the messages; `child`: the worker process (its process group, its death with
//!   the master, its `TMPDIR`); `shared`: the `memfd` mapping both processes share, holding
//!   `progress` (the call the worker is in) and `mailbox` (the batches and answers);
//!   `futex`: the waits for the other side, spinning, yielding, then sleeping on a futex.
//!
//! What a command adds is how its worker builds the slave (the `cosim` CLI starts its own
//! binary as `cosim __fmu-worker COMMAND ARGS`, `cli/isolate.rs`) and what the greeting tells
//! the master besides the slave's shape ([`Greeting::command`]).
//!
//! Invariants:
//! - Results equal the in-process slave's bit for bit: values cross as f64 bit patterns,
//!   and the worker runs the same slave type.
//! - No worker outlives its proxy: dropping the proxy closes the mailbox (a service's: its
//!   requests pipe) and kills a worker
//!   that has not ended within a second; a master that dies (even by SIGKILL) takes the worker
//!   along (`PR_SET_PDEATHSIG` of the thread that started it).
//! - Nothing the worker unpacks outlives it: its `TMPDIR` is a directory of the master's,
//!   removed when the worker has ended and listed for the signal handler meanwhile.
//! - A call that exceeds [`Isolation::call_timeout`] kills the worker, and every later call
//!   of the proxy fails naming that first failure.

mod child;
mod futex;
mod mailbox;
mod pipe;
mod progress;
mod protocol;
mod proxy;
mod service;
mod shared;
mod worker;

pub use protocol::Greeting;
pub use proxy::{IsolateError, IsolatedSlave, Isolation};
pub use service::{IsolatedService, ServiceChannel};
pub use worker::WorkerChannel;
