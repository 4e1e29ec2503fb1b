//! The live instances of the process, keyed by the opaque handle given to the importer as
//! `fmi2Component`.
//!
//! The handle is a number, never a pointer the FMU dereferences: a NULL, stale (freed) or
//! made-up component is recognised as unknown instead of being read as memory.
//!
//! The instances sit in a fixed table in static memory ([`CAPACITY`] entries, no heap), so
//! a lookup racing with `fmi2FreeInstance` never reads freed memory, and unloading the
//! library after its last instance is freed leaks nothing. Each entry owns one cache line
//! and one atomic word: the generation of its instance (part of the handle, so a freed
//! handle stays unknown after its entry is reused), a *live* and a *busy* flag (a call
//! holds the instance). A call takes its instance with one compare-and-swap and gives it
//! back with a store: calls on distinct instances share no memory and run in parallel, and
//! a call made while another thread is inside the same instance is refused instead of
//! racing. The refused call returns fmi2Error; it cannot touch the instance, so it leaves
//! its generation in the entry's *refused* word, and the next call that holds the instance
//! (normally the one it collided with) reports the refusal through the instance's logger
//! ([`Guard::take_refusal`]).
//!
//! Each shared library links its own copy of this registry; a handle only resolves for the
//! model type it was created with.

use super::instance::Instance;
use super::logging::Logger;
use super::Model;
use std::any::TypeId;
use std::ops::{Deref, DerefMut};
use std::ptr;
use std::sync::atomic::{AtomicPtr, AtomicU64, Ordering};
use std::sync::Arc;

/// How many instances of one shared library can be live at once. The table takes 64 bytes
/// of zero-initialised static memory per entry (256 KiB), of which the pages of entries
/// never used are never touched.
pub const CAPACITY: usize = 4096;

/// An instance with the logger it reports to.
#[repr(C)]
pub struct Slot<M: Model> {
    /// `TypeId::of::<Slot<M>>()`, first so that a type-erased entry can be checked.
    kind: TypeId,
    /// The importer's logger (immutable after instantiation except for its category mask);
    /// shared so that messages can be emitted after the instance is given back.
    pub logger: Arc<Logger>,
    /// The instance.
    pub instance: Instance<M>,
}

impl<M: Model> Slot<M> {
    /// `instance`, reporting to `logger`.
    pub fn new(logger: Logger, instance: Instance<M>) -> Self {
        Self {
            kind: TypeId::of::<Self>(),
            logger: Arc::new(logger),
            instance,
        }
    }
}

/// Why a handle gave no instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refused {
    /// NULL, freed, made up, or of another model type.
    Unknown,
    /// Another call holds the instance (a later call logs the refusal).
    Busy,
}

const LIVE: u64 = 1;
const BUSY: u64 = 2;
const FLAG_BITS: u32 = 2;
/// Handle layout: bits 0–3 zero (so handles look like aligned pointers), bits 4–15 the
/// entry index, the bits above the generation (≥ 1, so no handle is NULL).
const INDEX_SHIFT: u32 = 4;
const GENERATION_SHIFT: u32 = 16;
/// Generations wrap below this bound, so every handle fits in a `usize`.
const GENERATION_LIMIT: u64 = 1 << (usize::BITS - GENERATION_SHIFT - 1);
const _: () = assert!(CAPACITY <= 1 << (GENERATION_SHIFT - INDEX_SHIFT));

/// One table entry: an instance's type-erased `Box<Slot<M>>`, its word
/// `generation << FLAG_BITS | flags` and the generation of the last refused call (0: none).
#[repr(align(64))]
struct Entry {
    word: AtomicU64,
    slot: AtomicPtr<()>,
    refused: AtomicU64,
}

impl Entry {
    const fn new() -> Self {
        Self {
            word: AtomicU64::new(0),
            slot: AtomicPtr::new(ptr::null_mut()),
            refused: AtomicU64::new(0),
        }
    }
}

