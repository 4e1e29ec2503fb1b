//! Waiting for a word of shared memory to change, as the two sides of the mailbox do: spin
//! briefly ([`SPIN`], `std::hint::spin_loop`: the other side usually answers within a
//! microsecond or two), then sleep on a futex in slices, calling the waiter's check between
//! slices (the master looks whether its worker ended and whether the call timed out). The side
//! that changes the word wakes the futex only when the waiter said it sleeps, so a step whose
//! answer comes quickly makes no system call.
//!
//! The spin pays only while the other side runs on a core of its own. On a machine with more
//! runnable tasks than cores it often does not (it waits for a core, or sleeps itself), and a
//! waiter that spins or yields then holds a core and loses its share of the processor to no
//! purpose. So each waiting side remembers how its recent spins ended ([`Pace`], in its own
//! memory, not in the mapping): after spins that were not answered while the machine was
//! short of cores (`/proc/loadavg`, read only then) it sleeps at once for a number of waits
//! that doubles with each further unanswered spin, spinning only [`PROBE`] between them, and
//! an answered spin halves that number. Spins that go unanswered while a core is free (a
//! long call, or a virtual processor the host took away, when sleeping would cost a wake-up
//! of an idle processor) change nothing. The figures are in docs/performance.md ("Waiting
//! that adapts to the load").

use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// How long a wait spins before it sleeps, while its spins are answered.
pub(super) const SPIN: Duration = Duration::from_micros(200);
/// How long a wait spins after a run of waits that slept at once (a probe).
pub(super) const PROBE: Duration = Duration::from_micros(50);
/// The most waits in a row that sleep at once, without spinning first.
const MOST_SKIPPED: u32 = 255;

/// What one waiting side remembers of its recent spins: whether the next wait spins first or
/// sleeps at once. Each side has its own, in its own memory, not shared with the other
/// process; it is only a hint, so its words are accessed relaxed.
#[derive(Debug)]
pub(super) struct Pace {
    /// 0 while spins are answered; after unanswered spins, 2^k - 1, k growing by one with
    /// each unanswered spin and falling by one with each answered one.
    backoff: AtomicU32,
    /// How many of the coming waits still sleep at once.
    skip: AtomicU32,
    /// Whether the machine has more runnable tasks than cores now ([`cores_short`]).
    cores_short: fn() -> bool,
}

impl Default for Pace {
    fn default() -> Self {
        Self {
            backoff: AtomicU32::new(0),
            skip: AtomicU32::new(0),
            cores_short,
        }
    }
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

    /// How long this wait spins: [`SPIN`], or [`PROBE`] after waits that slept at once.
    fn spin(&self) -> Duration {
        if self.backoff.load(Ordering::Relaxed) == 0 {
            SPIN
        } else {
            PROBE
        }
    }

    /// Records a wait whose spin was answered: halves the run of waits that sleep at once.
    fn answered(&self) {
        let backoff = self.backoff.load(Ordering::Relaxed) / 2;
        self.backoff.store(backoff, Ordering::Relaxed);
        self.skip.store(0, Ordering::Relaxed);
    }

