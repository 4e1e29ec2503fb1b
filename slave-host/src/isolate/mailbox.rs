//! [`Mailbox`]: how requests and answers cross between the master and its worker, in the
//! shared [`Mapping`] after the progress words: an area the master writes a batch of
//! requests into (the calls queued since the last answer, in the encoding of `protocol`) and
//! an area the worker writes its answer to the batch into, each announced by a batch number
//! in a word of its own ([`Signal`]: spinning while recent spins were answered, then a
//! futex). A communication step is one batch and one answer, without a system call when both
//! sides are running.
//!
//! Batch 1 is the set-up, empty, posted before the worker starts, which the worker answers
//! with its greeting; the master then posts batches 2, 3, … and waits for the answer
//! carrying the same number. Closing sets a
//! flag and posts one more batch number, which tells the worker to end.
//!
//! The worker's process runs the FMU, whose code may have overwritten anything in it, so
//! the master checks what it reads: the batch number, the length against the limit the
//! caller gives (at most [`AREA`]), and, in `proxy`, the answer's every field; it copies the
//! answer out before reading it, so that a worker writing meanwhile cannot change it.

use super::futex::{Pace, Signal};
use super::progress;
use super::shared::Mapping;
use std::io;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// Bytes of the requests area and of the answers area each: pages are only allocated when
/// touched, so this costs what a batch uses.
pub(super) const AREA: usize = 16 << 20;

/// The most inputs or outputs a slave can have: a request or answer of that many values
/// (and its tag byte) fills an area.
pub(super) const MOST_VALUES: usize = (AREA - 1) / 8;

/// The master's words, in one cache line with the first 40 bytes of its batch (a step's
/// batch of two inputs, a step and a read fits, so it crosses as one line): the batch
/// number, its length, the number of its first call (u64), the closing flag and the
/// master's sleeping flag; then the requests area.
const REQUEST_BATCH: usize = 64;
const REQUEST_LEN: usize = 68;
const FIRST_CALL: usize = 72;
const CLOSED: usize = 80;
const MASTER_SLEEPING: usize = 84;
const REQUESTS: usize = 88;
/// The worker's words, likewise at the start of a cache line with the first 48 bytes of its
/// answer: the number of the batch answered, the answer's length, the worker's sleeping
/// flag; then the answers area.
pub(super) const ANSWER_BATCH: usize = (REQUESTS + AREA).next_multiple_of(64);
pub(super) const ANSWER_LEN: usize = ANSWER_BATCH + 4;
const WORKER_SLEEPING: usize = ANSWER_BATCH + 8;
const ANSWERS: usize = ANSWER_BATCH + 16;
/// The length of the whole mapping.
pub(super) const LEN: usize = ANSWERS + AREA;

/// How long the worker sleeps at most before it looks again (it is woken when a batch
/// comes; this only bounds the cost of a lost wake-up).
const WORKER_SLICE: Duration = Duration::from_millis(100);

/// The batch number of the set-up (empty; answered with the greeting).
pub(super) const SET_UP_BATCH: u32 = 1;

/// Why the master's wait for an answer ended without one.
#[derive(Debug)]
pub(super) enum WaitFailure {
    /// The worker ended.
    Ended,
    /// The call in progress exceeded the timeout.
    TimedOut,
    /// The worker wrote what is not an answer to the batch: what was wrong.
    Malformed(String),
}

/// One side's view of the mailbox in a shared mapping.
pub(super) struct Mailbox {
    map: Arc<Mapping>,
    /// How this side's recent waits ended (each side waits on one word only: the master for
    /// answers, the worker for requests).
    pace: Pace,
}

impl Mailbox {
    /// The mailbox of `map` (of [`LEN`] bytes).
    pub(super) fn new(map: Arc<Mapping>) -> Self {
        const { assert!(progress::BYTES <= REQUEST_BATCH) };
        Self {
            map,
            pace: Pace::default(),
        }
    }