/// A fixed table of `N` entries.
pub struct Table<const N: usize> {
    entries: [Entry; N],
}

static TABLE: Table<CAPACITY> = Table::new();

/// Registers `slot` and returns its handle, or gives it back if [`CAPACITY`] instances are
/// live.
pub fn insert<M: Model>(slot: Slot<M>) -> Result<usize, Slot<M>> {
    TABLE.insert(slot)
}

/// Takes the instance registered under `handle` for one call.
pub fn acquire<M: Model>(handle: usize) -> Result<Guard<'static, M>, Refused> {
    TABLE.acquire(handle)
}

impl<const N: usize> Table<N> {
    /// An empty table.
    pub const fn new() -> Self {
        assert!(N <= CAPACITY, "the handle has bits for CAPACITY entries");
        Self {
            entries: [const { Entry::new() }; N],
        }
    }

    /// See [`insert`].
    pub fn insert<M: Model>(&self, slot: Slot<M>) -> Result<usize, Slot<M>> {
        let boxed = Box::into_raw(Box::new(slot));
        for (index, entry) in self.entries.iter().enumerate() {
            let word = entry.word.load(Ordering::Relaxed);
            if word & (LIVE | BUSY) != 0 {
                continue;
            }
            let generation = (word >> FLAG_BITS) % (GENERATION_LIMIT - 1) + 1;
            let claimed = generation << FLAG_BITS;
            if entry
                .word
                .compare_exchange(word, claimed | BUSY, Ordering::Acquire, Ordering::Relaxed)
                .is_err()
            {
                continue;
            }
            entry.slot.store(boxed.cast(), Ordering::Relaxed);
            entry.word.store(claimed | LIVE, Ordering::Release);
            return Ok(handle(index, generation));
        }
        // SAFETY: `boxed` came from Box::into_raw above and was not published.
        Err(*unsafe { Box::from_raw(boxed) })
    }

    /// See [`acquire`].
    pub fn acquire<M: Model>(&self, handle: usize) -> Result<Guard<'_, M>, Refused> {
        if handle & ((1 << INDEX_SHIFT) - 1) != 0 {
            return Err(Refused::Unknown);
        }
        let index = (handle >> INDEX_SHIFT) & ((1 << (GENERATION_SHIFT - INDEX_SHIFT)) - 1);
        let generation = (handle >> GENERATION_SHIFT) as u64;
        let entry = self.entries.get(index).ok_or(Refused::Unknown)?;
        if generation == 0 || generation >= GENERATION_LIMIT {
            return Err(Refused::Unknown);
        }
        let live = generation << FLAG_BITS | LIVE;
        if let Err(current) =
            entry
                .word
                .compare_exchange(live, live | BUSY, Ordering::Acquire, Ordering::Relaxed)
        {
            if current != live | BUSY {
                return Err(Refused::Unknown);
            }
            entry.refused.store(generation, Ordering::Relaxed);
            return Err(Refused::Busy);
        }
        let slot = entry.slot.load(Ordering::Relaxed);
        let guard = Guard {
            entry,
            live,
            slot: slot.cast(),
        };
        // SAFETY: a live entry holds a `Box<Slot<_>>`, whose `repr(C)` layout starts with
        // its TypeId; the acquire above synchronises with the release that published it.
        if unsafe { *slot.cast::<TypeId>() } != TypeId::of::<Slot<M>>() {
            // Give it back untouched: the entry belongs to another model type.
            drop(guard);
            return Err(Refused::Unknown);
        }
        Ok(guard)
    }
}

fn handle(index: usize, generation: u64) -> usize {
    // The generation is below GENERATION_LIMIT, so the shift fits in a usize.
    ((generation as usize) << GENERATION_SHIFT) | (index << INDEX_SHIFT)
}

/// One call's exclusive hold on an instance; dropping it gives the instance back.
pub struct Guard<'a, M: Model> {
    entry: &'a Entry,
    /// The entry's word while live and not busy.
    live: u64,
    slot: *mut Slot<M>,
}

