//! The build step every FMU crate of the workspace shares (std only, for `build.rs`).
//!
//! rustc exports every `#[no_mangle]` function of every linked crate from a cdylib, which
//! would leak fmi-sys's `callback_log` into the FMU's shared library. [`export_only_fmi`]
//! writes a linker version script that makes `fmi2*` global and everything else local, and
//! passes it to the cdylib's link. `callback_log` is named explicitly because rustc's own
//! version script lists it by name, and an explicit name wins over a wildcard. plant-fmu's
//! test `fmi_exports` checks the result with `nm -D`.

use std::env;
use std::fs;
use std::path::PathBuf;

/// Restricts the dynamic symbols of the crate's cdylib to the FMI functions. Call it from
/// `build.rs`; it panics (failing the build) if `OUT_DIR` is missing or cannot be written.
pub fn export_only_fmi() {
    let out_dir = PathBuf::from(env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let script = out_dir.join("fmi2-exports.map");
    fs::write(
        &script,
        "{\n  global: fmi2*;\n  local: callback_log; *;\n};\n",
    )
    .expect("write the linker version script into OUT_DIR");
    println!(
        "cargo:rustc-cdylib-link-arg=-Wl,--version-script={}",
        script.display()
    );
    println!("cargo:rerun-if-changed=build.rs");
}
