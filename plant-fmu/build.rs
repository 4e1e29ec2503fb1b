//! Build steps of plant-fmu:
//!
//! - Restricts the dynamic symbols of the cdylib to the FMI functions. rustc exports every
//!   `#[no_mangle]` function of every linked crate from a cdylib, which would leak fmi-sys's
//!   `callback_log` into TwoLinkArm.so. A linker version script makes `fmi2*` global and
//!   everything else local; `callback_log` is named explicitly because rustc's own version
//!   script lists it by name, and an explicit name wins over a wildcard. The test
//!   `fmi_exports` checks the result with `nm -D`.
//! - Compiles the variadic C logger that the integration tests pass to `fmi2Instantiate`
//!   (Rust cannot define C variadic functions on stable) and links it into the integration
//!   tests only.

use std::env;
use std::fs;
use std::path::PathBuf;

fn main() {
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

    let logger = "tests/plant/fmi_support/logger.c";
    cc::Build::new()
        .file(logger)
        .warnings(true)
        .cargo_metadata(false)
        .compile("fmi_test_logger");
    println!(
        "cargo:rustc-link-arg-tests={}",
        out_dir.join("libfmi_test_logger.a").display()
    );
    println!("cargo:rerun-if-changed={logger}");
    println!("cargo:rerun-if-changed=build.rs");
}