impl<M: Model> Guard<'_, M> {
    /// Whether a call was refused because it came while the instance was busy, since the
    /// last time this was asked; clears the mark.
    pub fn take_refusal(&self) -> bool {
        let generation = self.live >> FLAG_BITS;
        self.entry.refused.load(Ordering::Relaxed) == generation
            && self.entry.refused.swap(0, Ordering::Relaxed) == generation
    }

    /// Unregisters the instance and returns it; its handle becomes unknown.
    pub fn free(self) -> Box<Slot<M>> {
        let this = std::mem::ManuallyDrop::new(self);
        this.entry.slot.store(ptr::null_mut(), Ordering::Relaxed);
        this.entry.word.store(this.live & !LIVE, Ordering::Release);
        // SAFETY: the entry held this Box and no longer refers to it; nobody else can
        // reach it.
        unsafe { Box::from_raw(this.slot) }
    }
}

impl<M: Model> Deref for Guard<'_, M> {
    type Target = Slot<M>;
    fn deref(&self) -> &Slot<M> {
        // SAFETY: the busy flag gives this guard exclusive access to the live slot.
        unsafe { &*self.slot }
    }
}

impl<M: Model> DerefMut for Guard<'_, M> {
    fn deref_mut(&mut self) -> &mut Slot<M> {
        // SAFETY: as above.
        unsafe { &mut *self.slot }
    }
}

