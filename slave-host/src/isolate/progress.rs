//! [`Progress`]: what the worker is doing, in the first bytes of the shared [`Mapping`]: the
//! number of the last call it began plus one, and when (CLOCK_MONOTONIC) it began it. The
//! worker answers only the calls that return something and the calls that fail, so this is
//! how the master knows which call a crash or a hang is in, and times each call on its own.

use super::shared::Mapping;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The bytes of the mapping the progress takes, from its start.
pub(super) const BYTES: usize = 16;

/// The shared words: `[1 + the number of the last call begun, CLOCK_MONOTONIC ns when it
/// began]`.
pub(super) struct Progress {
    map: Arc<Mapping>,
}

impl Progress {
    /// The progress in `map`.
    pub(super) fn new(map: Arc<Mapping>) -> Self {
        Self { map }
    }

    fn words(&self) -> &[AtomicU64] {
        self.map.u64s_at(0, BYTES / 8)
    }

    /// The worker begins call `seq` (the set-up is call 0).
    pub(super) fn begin(&self, seq: u64) {
        let words = self.words();
        words[1].store(monotonic_ns(), Ordering::Relaxed);
        words[0].store(seq + 1, Ordering::Release);
    }

    /// 1 + the number of the last call the worker began (0: none yet). A worker whose memory
    /// was corrupted may have written anything here: it only picks the call errors name.
    pub(super) fn begun(&self) -> u64 {
        self.words()[0].load(Ordering::Acquire)
    }

    /// When the worker began its last call (now, if it has begun none).
    pub(super) fn last_began(&self) -> Instant {
        let began = self.words()[1].load(Ordering::Relaxed);
        let ago = monotonic_ns().saturating_sub(began);
        let now = Instant::now();
        match began {
            0 => now,
            _ => now.checked_sub(Duration::from_nanos(ago)).unwrap_or(now),
        }
    }
}

/// CLOCK_MONOTONIC in nanoseconds, the same clock in every process.
fn monotonic_ns() -> u64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid timespec.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut t) };
    t.tv_sec as u64 * 1_000_000_000 + t.tv_nsec as u64
}
