//! Reading an input file with a size cap, so that a huge file or an endless stream
//! (`/dev/zero`, a FIFO that never closes) is an error naming the limit instead of a read
//! until memory runs out.

use std::fs::File;
use std::io::{self, Read};
use std::path::Path;

/// The default cap for the text inputs of the tools (CSV inputs and trajectories, trial
/// memories, SSP files): 256 MiB.
pub const MAX_INPUT_FILE_BYTES: u64 = 256 * 1024 * 1024;

/// Reads at most `limit` bytes of `path`; more is an [`io::ErrorKind::InvalidData`] error
/// that names the limit. Never reads more than `limit + 1` bytes.
pub fn read_capped(path: &Path, limit: u64) -> io::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    File::open(path)?
        .take(limit.saturating_add(1))
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(io::Error::new(
            io::ErrorKind::InvalidData,
            format!(
                "the file is larger than the limit of {limit} bytes (or an endless stream such as /dev/zero)"
            ),
        ));
    }
    Ok(bytes)
}

/// [`read_capped`] as UTF-8 text (invalid UTF-8 is an `InvalidData` error).
pub fn read_to_string_capped(path: &Path, limit: u64) -> io::Result<String> {
    String::from_utf8(read_capped(path, limit)?)
        .map_err(|e| io::Error::new(io::ErrorKind::InvalidData, e.utf8_error()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_endless_stream_stops_at_the_limit() {
        let error = read_capped(Path::new("/dev/zero"), 1000).unwrap_err();
        assert_eq!(error.kind(), io::ErrorKind::InvalidData);
        assert!(error.to_string().contains("limit of 1000 bytes"), "{error}");
    }

    #[test]
    fn a_file_at_the_limit_is_read_whole() {
        let dir = std::env::temp_dir().join(format!("bounded-{}", std::process::id()));
        std::fs::write(&dir, b"12345").unwrap();
        assert_eq!(read_capped(&dir, 5).unwrap(), b"12345");
        assert!(read_capped(&dir, 4).is_err());
        std::fs::remove_file(&dir).unwrap();
    }
}
