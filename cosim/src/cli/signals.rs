//! SIGINT and SIGTERM. [`install`] (called by [`super::main`]) sets the one handler of the
//! process. By default a signal ends the command at once with status 130, after removing
//! what the exit would otherwise leave ([`atomic_write::remove_temporary`]): the
//! unpacked FMUs and SSPs and the temporary files of atomic writes in progress, whose targets
//! keep their old content. A command that can stop cleanly (`cosim ilc`) asks for [`stop_flag`]: the
//! first signal then only sets the flag, and a second one exits as above.

use anyhow::Context;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::sync::OnceLock;

/// The flag of [`stop_flag`], once a command asked for it.
static STOP: OnceLock<Arc<AtomicBool>> = OnceLock::new();

/// Installs the handler; call once per process.
pub fn install() -> anyhow::Result<()> {
    let signals = AtomicUsize::new(0);
    ctrlc::set_handler(move || {
        let first = signals.fetch_add(1, Ordering::SeqCst) == 0;
        match STOP.get() {
            Some(stop) if first => {
                stop.store(true, Ordering::SeqCst);
                eprintln!("\nstopping after the current trial (signal again to quit at once)");
            }
            _ => {
                atomic_write::remove_temporary();
                std::process::exit(130);
            }
        }
    })
    .context("cannot install the SIGINT/SIGTERM handler")
}

/// The flag the first signal sets instead of ending the process (see the module docs).
/// Without [`install`] (the CLI run as a library) no signal sets it.
pub fn stop_flag() -> Arc<AtomicBool> {
    Arc::clone(STOP.get_or_init(|| Arc::new(AtomicBool::new(false))))
}
