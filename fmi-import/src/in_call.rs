//! Noticing an FMU that ends the process inside an FMI call (`exit(0)` in `fmi2DoStep`):
//! each call marks its thread as inside that function, and an `atexit` hook, registered
//! with the first instance, turns an exit during a call into a message on stderr and the
//! exit status [`EXIT_IN_FMI_CALL`], so a run the FMU cut short never looks like success.

use std::cell::Cell;
use std::ffi::c_int;
use std::io::Write;
use std::sync::Once;

/// The exit status of a process that an FMU ended inside an FMI call (EX_SOFTWARE).
pub const EXIT_IN_FMI_CALL: i32 = 70;

thread_local! {
    /// The FMI function this thread is inside, if any. `exit()` runs the `atexit` hooks on
    /// the thread that called it, which is the FMU's, so the hook reads the right one.
    static IN_CALL: Cell<Option<&'static str>> = const { Cell::new(None) };
}

extern "C" {
    fn atexit(hook: extern "C" fn()) -> c_int;
    fn _exit(status: c_int) -> !;
}

/// The hook: if the exit comes from inside an FMI call, says so and exits non-zero.
extern "C" fn exit_during_call() {
    if let Some(function) = IN_CALL.with(Cell::get) {
        let _ = writeln!(
            std::io::stderr(),
            "error: the FMU ended the process (exit) inside {function}; the run did not complete"
        );
        // SAFETY: _exit ends the process at once, which is what is wanted here.
        unsafe { _exit(EXIT_IN_FMI_CALL) }
    }
}

/// Registers the hook once per process.
pub(crate) fn watch_exits() {
    static REGISTER: Once = Once::new();
    REGISTER.call_once(|| {
        // SAFETY: the hook is a plain function that lives as long as the process.
        if unsafe { atexit(exit_during_call) } != 0 {
            log::warn!("cannot register the atexit hook that reports an FMU calling exit()");
        }
    });
}

/// Marks the current thread as inside `function` until dropped.
pub(crate) struct InCall(Option<&'static str>);

impl InCall {
    /// Enters `function`.
    pub(crate) fn enter(function: &'static str) -> Self {
        Self(IN_CALL.with(|c| c.replace(Some(function))))
    }
}

impl Drop for InCall {
    fn drop(&mut self) {
        IN_CALL.with(|c| c.set(self.0));
    }
}