    fn requests(&self) -> Signal<'_> {
        Signal {
            word: self.map.u32_at(REQUEST_BATCH),
            sleeping: self.map.u32_at(WORKER_SLEEPING),
            pace: &self.pace,
        }
    }

    fn answers(&self) -> Signal<'_> {
        Signal {
            word: self.map.u32_at(ANSWER_BATCH),
            sleeping: self.map.u32_at(MASTER_SLEEPING),
            pace: &self.pace,
        }
    }

    /// The master posts batch `batch` (`bytes`, at most [`AREA`]), whose first call has the
    /// number `first`.
    pub(super) fn post_requests(&self, batch: u32, first: u64, bytes: &[u8]) {
        assert!(bytes.len() <= AREA, "a batch of {} bytes", bytes.len());
        write_area(self.map.u64s_at(REQUESTS, AREA / 8), bytes);
        self.map
            .u32_at(REQUEST_LEN)
            .store(bytes.len() as u32, Ordering::Relaxed);
        self.map.u64s_at(FIRST_CALL, 1)[0].store(first, Ordering::Relaxed);
        self.requests().set(batch);
    }

    /// The master tells the worker to end.
    pub(super) fn close(&self) {
        self.map.u32_at(CLOSED).store(1, Ordering::Relaxed);
        let next = self
            .map
            .u32_at(REQUEST_BATCH)
            .load(Ordering::Relaxed)
            .wrapping_add(1);
        self.requests().set(next);
    }

    /// The master waits for the answer to `batch` and copies it into `out`; `check` is
    /// called between sleeps (see [`Signal::wait_change`]). An answer longer than `limit`
    /// (at most [`AREA`]) or to another batch is [`WaitFailure::Malformed`].
    pub(super) fn wait_answer(
        &self,
        batch: u32,
        limit: usize,
        check: impl FnMut() -> Result<Duration, WaitFailure>,
        out: &mut Vec<u8>,
    ) -> Result<(), WaitFailure> {
        let answered = self.answers().wait_change(batch.wrapping_sub(1), check)?;
        if answered != batch {
            return Err(WaitFailure::Malformed(format!(
                "an answer to batch {answered} when batch {batch} was sent"
            )));
        }
        let len = self.map.u32_at(ANSWER_LEN).load(Ordering::Relaxed) as usize;
        if len > limit.min(AREA) {
            return Err(WaitFailure::Malformed(format!(
                "an answer of {len} bytes, more than the limit of {}",
                limit.min(AREA)
            )));
        }
        read_area(self.map.u64s_at(ANSWERS, AREA / 8), len, out);
        Ok(())
    }

    /// The worker waits for the batch after `last` and copies it into `out`; returns its
    /// number and its first call's number, or `None` when the master closed the mailbox.
    pub(super) fn wait_requests(
        &self,
        last: u32,
        out: &mut Vec<u8>,
    ) -> io::Result<Option<(u32, u64)>> {
        let batch = self
            .requests()
            .wait_change(last, || Ok::<_, io::Error>(WORKER_SLICE))?;
        if self.map.u32_at(CLOSED).load(Ordering::Relaxed) != 0 {
            return Ok(None);
        }
        let len = self.map.u32_at(REQUEST_LEN).load(Ordering::Relaxed) as usize;
        if len > AREA {
            return Err(io::Error::other(format!(
                "a batch of requests of {len} bytes, more than the area of {AREA}"
            )));
        }
        read_area(self.map.u64s_at(REQUESTS, AREA / 8), len, out);
        let first = self.map.u64s_at(FIRST_CALL, 1)[0].load(Ordering::Relaxed);
        Ok(Some((batch, first)))
    }

    /// The worker posts its answer (`bytes`) to `batch`; an answer longer than [`AREA`] is
    /// refused.
    pub(super) fn post_answer(&self, batch: u32, bytes: &[u8]) -> io::Result<()> {
        if bytes.len() > AREA {
            return Err(io::Error::other(format!(
                "an answer of {} bytes, more than the area of {AREA}",
                bytes.len()
            )));
        }
        write_area(self.map.u64s_at(ANSWERS, AREA / 8), bytes);
        self.map
            .u32_at(ANSWER_LEN)
            .store(bytes.len() as u32, Ordering::Relaxed);
        self.answers().set(batch);
        Ok(())
    }
}

/// Writes `bytes` into `words`, 8 to a word (little-endian; the last one padded).
fn write_area(words: &[AtomicU64], bytes: &[u8]) {
    for (word, chunk) in words.iter().zip(bytes.chunks(8)) {
        let mut value = [0u8; 8];
        value[..chunk.len()].copy_from_slice(chunk);
        word.store(u64::from_le_bytes(value), Ordering::Relaxed);
    }
}

