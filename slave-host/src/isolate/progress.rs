//! [`Progress`]: what the worker is doing, shared with the master through a `memfd` mapping
//! (descriptor [`FD`] of the worker): how many calls it has begun, and when (CLOCK_MONOTONIC)
//! it began the last one. The worker answers only the calls that return something and the
//! calls that fail, so this is how the master knows which call a crash or a hang is in, and
//! times each call on its own.

use std::io;
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// The worker's descriptor of the mapping.
pub(super) const FD: i32 = 3;
/// The environment variable that tells the worker the mapping is at [`FD`].
pub(super) const ENV: &str = "COSIM_ISOLATE_PROGRESS_FD";

/// The shared words: `[calls begun, CLOCK_MONOTONIC ns when the last began]`.
pub(super) struct Progress {
    words: *const [AtomicU64; 2],
    fd: OwnedFd,
}

// SAFETY: the mapping lives as long as the value and is only accessed atomically.
unsafe impl Send for Progress {}
unsafe impl Sync for Progress {}

impl Progress {
    /// The master's: a new mapping.
    pub(super) fn create() -> io::Result<Self> {
        // SAFETY: memfd_create with a static name; the descriptor is then owned.
        let fd =
            unsafe { libc::memfd_create(c"cosim-isolate-progress".as_ptr(), libc::MFD_CLOEXEC) };
        if fd < 0 {
            return Err(io::Error::last_os_error());
        }
        // SAFETY: a fresh descriptor nobody else owns.
        let fd = unsafe { OwnedFd::from_raw_fd(fd) };
        // SAFETY: resizes the memfd this value owns.
        if unsafe { libc::ftruncate(fd.as_raw_fd(), 16) } != 0 {
            return Err(io::Error::last_os_error());
        }
        Self::map(fd)
    }

    /// The worker's: the mapping its master passed at [`FD`], if it did.
    pub(super) fn inherited() -> io::Result<Option<Self>> {
        if std::env::var_os(ENV).is_none() {
            return Ok(None);
        }
        // SAFETY: the master put the mapping's descriptor at FD for this process alone.
        let fd = unsafe { OwnedFd::from_raw_fd(FD) };
        Self::map(fd).map(Some)
    }

    fn map(fd: OwnedFd) -> io::Result<Self> {
        // SAFETY: maps 16 bytes of the memfd, shared, for as long as this value lives.
        let ptr = unsafe {
            libc::mmap(
                std::ptr::null_mut(),
                16,
                libc::PROT_READ | libc::PROT_WRITE,
                libc::MAP_SHARED,
                fd.as_raw_fd(),
                0,
            )
        };
        if ptr == libc::MAP_FAILED {
            return Err(io::Error::last_os_error());
        }
        Ok(Self {
            words: ptr as *const [AtomicU64; 2],
            fd,
        })
    }

    fn words(&self) -> &[AtomicU64; 2] {
        // SAFETY: mapped, aligned (page) and alive while `self` is.
        unsafe { &*self.words }
    }

    /// The descriptor, to pass to the worker.
    pub(super) fn raw_fd(&self) -> i32 {
        self.fd.as_raw_fd()
    }

    /// The worker begins a call.
    pub(super) fn begin(&self) {
        let words = self.words();
        words[1].store(monotonic_ns(), Ordering::Relaxed);
        words[0].fetch_add(1, Ordering::Release);
    }

    /// How many calls the worker has begun.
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

impl Drop for Progress {
    fn drop(&mut self) {
        // SAFETY: unmaps what `map` mapped.
        unsafe {
            libc::munmap(self.words as *mut libc::c_void, 16);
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
