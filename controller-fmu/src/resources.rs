//! The FMU's resources: the `fmuResourceLocation` URI as a directory, and the learned
//! memory and the sampled reference trajectory in it.

use controller::{CsvTrajectory, Trajectory, TrialMemory};
use std::path::PathBuf;

/// Name of the learned memory in the resources directory.
pub const MEMORY_FILE: &str = "memory.json";

/// Name of the sampled reference trajectory in the resources directory.
pub const TRAJECTORY_FILE: &str = "trajectory.csv";

/// The directory of a `file:` URI (`file:///abs/path`, `file:/abs/path` or
/// `file://localhost/abs/path`), with `%XX` escapes decoded. Other schemes and hosts, bad
/// escapes and non-UTF-8 paths are errors naming the URI.
pub fn directory_of(uri: &str) -> Result<PathBuf, String> {
    let bad = |why: &str| format!("fmuResourceLocation = {uri:?}: {why}");
    let rest = uri
        .strip_prefix("file:")
        .ok_or_else(|| bad("not a file: URI"))?;
    let path = match rest.strip_prefix("//") {
        Some(authority_and_path) => {
            let slash = authority_and_path
                .find('/')
                .ok_or_else(|| bad("no path after the host"))?;
            let host = &authority_and_path[..slash];
            if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
                return Err(bad(&format!("host {host:?} is not local")));
            }
            &authority_and_path[slash..]
        }
        None => rest,
    };
    if !path.starts_with('/') {
        return Err(bad("the path is not absolute"));
    }
    let mut bytes = Vec::with_capacity(path.len());
    let mut iter = path.bytes();
    while let Some(b) = iter.next() {
        if b != b'%' {
            bytes.push(b);
            continue;
        }
        let hex: Vec<u8> = iter.by_ref().take(2).collect();
        let value = std::str::from_utf8(&hex)
            .ok()
            .filter(|h| h.len() == 2)
            .and_then(|h| u8::from_str_radix(h, 16).ok())
            .ok_or_else(|| bad("a % escape is not followed by two hex digits"))?;
        bytes.push(value);
    }
    String::from_utf8(bytes)
        .map(PathBuf::from)
        .map_err(|_| bad("the decoded path is not UTF-8"))
}

/// The file `name` in the resources at `uri`, or `None` if there is no such file.
fn resource(uri: &str, name: &str) -> Result<Option<PathBuf>, String> {
    let path = directory_of(uri)?.join(name);
    Ok(path.exists().then_some(path))
}

/// The memory in the resources at `uri`: `None` if the directory has no `memory.json`
/// (v = 0), an error naming the file if it is unreadable or invalid.
pub fn load_memory(uri: &str) -> Result<Option<TrialMemory>, String> {
    resource(uri, MEMORY_FILE)?
        .map(|path| TrialMemory::load(&path).map_err(|e| format!("{}: {e}", path.display())))
        .transpose()
}

/// The trajectory in the resources at `uri`: `None` if the directory has no
/// `trajectory.csv`, an error naming the file if it is unreadable, invalid or not of two
/// joints.
pub fn load_trajectory(uri: &str) -> Result<Option<CsvTrajectory>, String> {
    let Some(path) = resource(uri, TRAJECTORY_FILE)? else {
        return Ok(None);
    };
    let trajectory = CsvTrajectory::from_path(&path).map_err(|e| e.to_string())?;
    match trajectory.n_joints() {
        2 => Ok(Some(trajectory)),
        n => Err(format!(
            "{}: {n} joint(s) (q1 ... q{n}); the controller has two",
            path.display()
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::directory_of;
    use std::path::Path;

    #[test]
    fn file_uris_decode_to_paths() {
        assert_eq!(
            directory_of("file:///tmp/a%20b/res%25").unwrap(),
            Path::new("/tmp/a b/res%")
        );
        assert_eq!(directory_of("file:/x/y").unwrap(), Path::new("/x/y"));
        assert_eq!(directory_of("file://localhost/x").unwrap(), Path::new("/x"));
        for bad in [
            "http://x/y",
            "file://host/x",
            "file:rel",
            "file:///a%2",
            "file:///a%zz",
        ] {
            assert!(directory_of(bad).is_err(), "{bad}");
        }
    }
}