/// Replaces `out` by the first `len` bytes of `words` (`len` at most 8 per word).
fn read_area(words: &[AtomicU64], len: usize, out: &mut Vec<u8>) {
    out.clear();
    for word in &words[..len.div_ceil(8)] {
        out.extend_from_slice(&word.load(Ordering::Relaxed).to_le_bytes());
    }
    out.truncate(len);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn slice() -> Result<Duration, WaitFailure> {
        Ok(Duration::from_millis(5))
    }

    #[test]
    fn batches_and_answers_cross_between_two_views_of_one_mapping() {
        let map = Arc::new(Mapping::create(LEN).unwrap());
        let (master, worker) = (Mailbox::new(map.clone()), Mailbox::new(map));
        master.post_requests(SET_UP_BATCH, 0, &[]);
        std::thread::scope(|scope| {
            scope.spawn(|| {
                let mut requests = Vec::new();
                let mut last = SET_UP_BATCH;
                worker.post_answer(last, b"greeting").unwrap();
                while let Some((batch, first)) = worker.wait_requests(last, &mut requests).unwrap()
                {
                    // Echoes the batch reversed, with its first call's number.
                    let mut answer = first.to_le_bytes().to_vec();
                    answer.extend(requests.iter().rev());
                    worker.post_answer(batch, &answer).unwrap();
                    last = batch;
                }
            });
            let mut answer = Vec::new();
            master
                .wait_answer(SET_UP_BATCH, 100, slice, &mut answer)
                .unwrap();
            assert_eq!(answer, b"greeting");
            for (batch, len) in (2..200u32).zip((0..).step_by(13)) {
                let bytes: Vec<u8> = (0..len).map(|i| (i * 7 + batch) as u8).collect();
                master.post_requests(batch, u64::from(batch) * 3, &bytes);
                master.wait_answer(batch, AREA, slice, &mut answer).unwrap();
                assert_eq!(answer[..8], (u64::from(batch) * 3).to_le_bytes());
                assert!(answer[8..].iter().eq(bytes.iter().rev()), "batch {batch}");
            }
            master.close();
        });
    }

    #[test]
    fn an_answer_to_another_batch_or_over_the_limit_is_malformed() {
        let map = Arc::new(Mapping::create(LEN).unwrap());
        let (master, worker) = (Mailbox::new(map.clone()), Mailbox::new(map.clone()));
        let mut answer = Vec::new();
        worker.post_answer(3, b"x").unwrap();
        let err = master.wait_answer(2, 10, slice, &mut answer);
        assert!(
            matches!(&err, Err(WaitFailure::Malformed(w)) if w == "an answer to batch 3 when batch 2 was sent"),
            "{err:?}"
        );
        worker.post_answer(4, &[0; 11]).unwrap();
        let err = master.wait_answer(4, 10, slice, &mut answer);
        assert!(
            matches!(&err, Err(WaitFailure::Malformed(w)) if w == "an answer of 11 bytes, more than the limit of 10"),
            "{err:?}"
        );
        // A length word beyond the area, as a corrupted worker could write it.
        map.u32_at(ANSWER_LEN).store(u32::MAX, Ordering::Relaxed);
        map.u32_at(ANSWER_BATCH).store(5, Ordering::SeqCst);
        let err = master.wait_answer(5, usize::MAX, slice, &mut answer);
        assert!(
            matches!(&err, Err(WaitFailure::Malformed(w)) if w.starts_with("an answer of 4294967295 bytes")),
            "{err:?}"
        );
        assert!(answer.is_empty());
        assert!(worker.post_answer(6, &vec![0; AREA + 1]).is_err());
    }

    #[test]
    fn a_wait_for_an_answer_that_never_comes_ends_by_its_check() {
        let map = Arc::new(Mapping::create(LEN).unwrap());
        let master = Mailbox::new(map);
        let mut looks = 0;
        let err = master.wait_answer(
            SET_UP_BATCH,
            10,
            || {
                looks += 1;
                if looks < 3 {
                    Ok(Duration::from_millis(1))
                } else {
                    Err(WaitFailure::Ended)
                }
            },
            &mut Vec::new(),
        );
        assert!(matches!(err, Err(WaitFailure::Ended)), "{err:?}");
        assert_eq!(looks, 3);
    }
}