impl<M: Model> Drop for Guard<'_, M> {
    fn drop(&mut self) {
        self.entry.word.store(self.live, Ordering::Release);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::logging::Record;
    use crate::test_model::Echo;
    use std::sync::atomic::AtomicUsize;
    use std::sync::Barrier;

    fn slot<const ID: u8>() -> Slot<Echo<ID>> {
        let logger = Logger::new(None, ptr::null_mut(), c"unit", false, &[]);
        Slot::new(logger, Instance::new(Echo::<ID>))
    }

    fn remove<M: Model, const N: usize>(
        table: &Table<N>,
        handle: usize,
    ) -> Result<Box<Slot<M>>, Refused> {
        table.acquire::<M>(handle).map(Guard::free)
    }

    fn refusal<M: Model, const N: usize>(table: &Table<N>, handle: usize) -> Option<Refused> {
        table.acquire::<M>(handle).err()
    }

    #[test]
    fn only_live_handles_of_the_right_model_resolve() {
        let table = Table::<4>::new();
        let h = table.insert(slot::<0>()).ok().expect("room");
        assert!(table.acquire::<Echo>(h).is_ok());
        for bad in [0, h + 1, h + 8, h + (1 << INDEX_SHIFT), h | 0xF, usize::MAX] {
            assert_eq!(
                refusal::<Echo, 4>(&table, bad),
                Some(Refused::Unknown),
                "{bad:#x}"
            );
        }
        // The same handle asked for as another model type.
        assert_eq!(refusal::<Echo<1>, 4>(&table, h), Some(Refused::Unknown));
        // ... which left it untouched.
        assert!(table.acquire::<Echo>(h).is_ok());
        assert_eq!(
            remove::<Echo<1>, _>(&table, h).err(),
            Some(Refused::Unknown)
        );
        assert!(remove::<Echo, _>(&table, h).is_ok());
    }

    #[test]
    fn a_freed_handle_stays_unknown_when_its_entry_is_reused() {
        let table = Table::<1>::new();
        let first = table.insert(slot::<0>()).ok().expect("room");
        remove::<Echo, _>(&table, first).expect("live");
        assert_eq!(refusal::<Echo, 1>(&table, first), Some(Refused::Unknown));
        assert_eq!(
            remove::<Echo, _>(&table, first).err(),
            Some(Refused::Unknown)
        );
        let second = table
            .insert(slot::<0>())
            .ok()
            .expect("the entry is free again");
        assert_ne!(second, first);
        assert_eq!(second & 0xFFF0, first & 0xFFF0, "same entry");
        assert_eq!(refusal::<Echo, 1>(&table, first), Some(Refused::Unknown));
        assert!(table.acquire::<Echo>(second).is_ok());
    }

    #[test]
    fn a_full_table_gives_the_slot_back() {
        let table = Table::<2>::new();
        let a = table.insert(slot::<0>()).ok().expect("room");
        let b = table.insert(slot::<0>()).ok().expect("room");
        assert_ne!(a, b);
        assert!(table.insert(slot::<0>()).is_err());
        remove::<Echo, _>(&table, a).expect("live");
        let c = table.insert(slot::<0>()).ok().expect("room after a free");
        assert!(table.acquire::<Echo>(b).is_ok() && table.acquire::<Echo>(c).is_ok());
    }

    #[test]
    fn a_call_on_a_busy_instance_is_refused_and_the_instance_survives() {
        let table = Table::<2>::new();
        let h = table.insert(slot::<0>()).ok().expect("room");
        let held = table.acquire::<Echo>(h).expect("live");
        std::thread::scope(|s| {
            s.spawn(|| {
                assert_eq!(refusal::<Echo, 2>(&table, h), Some(Refused::Busy));
                assert_eq!(refusal::<Echo, 2>(&table, h), Some(Refused::Busy));
                // Freeing a busy instance is refused as well.
                assert_eq!(remove::<Echo, _>(&table, h).err(), Some(Refused::Busy));
            });
        });
        assert!(held.take_refusal());
        assert!(!held.take_refusal(), "reported once");
        drop(held);
        let again = table.acquire::<Echo>(h).expect("given back");
        assert!(!again.take_refusal());
        drop(again);
        // A refusal left in an entry is not reported to the next instance in it.
        let held = table.acquire::<Echo>(h).expect("live");
        std::thread::scope(|s| {
            s.spawn(|| assert_eq!(refusal::<Echo, 2>(&table, h), Some(Refused::Busy)));
        });
        held.free();
        let next = table.insert(slot::<0>()).ok().expect("room");
        assert_eq!(next & 0xFFF0, h & 0xFFF0, "same entry");
        assert!(!table.acquire::<Echo>(next).expect("live").take_refusal());
    }

    #[test]
    fn concurrent_calls_on_one_instance_never_overlap() {
        // Four threads hammer one instance while four others use their own: every granted
        // call pushes a record without atomics, so an overlap would lose pushes (or crash).
        static TABLE: Table<8> = Table::new();
        const CALLS: usize = 20_000;
        let shared = TABLE.insert(slot::<0>()).ok().expect("room");
        let granted = AtomicUsize::new(0);
        let barrier = Barrier::new(8);
        std::thread::scope(|s| {
            for _ in 0..4 {
                s.spawn(|| {
                    barrier.wait();
                    for _ in 0..CALLS {
                        if let Ok(mut guard) = TABLE.acquire::<Echo>(shared) {
                            guard.instance.records.push(Record::error(String::new()));
                            granted.fetch_add(1, Ordering::Relaxed);
                        }
                    }
                });
            }
            for _ in 0..4 {
                s.spawn(|| {
                    let own = TABLE.insert(slot::<0>()).ok().expect("room");
                    barrier.wait();
                    for _ in 0..CALLS {
                        let mut guard = TABLE.acquire::<Echo>(own).expect("never contended");
                        guard.instance.records.push(Record::error(String::new()));
                    }
                    let own = remove::<Echo, _>(&TABLE, own).expect("live");
                    assert_eq!(own.instance.records.len(), CALLS);
                });
            }
        });
        let shared = remove::<Echo, _>(&TABLE, shared).expect("live");
        let granted = granted.into_inner();
        assert_eq!(shared.instance.records.len(), granted);
        assert!(granted > 0);
    }
}