    /// Records a wait whose spin was not answered, while the machine had `cores_short` (more
    /// runnable tasks than cores) or not. Without a core short it was a long call or a
    /// processor the host took away, which sleeping would not have helped: nothing changes.
    /// With one, a single such spin changes nothing yet either (the other side may have had
    /// a long call to make); each further one doubles the run of waits that sleep at once, up
    /// to [`MOST_SKIPPED`].
    fn unanswered(&self, cores_short: bool) {
        if !cores_short {
            return;
        }
        let backoff = self.backoff.load(Ordering::Relaxed);
        let backoff = (2 * backoff + 1).min(2 * MOST_SKIPPED + 1);
        self.backoff.store(backoff, Ordering::Relaxed);
        self.skip.store(backoff / 2, Ordering::Relaxed);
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
    /// ends (unless the word changed meanwhile: a change before the end is returned).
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
            let (start, spin) = (Instant::now(), self.pace.spin());
            let mut looks = 0u32;
            loop {
                std::hint::spin_loop();
                let value = self.word.load(Ordering::Acquire);
                if value != old {
                    self.pace.answered();
                    return Ok(value);
                }
                looks += 1;
                // The clock is read every 64 looks.
                if looks.is_multiple_of(64) && start.elapsed() >= spin {
                    break;
                }
            }
            self.pace.unanswered((self.pace.cores_short)());
        }
        loop {
            let slice = match check() {
                Ok(slice) => slice,
                // The other side may have answered since the last look and then ended (a
                // worker that refuses its set-up and exits): its answer wins.
                Err(e) => {
                    let value = self.word.load(Ordering::Acquire);
                    return if value != old { Ok(value) } else { Err(e) };
                }
            };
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

/// Whether the machine has more runnable tasks than cores now (the fourth field of
/// `/proc/loadavg`, `RUNNING/TOTAL`, counts this task too); when that cannot be read, yes.
fn cores_short() -> bool {
    static CORES: OnceLock<usize> = OnceLock::new();
    let cores = *CORES.get_or_init(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    std::fs::read_to_string("/proc/loadavg").map_or(true, |text| more_running_than(&text, cores))
}

/// Whether `loadavg` (the text of `/proc/loadavg`) counts more running tasks than `cores`;
/// text not in that form counts as yes.
fn more_running_than(loadavg: &str, cores: usize) -> bool {
    let running = loadavg
        .split_whitespace()
        .nth(3)
        .and_then(|field| field.split_once('/'))
        .and_then(|(running, _)| running.parse::<usize>().ok());
    running.is_none_or(|running| running > cores)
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

    /// A pace that sees the machine short of cores whenever it asks.
    fn short_of_cores() -> Pace {
        Pace {
            cores_short: || true,
            ..Pace::default()
        }
    }

    #[test]
    fn the_running_tasks_are_read_from_the_fourth_field_of_loadavg() {
        assert!(more_running_than("0.77 3.59 5.25 3/234 12345\n", 2));
        assert!(!more_running_than("0.77 3.59 5.25 2/234 12345\n", 2));
        assert!(!more_running_than("9.00 9.00 9.00 1/234 12345\n", 2));
        // What cannot be read counts as short of cores: the waits then adapt as if loaded.
        assert!(more_running_than("0.77 3.59 5.25", 2));
        assert!(more_running_than("0.77 3.59 5.25 x/234 1", 2));
    }

    #[test]
    fn unanswered_spins_change_nothing_while_the_machine_has_a_core_free() {
        let pace = Pace::default();
        for _ in 0..10 {
            pace.unanswered(false);
            assert!(pace.spins());
        }
        assert_eq!(pace.backoff.load(Ordering::Relaxed), 0);
        assert_eq!(pace.spin(), SPIN);
    }

    #[test]
    fn unanswered_spins_make_waits_sleep_at_once_in_runs_that_double() {
        let pace = Pace::default();
        assert!(would_spin(&pace));
        assert_eq!(pace.spin(), SPIN);
        // One slow answer (a long call) changes nothing.
        pace.unanswered(true);
        assert!(pace.spins());
        // The second in a row: the next wait sleeps at once, then the one after spins, as a
        // probe, shorter.
        pace.unanswered(true);
        assert!(!pace.spins());
        assert!(pace.spins());
        assert_eq!(pace.spin(), PROBE);
        // Each further unanswered spin doubles the run (3, 7, …), up to MOST_SKIPPED.
        let mut runs = Vec::new();
        for _ in 0..12 {
            pace.unanswered(true);
            let mut run = 0;
            while !pace.spins() {
                run += 1;
            }
            runs.push(run);
        }
        assert_eq!(runs, [3, 7, 15, 31, 63, 127, 255, 255, 255, 255, 255, 255]);
        // An answered spin: the next wait spins again, and another unanswered one only
        // halves the run once more.
        pace.answered();
        assert!(pace.spins());
        pace.unanswered(true);
        assert_eq!(pace.skip.load(Ordering::Relaxed), MOST_SKIPPED);
        // Answered spins in a row bring it back to spinning every wait, with no run left
        // after a single unanswered one.
        for _ in 0..9 {
            pace.answered();
        }
        assert_eq!(pace.backoff.load(Ordering::Relaxed), 0);
        assert_eq!(pace.spin(), SPIN);
        pace.unanswered(true);
        assert!(would_spin(&pace));
    }

    #[test]
    fn waits_answered_only_while_sleeping_make_the_next_wait_sleep_at_once() {
        let (word, sleeping, pace) = (AtomicU32::new(0), AtomicU32::new(0), short_of_cores());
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
                pace.unanswered(true);
                pace.unanswered(true);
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

    #[test]
    fn an_answer_posted_just_before_the_end_wins_over_the_end() {
        // The worker answers (its refusal of the set-up) and exits between the waiter's
        // last look and its check, which then finds the worker ended.
        let (word, sleeping, pace) = (AtomicU32::new(3), AtomicU32::new(0), Pace::default());
        let signal = Signal {
            word: &word,
            sleeping: &sleeping,
            pace: &pace,
        };
        let result = signal.wait_change(3, || {
            word.store(4, Ordering::SeqCst);
            Err("the worker ended")
        });
        assert_eq!(result, Ok(4));
    }
}
