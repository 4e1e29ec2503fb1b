//! [`Mapping`]: the memory the master and its worker share, a `memfd` the master creates and
//! passes to the worker at descriptor [`FD`], mapped read-write by both. It holds the
//! worker's progress (`progress`) and the mailbox of requests and answers (`mailbox`); both
//! access it only through atomics, so what the other process writes is never a data race,
//! and every length or index read from it is checked by the reader.

use std::io;
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd};
use std::ptr::NonNull;
use std::sync::atomic::{AtomicU32, AtomicU64};

/// The worker's descriptor of the mapping.
pub(super) const FD: i32 = 3;
/// The environment variable that tells the worker the mapping is at [`FD`].
pub(super) const ENV: &str = "COSIM_ISOLATE_SHARED_FD";

/// A shared `memfd` mapping of a fixed length, unmapped when dropped.
pub(super) struct Mapping {
    ptr: NonNull<u8>,
    len: usize,
    fd: OwnedFd,
}

// SAFETY: the mapping lives as long as the value, and it is only accessed through atomics.
unsafe impl Send for Mapping {}
// SAFETY: as for Send: shared access is atomic.
unsafe impl Sync for Mapping {}

impl Mapping {
    /// The master's: a new mapping of `len` bytes, zeroed (pages are only allocated when
    /// touched, so a large `len` costs what is used).
    pub(super) fn create(len: usize) -> io::Result<Self> {
        // SAFETY: memfd_create with a static name; the descriptor is then owned.
        let fd = unsafe { libc::memfd_create(c"cosim-isolate".as_ptr(), libc::MFD_CLOEXEC) };
        if fd < 0 {
            return Err(io::Error::last_os_error());
        }
        // SAFETY: a fresh descriptor nobody else owns.
        let fd = unsafe { OwnedFd::from_raw_fd(fd) };
        let size = libc::off_t::try_from(len).map_err(|_| io::ErrorKind::InvalidInput)?;
        // SAFETY: resizes the memfd this value owns.
        if unsafe { libc::ftruncate(fd.as_raw_fd(), size) } != 0 {
            return Err(io::Error::last_os_error());
        }
        Self::map(fd, len)
    }

    /// The worker's: the mapping its master passed at [`FD`] (of exactly `len` bytes, which is
    /// checked, so that no access lies beyond the file), or `None` when [`ENV`] is not set.
    pub(super) fn inherited(len: usize) -> io::Result<Option<Self>> {
        if std::env::var_os(ENV).is_none() {
            return Ok(None);
        }
        // SAFETY: the master put the mapping's descriptor at FD for this process alone.
        let fd = unsafe { OwnedFd::from_raw_fd(FD) };
        // SAFETY: fstat into a zeroed stat of a descriptor this process owns.
        let mut stat: libc::stat = unsafe { std::mem::zeroed() };
        // SAFETY: as above.
        if unsafe { libc::fstat(fd.as_raw_fd(), &mut stat) } != 0 {
            return Err(io::Error::last_os_error());
        }
        if usize::try_from(stat.st_size).ok() != Some(len) {
            return Err(io::Error::other(format!(
                "the shared memory at descriptor {FD} has {} bytes, not {len}",
                stat.st_size
            )));
        }
        Self::map(fd, len).map(Some)
    }

    fn map(fd: OwnedFd, len: usize) -> io::Result<Self> {
        // SAFETY: maps `len` bytes of the memfd (which has them), shared, for as long as this
        // value lives.
        let ptr = unsafe {
            libc::mmap(
                std::ptr::null_mut(),
                len,
                libc::PROT_READ | libc::PROT_WRITE,
                libc::MAP_SHARED,
                fd.as_raw_fd(),
                0,
            )
        };
        if ptr == libc::MAP_FAILED {
            return Err(io::Error::last_os_error());
        }
        let ptr = NonNull::new(ptr.cast::<u8>()).ok_or_else(io::Error::last_os_error)?;
        Ok(Self { ptr, len, fd })
    }

    /// The descriptor, to pass to the worker.
    pub(super) fn raw_fd(&self) -> i32 {
        self.fd.as_raw_fd()
    }

    /// The 32-bit word at byte `offset` (a multiple of 4, within the mapping).
    pub(super) fn u32_at(&self, offset: usize) -> &AtomicU32 {
        assert!(
            offset.is_multiple_of(4) && offset + 4 <= self.len,
            "word at {offset}"
        );
        // SAFETY: in bounds and aligned (the mapping is page-aligned), alive while `self` is,
        // and only ever accessed atomically.
        unsafe { &*self.ptr.as_ptr().add(offset).cast::<AtomicU32>() }
    }

    /// The `count` 64-bit words from byte `offset` (a multiple of 8, within the mapping).
    pub(super) fn u64s_at(&self, offset: usize, count: usize) -> &[AtomicU64] {
        let end = count.checked_mul(8).and_then(|n| n.checked_add(offset));
        assert!(
            offset.is_multiple_of(8) && end.is_some_and(|end| end <= self.len),
            "{count} words at {offset}"
        );
        // SAFETY: in bounds and aligned (checked above; the mapping is page-aligned), alive
        // while `self` is, and only ever accessed atomically.
        unsafe {
            std::slice::from_raw_parts(self.ptr.as_ptr().add(offset).cast::<AtomicU64>(), count)
        }
    }
}

impl Drop for Mapping {
    fn drop(&mut self) {
        // SAFETY: unmaps what `map` mapped; no reference into it outlives `self`.
        unsafe {
            libc::munmap(self.ptr.as_ptr().cast(), self.len);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::Ordering;

    #[test]
    fn a_new_mapping_is_zeroed_and_its_words_are_bounded() {
        let map = Mapping::create(4096).unwrap();
        assert_eq!(map.u32_at(4092).load(Ordering::Relaxed), 0);
        map.u64s_at(8, 511)[510].store(7, Ordering::Relaxed);
        assert_eq!(map.u64s_at(4088, 1)[0].load(Ordering::Relaxed), 7);
        let beyond = std::panic::catch_unwind(|| map.u32_at(4096).load(Ordering::Relaxed));
        assert!(beyond.is_err());
        let overflow = std::panic::catch_unwind(|| map.u64s_at(8, usize::MAX / 4).len());
        assert!(overflow.is_err());
    }
}
