//! The messages between the master ([`super::IsolatedSlave`]) and the worker
//! ([`super::WorkerChannel`]), all little-endian, carried in batches through the shared
//! `mailbox`.
//!
//! A request is one byte and its arguments: [`SET_INPUTS`] and the n inputs as f64,
//! [`DO_STEP`] and t, h as f64, [`GET_OUTPUTS`], [`RESTART`], [`END`]; the requests are
//! numbered from 1 in the order sent, and a batch is the requests queued since the last
//! answer, ending with the one the master waits for. The worker runs a batch's calls until
//! one fails and answers the batch once: with a failure, [`FAILED`], the request's number as
//! u64, a u32 length and the message in UTF-8; else, when the batch's last request is
//! [`GET_OUTPUTS`] or [`END`], with [`OK`] (for [`GET_OUTPUTS`] followed by the m outputs as
//! f64); else with nothing. The worker's first answer, before any request, is its greeting
//! (request 0): [`OK`], a u32 length and the [`Greeting`] as JSON, or a failure when the
//! instance could not be set up.

use serde::{Deserialize, Serialize};
use std::io::{self, Write};

/// Set the inputs: n f64 follow.
pub(super) const SET_INPUTS: u8 = b'S';
/// Advance: t and h (f64) follow.
pub(super) const DO_STEP: u8 = b'D';
/// Read the outputs: answered with m f64.
pub(super) const GET_OUTPUTS: u8 = b'G';
/// Back to the state right after initialization ([`crate::Slave::restart`]).
pub(super) const RESTART: u8 = b'R';
/// End the simulation ([`crate::EndingSlave::end`]: fmi2Terminate).
pub(super) const END: u8 = b'T';
/// Answer: done.
pub(super) const OK: u8 = b'K';
/// Answer: failed; the request's number (u64), a u32 length and the message follow.
pub(super) const FAILED: u8 = b'E';

/// The longest message (an error, or the greeting) the master accepts: a worker whose
/// memory the FMU corrupted cannot make it allocate without bound.
pub(super) const MAX_MESSAGE: usize = 1 << 20;

/// What the worker tells the master once its instance is initialized: the slave's shape and
/// what the hosting command needs to know of it (`command`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Greeting<T> {
    /// [`crate::Slave::n_inputs`] of the worker's slave.
    pub n_inputs: usize,
    /// [`crate::Slave::n_outputs`] of the worker's slave.
    pub n_outputs: usize,
    /// The command's own part (`cosim simulate`: columns and experiment).
    pub command: T,
}

/// Appends `values` as little-endian f64.
pub(super) fn put_f64s(buffer: &mut Vec<u8>, values: &[f64]) {
    for v in values {
        buffer.extend_from_slice(&v.to_le_bytes());
    }
}

/// Decodes `bytes` (8 per value) into `out`.
pub(super) fn get_f64s(bytes: &[u8], out: &mut [f64]) {
    for (v, chunk) in out.iter_mut().zip(bytes.chunks_exact(8)) {
        *v = f64::from_le_bytes(chunk.try_into().expect("8 bytes"));
    }
}

/// Writes a [`FAILED`] answer to request `seq` with `message` (cut to [`MAX_MESSAGE`]
/// bytes at a character boundary).
pub(super) fn put_failure(out: &mut impl Write, seq: u64, message: &str) -> io::Result<()> {
    let mut end = message.len().min(MAX_MESSAGE);
    while !message.is_char_boundary(end) {
        end -= 1;
    }
    out.write_all(&[FAILED])?;
    out.write_all(&seq.to_le_bytes())?;
    put_length_and(out, &message.as_bytes()[..end])
}

/// Writes an [`OK`] answer carrying `bytes` (the greeting).
pub(super) fn put_ok_message(out: &mut impl Write, bytes: &[u8]) -> io::Result<()> {
    out.write_all(&[OK])?;
    put_length_and(out, bytes)
}

/// Writes the length of `bytes` as u32 and `bytes`.
fn put_length_and(out: &mut impl Write, bytes: &[u8]) -> io::Result<()> {
    out.write_all(&(bytes.len() as u32).to_le_bytes())?;
    out.write_all(bytes)
}

/// What the last call of a batch returns when the batch succeeds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Expected {
    /// No answer (set inputs, step, restart).
    Nothing,
    /// [`OK`] alone ([`END`]).
    Ok,
    /// [`OK`] and this many outputs ([`GET_OUTPUTS`]).
    Outputs(usize),
    /// [`OK`] and a message (the greeting).
    Message,
}

