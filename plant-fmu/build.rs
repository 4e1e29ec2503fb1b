//! Only the FMI functions are exported from TwoLinkArm.so (see `fmu-build`).

fn main() {
    fmu_build::export_only_fmi();
}
