//! Only the FMI functions are exported from IlcController.so (see `fmu-build`).

fn main() {
    fmu_build::export_only_fmi();
}
