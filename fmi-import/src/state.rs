//! [`FmuState`]: an owned handle to an FMU state (`fmi2FMUstate`) taken from an instance.
//!
//! A state may only be freed by the instance it came from, and never concurrently with another
//! call on that instance. So dropping an `FmuState` does not call the FMU: it queues the handle
//! in the instance's [`StateBook`], and the instance frees queued handles at its next FMU-state
//! call and when it is dropped (before `fmi2FreeInstance`). Use
//! [`super::Instance::free_fmu_state`] to free a state at once.

use std::collections::HashSet;
use std::sync::{Arc, Mutex};

use fmi_sys::fmi2;

use super::instance::InstanceState;

/// An FMU state taken with [`super::Instance::get_fmu_state`] or created with
/// [`super::Instance::deserialize_fmu_state`]; restore it with
/// [`super::Instance::set_fmu_state`] on the same instance.
pub struct FmuState {
    pub(crate) handle: fmi2::fmi2FMUstate,
    pub(crate) book: Arc<StateBook>,
    pub(crate) owner: String,
    /// The instance's state-machine state when the FMU state was taken (`None` if deserialized).
    pub(crate) machine: Option<InstanceState>,
}

// SAFETY: the handle is an opaque token; it is only passed to the FMU by the owning instance,
// and dropping the state only touches the mutex-protected book.
unsafe impl Send for FmuState {}
// SAFETY: as above; `&FmuState` gives no access to the FMU.
unsafe impl Sync for FmuState {}

impl FmuState {
    /// The name of the instance this state belongs to.
    pub fn owner(&self) -> &str {
        &self.owner
    }
}

impl std::fmt::Debug for FmuState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FmuState")
            .field("owner", &self.owner)
            .field("handle", &self.handle)
            .field("machine", &self.machine)
            .finish()
    }
}

impl Drop for FmuState {
    fn drop(&mut self) {
        if !self.handle.is_null() {
            self.book.release(self.handle);
        }
    }
}

/// The FMU states of one instance that are alive or waiting to be freed.
#[derive(Default)]
pub(crate) struct StateBook(Mutex<Book>);

#[derive(Default)]
struct Book {
    /// False once the instance has freed everything on drop.
    closed: bool,
    live: HashSet<usize>,
    dropped: Vec<usize>,
}

impl StateBook {
    fn book(&self) -> std::sync::MutexGuard<'_, Book> {
        self.0
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// Records a new live handle.
    pub(crate) fn add(&self, handle: fmi2::fmi2FMUstate) {
        self.book().live.insert(handle as usize);
    }

    /// Forgets a handle the instance frees itself.
    pub(crate) fn remove(&self, handle: fmi2::fmi2FMUstate) {
        self.book().live.remove(&(handle as usize));
    }

    /// Queues a dropped handle for freeing (unless the instance is already gone).
    fn release(&self, handle: fmi2::fmi2FMUstate) {
        let mut book = self.book();
        if !book.closed && book.live.remove(&(handle as usize)) {
            book.dropped.push(handle as usize);
        }
    }

    /// Takes the handles queued for freeing.
    pub(crate) fn take_dropped(&self) -> Vec<fmi2::fmi2FMUstate> {
        std::mem::take(&mut self.book().dropped)
            .into_iter()
            .map(|h| h as fmi2::fmi2FMUstate)
            .collect()
    }

    /// Closes the book: returns every handle still to free; later drops are ignored.
    pub(crate) fn close(&self) -> Vec<fmi2::fmi2FMUstate> {
        let mut book = self.book();
        book.closed = true;
        let mut all: Vec<usize> = book.live.drain().collect();
        all.append(&mut book.dropped);
        all.into_iter().map(|h| h as fmi2::fmi2FMUstate).collect()
    }
}
