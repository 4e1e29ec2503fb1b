//! The messages between the master ([`super::IsolatedSlave`]) and the worker
//! ([`super::WorkerChannel`]), all little-endian.
//!
//! A request is one byte and its arguments: [`SET_INPUTS`] and the n inputs as f64,
//! [`DO_STEP`] and t, h as f64, [`GET_OUTPUTS`], [`RESTART`], [`END`]; the requests are
//! numbered from 1 in the order sent. [`GET_OUTPUTS`] and [`END`] are answered with [`OK`]
//! (for [`GET_OUTPUTS`] followed by the m outputs as f64) when they succeed; the others are
//! answered only when they fail. A failure is [`FAILED`], the request's number as u64, a u32
//! length and the message in UTF-8. The worker's first message, before any request, is its
//! greeting (request 0): [`OK`], a u32 length and the [`Greeting`] as JSON, or a failure when
//! the instance could not be set up.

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
}
