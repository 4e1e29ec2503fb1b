//! `memory.slots`: the trial memory after every trial, cheaply, for a resume after a kill.
//!
//! Replacing `memory.json` by a rename after every trial costs about 0.1–2 ms on ext4 (it
//! makes the filesystem write the new file's blocks at once, and waits for its journal under
//! load), as much as the trial itself. Instead the memory goes into one of two fixed slots
//! of this file, overwritten in place with one `write` (trial k into slot k mod 2), which
//! costs microseconds. A slot holds the trial count and the learned feedforward, framed by
//! a magic number, the grid's shape and a checksum, so a slot whose write a kill cut short
//! (or that a crash of the operating system left half on the disk) is recognised and the
//! other slot, one trial older, is taken. The settings, the step and the format of the
//! memory are those of `memory.json`, which [`read_latest`] starts from: a slot only ever
//! moves a memory forward by trials of the same experiment.

use controller::TrialMemory;
use std::fs::{File, OpenOptions};
use std::io;
use std::os::unix::fs::FileExt;
use std::path::Path;

/// The first 8 bytes of a slot.
const MAGIC: u64 = u64::from_le_bytes(*b"ILCSLOT1");
/// Header words of a slot: magic, trials, joints, samples, checksum.
const HEADER: usize = 5;

/// `memory.slots`, open for writing.
#[derive(Debug)]
pub struct MemorySlots {
    file: File,
    buf: Vec<u8>,
}

/// The size in bytes of one slot for `joints` × `samples` values.
fn slot_len(joints: usize, samples: usize) -> usize {
    8 * (HEADER + joints * samples)
}

/// A checksum of the slot's words (FNV-1a over 64-bit words, enough to tell a torn write).
fn checksum(words: impl Iterator<Item = u64>) -> u64 {
    words.fold(0xcbf2_9ce4_8422_2325, |h, w| {
        (h ^ w).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

impl MemorySlots {
    /// Opens `path` for writing, emptying it: slots of another experiment must never be
    /// read back as this one's.
    pub fn create(path: &Path) -> io::Result<Self> {
        let file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(true)
            .open(path)?;
        Ok(Self {
            file,
            buf: Vec::new(),
        })
    }

    /// Opens the slots file at `path` as it is (creating it if missing): for a run resumed
    /// from its newest slot, whose other slot must survive until it is overwritten.
    pub fn open_existing(path: &Path) -> io::Result<Self> {
        let file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(path)?;
        Ok(Self {
            file,
            buf: Vec::new(),
        })
    }

    /// Writes `memory` into slot `memory.trials() mod 2` with one positioned write. Errors if
    /// a value is not finite (as [`TrialMemory::save`] does).
    pub fn write(&mut self, memory: &TrialMemory) -> io::Result<()> {
        let (joints, samples) = (memory.n_joints(), memory.samples());
        let values = (0..joints).flat_map(|j| memory.feedforward(j).iter().copied());
        if let Some(v) = values.clone().find(|v| !v.is_finite()) {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                format!("the memory of trial {} holds {v}", memory.trials()),
            ));
        }
        let shape = [memory.trials(), joints as u64, samples as u64];
        let sum = checksum(shape.into_iter().chain(values.clone().map(f64::to_bits)));
        self.buf.clear();
        for word in [MAGIC, shape[0], shape[1], shape[2], sum] {
            self.buf.extend_from_slice(&word.to_le_bytes());
        }
        for v in values {
            self.buf.extend_from_slice(&v.to_le_bytes());
        }
        let offset = (memory.trials() % 2) * slot_len(joints, samples) as u64;
        self.file.write_all_at(&self.buf, offset)
    }
}

/// The memory of the valid slot of `path` with the most trials, if it has at least
/// `base.trials()` and `base`'s grid: `base` (the same experiment's `memory.json`) with the
/// slot's feedforward and trial count. `None` when the file is missing or no slot fits.
pub fn read_latest(path: &Path, base: &TrialMemory) -> Option<TrialMemory> {
    let bytes = atomic_write::read_capped(path, atomic_write::MAX_INPUT_FILE_BYTES).ok()?;
    let (joints, samples) = (base.n_joints(), base.samples());
    let len = slot_len(joints, samples);
    let best = bytes
        .chunks_exact(len)
        .take(2)
        .filter_map(|slot| {
            let words: Vec<u64> = slot
                .chunks_exact(8)
                .map(|w| u64::from_le_bytes(w.try_into().expect("8 bytes")))
                .collect();
            let shape = [words[1], joints as u64, samples as u64];
            let valid = words[0] == MAGIC
                && words[2..4] == shape[1..]
                && words[4] == checksum(shape.into_iter().chain(words[HEADER..].iter().copied()));
            (valid && words[1] >= base.trials()).then_some(words)
        })
        .max_by_key(|words| words[1])?;
    let mut memory = base.clone();
    for (j, v) in memory.feedforward_mut().iter_mut().enumerate() {
        let row = &best[HEADER + j * samples..HEADER + (j + 1) * samples];
        for (x, &w) in v.iter_mut().zip(row) {
            *x = f64::from_bits(w);
        }
    }
    for _ in base.trials()..best[1] {
        memory.complete_trial();
    }
    Some(memory)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ilc_dir::tests::memory;

    #[test]
    fn the_newest_whole_slot_moves_the_base_forward() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("memory.slots");
        assert_eq!(read_latest(&path, &memory(0)), None, "no file");
        let mut slots = MemorySlots::create(&path).unwrap();
        for t in 1..=5 {
            slots.write(&memory(t)).unwrap();
        }
        assert_eq!(read_latest(&path, &memory(2)), Some(memory(5)));
        assert_eq!(read_latest(&path, &memory(5)), Some(memory(5)));
        assert_eq!(read_latest(&path, &memory(6)), None, "older than the base");
        // Slot 1 (trial 5) torn: trial 4 in slot 0 is taken.
        let len = slot_len(2, 3);
        let mut bytes = std::fs::read(&path).unwrap();
        bytes[len + 8 * HEADER + 3] ^= 0x40;
        std::fs::write(&path, &bytes).unwrap();
        assert_eq!(read_latest(&path, &memory(2)), Some(memory(4)));
        // Zeros (a crash of the OS) and a short file hold nothing.
        std::fs::write(&path, vec![0; 2 * len]).unwrap();
        assert_eq!(read_latest(&path, &memory(0)), None);
        std::fs::write(&path, &bytes[..len - 1]).unwrap();
        assert_eq!(read_latest(&path, &memory(0)), None);
        // Another grid does not fit, and a new writer empties the file.
        let mut slots = MemorySlots::create(&path).unwrap();
        slots.write(&memory(7)).unwrap();
        let other = TrialMemory::new(memory(0).settings().clone(), 2, 4, 0.5).unwrap();
        assert_eq!(read_latest(&path, &other), None);
        assert_eq!(std::fs::read(&path).unwrap().len(), 2 * len);
        drop(slots);
        let _ = MemorySlots::create(&path).unwrap();
        assert_eq!(read_latest(&path, &memory(0)), None);
    }

    #[test]
    fn a_value_that_is_not_finite_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let mut slots = MemorySlots::create(&dir.path().join("memory.slots")).unwrap();
        let mut bad = memory(1);
        bad.feedforward_mut()[0][0] = f64::NAN;
        let err = slots.write(&bad).unwrap_err().to_string();
        assert!(err.contains("trial 1 holds NaN"), "{err}");
    }
}