/// An answer to a batch, checked against what it was expected to be.
#[derive(Debug, PartialEq)]
pub(super) enum Answer<'a> {
    /// Every call succeeded ([`Expected::Nothing`], [`Expected::Ok`]).
    Done,
    /// Every call succeeded; the outputs as f64 bytes.
    Outputs(&'a [u8]),
    /// Every call succeeded; the message.
    Message(&'a [u8]),
    /// Call `seq` failed with `message` (at most [`MAX_MESSAGE`] bytes).
    Failed {
        /// The call's number.
        seq: u64,
        /// What the worker said.
        message: &'a [u8],
    },
}

/// Reads the answer `bytes` to a batch whose last call returns `expected`, checking every
/// tag and length: what is wrong with a malformed one is the error.
pub(super) fn parse_answer(bytes: &[u8], expected: Expected) -> Result<Answer<'_>, String> {
    let Some((&tag, body)) = bytes.split_first() else {
        return match expected {
            Expected::Nothing => Ok(Answer::Done),
            _ => Err("no answer".into()),
        };
    };
    match (tag, expected) {
        (FAILED, _) => {
            let (seq, rest) = body
                .split_first_chunk::<8>()
                .ok_or("a failure cut short before its call's number")?;
            let message = length_and(rest)?;
            Ok(Answer::Failed {
                seq: u64::from_le_bytes(*seq),
                message,
            })
        }
        (OK, Expected::Nothing) => Err("an answer to calls that return nothing".into()),
        (OK, Expected::Ok) if body.is_empty() => Ok(Answer::Done),
        (OK, Expected::Outputs(n)) if body.len() == 8 * n => Ok(Answer::Outputs(body)),
        (OK, Expected::Outputs(n)) => Err(format!(
            "{} bytes of outputs, not {} ({n} outputs)",
            body.len(),
            8 * n
        )),
        (OK, Expected::Message) => length_and(body).map(Answer::Message),
        (OK, _) => Err(format!("{} unexpected bytes after its answer", body.len())),
        (other, _) => Err(format!("unknown answer byte {other}")),
    }
}

/// The bytes after a u32 length that must be all of `bytes` and at most [`MAX_MESSAGE`].
fn length_and(bytes: &[u8]) -> Result<&[u8], String> {
    let (len, rest) = bytes
        .split_first_chunk::<4>()
        .ok_or("a message cut short before its length")?;
    let len = u32::from_le_bytes(*len) as usize;
    if len > MAX_MESSAGE {
        return Err(format!("a message of {len} bytes, more than the limit"));
    }
    if rest.len() != len {
        return Err(format!(
            "a message of {len} bytes with {} bytes",
            rest.len()
        ));
    }
    Ok(rest)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f64s_round_trip_bit_for_bit() {
        let values = [
            0.1,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            5e-324,
            -1.7976931348623157e308,
        ];
        let mut bytes = Vec::new();
        put_f64s(&mut bytes, &values);
        assert_eq!(bytes.len(), 8 * values.len());
        let mut back = [0.0; 6];
        get_f64s(&bytes, &mut back);
        for (a, b) in values.iter().zip(back) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
    }

    #[test]
    fn a_failure_longer_than_the_limit_is_cut_at_a_character_boundary() {
        let message = "é".repeat(MAX_MESSAGE);
        let mut out = Vec::new();
        put_failure(&mut out, 7, &message).unwrap();
        assert_eq!(out[0], FAILED);
        assert_eq!(u64::from_le_bytes(out[1..9].try_into().unwrap()), 7);
        let len = u32::from_le_bytes(out[9..13].try_into().unwrap()) as usize;
        assert_eq!(len, MAX_MESSAGE);
        assert!(std::str::from_utf8(&out[13..]).is_ok());
        assert_eq!(out.len(), 13 + len);
    }

    #[test]
    fn answers_are_read_as_the_worker_writes_them() {
        let mut failure = Vec::new();
        put_failure(&mut failure, 9, "fmi2DoStep failed").unwrap();
        for expected in [Expected::Nothing, Expected::Ok, Expected::Outputs(2)] {
            assert_eq!(
                parse_answer(&failure, expected),
                Ok(Answer::Failed {
                    seq: 9,
                    message: b"fmi2DoStep failed"
                })
            );
        }
        let mut greeting = Vec::new();
        put_ok_message(&mut greeting, b"{}").unwrap();
        assert_eq!(
            parse_answer(&greeting, Expected::Message),
            Ok(Answer::Message(b"{}"))
        );
        let mut outputs = vec![OK];
        put_f64s(&mut outputs, &[1.5, -2.0]);
        assert_eq!(
            parse_answer(&outputs, Expected::Outputs(2)),
            Ok(Answer::Outputs(&outputs[1..]))
        );
        assert_eq!(parse_answer(&[OK], Expected::Ok), Ok(Answer::Done));
        assert_eq!(parse_answer(&[], Expected::Nothing), Ok(Answer::Done));
    }

    #[test]
    fn malformed_answers_are_refused_naming_what_is_wrong() {
        let mut outputs = vec![OK];
        put_f64s(&mut outputs, &[1.5, -2.0]);
        let mut long = vec![FAILED];
        long.extend_from_slice(&3u64.to_le_bytes());
        long.extend_from_slice(&u32::MAX.to_le_bytes());
        let cases: [(&[u8], Expected, &str); 9] = [
            (&[], Expected::Outputs(2), "no answer"),
            (
                &outputs,
                Expected::Outputs(3),
                "16 bytes of outputs, not 24 (3 outputs)",
            ),
            (
                &outputs[..9],
                Expected::Outputs(2),
                "8 bytes of outputs, not 16 (2 outputs)",
            ),
            (
                &[OK],
                Expected::Nothing,
                "an answer to calls that return nothing",
            ),
            (
                &[OK, 0],
                Expected::Ok,
                "1 unexpected bytes after its answer",
            ),
            (b"?", Expected::Ok, "unknown answer byte 63"),
            (
                &[FAILED, 1, 2],
                Expected::Ok,
                "a failure cut short before its call's number",
            ),
            (
                &long,
                Expected::Ok,
                "a message of 4294967295 bytes, more than the limit",
            ),
            (
                &[OK, 5, 0, 0, 0, b'a'],
                Expected::Message,
                "a message of 5 bytes with 1 bytes",
            ),
        ];
        for (bytes, expected, what) in cases {
            assert_eq!(parse_answer(bytes, expected), Err(what.into()), "{bytes:?}");
        }
    }
}
