//! Waiting for a word of shared memory to change, as the two sides of the mailbox do: spin
//! briefly ([`SPIN`], `std::hint::spin_loop`: the other side usually answers within a
//! microsecond or two), then sleep on a futex in slices, calling the waiter's check between
//! slices (the master looks whether its worker ended and whether the call timed out). The side
//! that changes the word wakes the futex only when the waiter said it sleeps, so a step whose
//! answer comes quickly makes no system call.
//!
//! The spin pays only while the other side runs on a core of its own. On a loaded machine it
//! often does not (it waits for a core, or sleeps itself), and a waiter that spins or yields
//! then holds a core and loses its share of the processor to no purpose. So each waiting side
//! remembers how its recent spins ended ([`Pace`], in its own memory, not in the mapping):
//! after spins that were not answered it sleeps at once for a number of waits that doubles
//! with each further unanswered spin, and an answered spin halves it. The figures are in
//! docs/performance.md ("The isolated FMU over shared memory").

use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

/// How long a wait spins before it sleeps (when its [`Pace`] lets it spin).
pub(super) const SPIN: Duration = Duration::from_micros(50);
/// The most waits in a row that sleep at once, without spinning first.
const MOST_SKIPPED: u32 = 255;

/// What one waiting side remembers of its recent spins: whether the next wait spins first or
/// sleeps at once. Each side has its own, in its own memory, not shared with the other
/// process; it is only a hint, so its words are accessed relaxed.
#[derive(Debug, Default)]
pub(super) struct Pace {
    /// 0 while spins are answered; after unanswered spins, 2^k - 1, k growing by one with
    /// each unanswered spin and falling by one with each answered one.
    backoff: AtomicU32,
    /// How many of the coming waits still sleep at once.
    skip: AtomicU32,
}

impl Pace {
    /// Whether this wait spins first; if not, it is counted as one of the waits that sleep
    /// at once.
    fn spins(&self) -> bool {
        match self.skip.load(Ordering::Relaxed) {
            0 => true,
            n => {
                self.skip.store(n - 1, Ordering::Relaxed);
                false
            }
        }
    }

    /// Records how a wait that spun ended: `answered` within its spin, or not. A single
    /// unanswered spin (the other side had a long call to make) changes nothing yet; each
    /// further one doubles the run of waits that sleep at once, up to [`MOST_SKIPPED`].
    fn spun(&self, answered: bool) {
        let backoff = self.backoff.load(Ordering::Relaxed);
        let backoff = if answered {
            backoff / 2
        } else {
            (2 * backoff + 1).min(2 * MOST_SKIPPED + 1)
        };
        self.backoff.store(backoff, Ordering::Relaxed);
        let skip = if answered { 0 } else { backoff / 2 };
        self.skip.store(skip, Ordering::Relaxed);
    }
}

/// A word one side changes and the other waits on, with the waiter's flag that says it
/// sleeps (or is about to).
pub(super) struct Signal<'a> {
    /// The word.
    pub(super) word: &'a AtomicU32,
    /// 1 while the waiter may be asleep on `word`.
    pub(super) sleeping: &'a AtomicU32,
    /// The waiter's memory of its recent spins.
    pub(super) pace: &'a Pace,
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
        let value = self.word.load(Ordering::Acquire);
        if value != old {
            return Ok(value);
        }
        if self.pace.spins() {
            let start = Instant::now();
            let mut looks = 0u32;
            loop {
                std::hint::spin_loop();
                let value = self.word.load(Ordering::Acquire);
                if value != old {
                    self.pace.spun(true);
                    return Ok(value);
                }
                looks += 1;
                // The clock is read every 64 looks.
                if looks.is_multiple_of(64) && start.elapsed() >= SPIN {
                    break;
                }
            }
            self.pace.spun(false);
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

    /// Whether the next wait of `pace` would spin, without counting it.
    fn would_spin(pace: &Pace) -> bool {
        pace.skip.load(Ordering::Relaxed) == 0
    }

    #[test]
    fn unanswered_spins_make_waits_sleep_at_once_in_runs_that_double() {
        let pace = Pace::default();
        assert!(would_spin(&pace));
        // One slow answer (a long call) changes nothing.
        pace.spun(false);
        assert!(pace.spins());
        // The second in a row: the next wait sleeps at once, then the one after spins.
        pace.spun(false);
        assert!(!pace.spins());
        assert!(pace.spins());
        // Each further unanswered spin doubles the run (3, 7, …), up to MOST_SKIPPED.
        let mut runs = Vec::new();
        for _ in 0..12 {
            pace.spun(false);
            let mut run = 0;
            while !pace.spins() {
                run += 1;
            }
            runs.push(run);
        }
        assert_eq!(runs, [3, 7, 15, 31, 63, 127, 255, 255, 255, 255, 255, 255]);
        // An answered spin: the next wait spins again, and another unanswered one only
        // halves the run once more.
        pace.spun(true);
        assert!(pace.spins());
        pace.spun(false);
        assert_eq!(pace.skip.load(Ordering::Relaxed), MOST_SKIPPED);
        // Answered spins in a row bring it back to spinning every wait, with no run left
        // after a single unanswered one.
        for _ in 0..9 {
            pace.spun(true);
        }
        assert_eq!(pace.backoff.load(Ordering::Relaxed), 0);
        pace.spun(false);
        assert!(would_spin(&pace));
    }

    #[test]
    fn waits_answered_only_while_sleeping_make_the_next_wait_sleep_at_once() {
        let (word, sleeping, pace) = (AtomicU32::new(0), AtomicU32::new(0), Pace::default());
        let signal = Signal {
            word: &word,
            sleeping: &sleeping,
            pace: &pace,
        };
        // The "other side" answers only once the waiter is about to sleep: from its check.
        let mut answer = 0;
        let mut answer_in_check = |signal: &Signal| {
            answer += 1;
            let expected = answer;
            let value = signal
                .wait_change(expected - 1, || {
                    word.store(expected, Ordering::SeqCst);
                    Ok::<_, ()>(Duration::from_secs(3600))
                })
                .unwrap();
            assert_eq!(value, expected);
        };
        answer_in_check(&signal);
        assert!(would_spin(&pace), "after one slow answer");
        answer_in_check(&signal);
        assert!(!would_spin(&pace), "after two slow answers");
        // That wait sleeps at once: had it spun, its unanswered spin would have made the
        // run longer.
        answer_in_check(&signal);
        assert!(would_spin(&pace));
        assert_eq!(pace.backoff.load(Ordering::Relaxed), 3);
        // An answer already there ends the wait and leaves the pace as it is.
        let before = pace.backoff.load(Ordering::Relaxed);
        assert_eq!(signal.wait_change(0, || Err("unused")), Ok(3));
        assert_eq!(pace.backoff.load(Ordering::Relaxed), before);
    }

    #[test]
    fn a_sleeping_waiter_is_woken_by_the_change() {
        for asleep_at_once in [false, true] {
            let (word, sleeping, pace) = (AtomicU32::new(0), AtomicU32::new(0), Pace::default());
            if asleep_at_once {
                pace.spun(false);
                pace.spun(false);
            }
            let signal = Signal {
                word: &word,
                sleeping: &sleeping,
                pace: &pace,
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
    }

    #[test]
    fn the_check_ends_a_wait_that_sees_no_change() {
        let (word, sleeping, pace) = (AtomicU32::new(3), AtomicU32::new(0), Pace::default());
        let signal = Signal {
            word: &word,
            sleeping: &sleeping,
            pace: &pace,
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
