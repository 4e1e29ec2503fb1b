//! Support of the workspace's tests (a dev-dependency only, never shipped): test archives,
//! the Stub FMU compiled from C, SSP documents, and where to find what `cargo xtask test`
//! builds.

pub mod archive;
pub mod artifacts;
pub mod c_abi;
pub mod ssd;
pub mod stub;

pub use archive::{write_zip, Entry};
pub use artifacts::{fmu_or_skip, two_link_arm, workspace_root};

/// Asserts that `error`'s message contains every part of `parts`.
pub fn assert_mentions(error: &impl std::fmt::Display, parts: &[&str]) {
    let message = error.to_string();
    for part in parts {
        assert!(
            message.contains(part),
            "error message does not mention {part:?}: {message}"
        );
    }
}
