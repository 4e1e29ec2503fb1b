//! Waiting for a word of shared memory to change, as the two sides of the mailbox do: spin
//! briefly ([`SPIN`], `std::hint::spin_loop`: the other side usually answers within a
//! microsecond or two), then yield the processor between looks (until [`YIELD`]: on a loaded
//! machine the other side may need this core), then sleep on a futex in slices, calling the
//! waiter's check between slices (the master looks whether its worker ended and whether the
//! call timed out). The side that changes the word wakes the futex only when the waiter said
//! it sleeps, so a step whose answer comes quickly makes no system call. The figures are in
//! docs/reliability.md.

use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

/// How long a wait spins before it yields.
pub(super) const SPIN: Duration = Duration::from_micros(20);
/// How long (from its start) a wait yields before it sleeps.
pub(super) const YIELD: Duration = Duration::from_micros(200);

/// A word one side changes and the other waits on, with the waiter's flag that says it
/// sleeps (or is about to).
pub(super) struct Signal<'a> {
    /// The word.
    pub(super) word: &'a AtomicU32,
    /// 1 while the waiter may be asleep on `word`.
    pub(super) sleeping: &'a AtomicU32,
}

impl Signal<'_> {
    /// Sets the word to `value` and wakes the waiter if it sleeps. Whatever was written
    /// before is visible to a waiter that sees `value`.
    pub(super) fn set(&self, value: u32) {
        // SeqCst with the waiter's store of `sleeping` and load of `word`: either it sees the
        // new value or this sees it sleeping.
        self.word.store(value, Ordering::SeqCst);
        if self.sleeping.load(Ordering::SeqCst) != 0 {
            wake(self.word);
        }
    }

    /// Waits until the word is no longer `old` and returns its value; `check` is called
    /// before each sleep and returns how long the sleep may last at most, or why the wait
    /// ends.
    pub(super) fn wait_change<E>(
        &self,
        old: u32,
        mut check: impl FnMut() -> Result<Duration, E>,
    ) -> Result<u32, E> {
        let start = Instant::now();
        let (mut looks, mut yielding) = (0u32, false);
        loop {
            let value = self.word.load(Ordering::Acquire);
            if value != old {
                return Ok(value);
            }
            if yielding {
                std::thread::yield_now();
                if start.elapsed() >= YIELD {
                    break;
                }
            } else {
                std::hint::spin_loop();
                looks += 1;
                // The clock is read every 64 looks while spinning.
                yielding = looks.is_multiple_of(64) && start.elapsed() >= SPIN;
            }
        }
        loop {
            let slice = check()?;
            self.sleeping.store(1, Ordering::SeqCst);
            if self.word.load(Ordering::SeqCst) == old {
                sleep(self.word, old, slice);
            }
            self.sleeping.store(0, Ordering::SeqCst);
            let value = self.word.load(Ordering::Acquire);
            if value != old {
                return Ok(value);
            }
        }
    }
}

/// FUTEX_WAIT on `word` while it holds `old`, for at most `slice` (a wake, a signal or a
/// changed word end it sooner: the caller looks again).
fn sleep(word: &AtomicU32, old: u32, slice: Duration) {
    let timeout = libc::timespec {
        tv_sec: slice.as_secs().min(i32::MAX as u64) as libc::time_t,
        tv_nsec: slice.subsec_nanos() as libc::c_long,
    };
    // SAFETY: FUTEX_WAIT (shared: the word is in a MAP_SHARED mapping) on a live, aligned
    // u32 with a valid relative timeout; it only reads the word.
    unsafe {
        libc::syscall(
            libc::SYS_futex,
            word.as_ptr(),
            libc::FUTEX_WAIT,
            old,
            &timeout as *const libc::timespec,
            std::ptr::null::<u32>(),
            0u32,
        );
    }
}

/// FUTEX_WAKE of the waiter on `word`.
fn wake(word: &AtomicU32) {
    // SAFETY: FUTEX_WAKE on a live, aligned u32; it touches no memory.
    unsafe {
        libc::syscall(
            libc::SYS_futex,
            word.as_ptr(),
            libc::FUTEX_WAKE,
            i32::MAX,
            std::ptr::null::<libc::timespec>(),
            std::ptr::null::<u32>(),
            0u32,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sleeping_waiter_is_woken_by_the_change() {
        let (word, sleeping) = (AtomicU32::new(0), AtomicU32::new(0));
        let signal = Signal {
            word: &word,
            sleeping: &sleeping,
        };
        std::thread::scope(|scope| {
            let waiter = scope.spawn(|| {
                let start = Instant::now();
                // Slices of an hour: only the wake can end the wait in time.
                let value = signal
                    .wait_change(0, || Ok::<_, ()>(Duration::from_secs(3600)))
                    .unwrap();
                (value, start.elapsed())
            });
            // Until the waiter sleeps.
            while sleeping.load(Ordering::SeqCst) == 0 {
                std::thread::sleep(Duration::from_millis(1));
            }
            signal.set(5);
            let (value, waited) = waiter.join().unwrap();
            assert_eq!(value, 5);
            assert!(waited < Duration::from_secs(60), "{waited:?}");
        });
    }

    #[test]
    fn the_check_ends_a_wait_that_sees_no_change() {
        let (word, sleeping) = (AtomicU32::new(3), AtomicU32::new(0));
        let signal = Signal {
            word: &word,
            sleeping: &sleeping,
        };
        let mut checks = 0;
        let result = signal.wait_change(3, || {
            checks += 1;
            if checks == 4 {
                Err("ended")
            } else {
                Ok(Duration::from_millis(2))
            }
        });
        assert_eq!(result, Err("ended"));
        assert_eq!(checks, 4);
        assert_eq!(sleeping.load(Ordering::SeqCst), 0);
        assert_eq!(signal.wait_change(2, || Err("unused")), Ok(3));
    }
}
