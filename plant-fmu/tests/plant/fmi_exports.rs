//! The shared library exports exactly the 34 functions of the FMI 2.0 Co-Simulation
//! interface and needs nothing beyond the C runtime.

use crate::fmi_support;

use fmi_import::FMI2_CS_FUNCTIONS;
use fmi_support::{api, library_path};
use std::collections::BTreeSet;
use std::ffi::CStr;
use std::process::Command;

fn tool_output(tool: &str, args: &[&str]) -> String {
    let out = Command::new(tool)
        .args(args)
        .arg(library_path())
        .output()
        .unwrap_or_else(|e| panic!("cannot run {tool}: {e}"));
    assert!(
        out.status.success(),
        "{tool} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("tool output is UTF-8")
}

#[test]
fn exports_exactly_the_34_fmi2_cs_functions() {
    let listing = tool_output("nm", &["-D", "--defined-only"]);
    let exported: BTreeSet<&str> = listing
        .lines()
        .filter_map(|line| line.split_whitespace().nth(2))
        .collect();
    let expected: BTreeSet<&str> = FMI2_CS_FUNCTIONS.iter().copied().collect();
    assert_eq!(expected.len(), 34);
    assert_eq!(exported, expected, "nm -D --defined-only:\n{listing}");
    for line in listing.lines() {
        assert_eq!(
            line.split_whitespace().nth(1),
            Some("T"),
            "exported symbol is not a function: {line}"
        );
    }
}

#[test]
fn needs_only_the_c_runtime() {
    // The C runtime of glibc: libc, libm, libgcc_s (unwinding), libpthread, libdl and the
    // dynamic loader ld-linux itself.
    let allowed = [
        "libc.so.6",
        "libm.so.6",
        "libgcc_s.so.1",
        "libpthread.so.0",
        "libdl.so.2",
        "ld-linux-x86-64.so.2",
    ];
    let dynamic = tool_output("readelf", &["-d"]);
    let needed: Vec<&str> = dynamic
        .lines()
        .filter(|l| l.contains("(NEEDED)"))
        .filter_map(|l| l.split('[').nth(1)?.split(']').next())
        .collect();
    assert!(needed.contains(&"libc.so.6"), "{dynamic}");
    for lib in &needed {
        assert!(
            allowed.contains(lib),
            "unexpected dependency {lib}:\n{dynamic}"
        );
    }
}

#[test]
fn reports_fmi_version_and_types_platform() {
    let api = api();
    // SAFETY: both return pointers to static NUL-terminated strings.
    let version = unsafe { CStr::from_ptr((api.get_version)()) };
    // SAFETY: as above.
    let platform = unsafe { CStr::from_ptr((api.get_types_platform)()) };
    assert_eq!(version.to_str().unwrap(), "2.0");
    assert_eq!(platform.to_str().unwrap(), "default");
}
