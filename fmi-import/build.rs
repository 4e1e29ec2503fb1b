//! Compiles the C shim that formats the FMU's variadic log messages (`csrc/logger.c`).

fn main() {
    println!("cargo:rerun-if-changed=csrc/logger.c");
    cc::Build::new()
        .file("csrc/logger.c")
        .warnings(true)
        .extra_warnings(true)
        .compile("ilcosim_fmi2_logger");
}
