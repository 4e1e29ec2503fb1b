//! The importer's integration tests, one binary: archives, the Stub FMU, TwoLinkArm.fmu.

mod importer_archive;
mod importer_elf;
mod importer_stub;
mod importer_twolinkarm;
