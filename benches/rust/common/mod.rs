//! What the benchmarks share: where the FMU is and where results go. The in-process plant
//! as a [`Slave`](cosim::master::Slave) is the tests' [`ilcosim_tests::PlantSlave`].

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// TwoLinkArm.fmu: `ILCOSIM_FMU`, else `target/fmu/TwoLinkArm.fmu`.
pub fn fmu_path() -> PathBuf {
    test_support::artifacts::two_link_arm_path()
}

/// The results directory: `ILCOSIM_BENCH_OUT`, else `target/bench` (created).
pub fn out_dir() -> PathBuf {
    let dir = std::env::var_os("ILCOSIM_BENCH_OUT")
        .filter(|p| !p.is_empty())
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/bench"));
    std::fs::create_dir_all(&dir)
        .unwrap_or_else(|e| panic!("cannot create {}: {e}", dir.display()));
    dir
}

/// Results as `key value...` lines, the format `cargo xtask bench` reads.
#[derive(Default)]
pub struct Figures(String);

impl Figures {
    /// Adds `key` with one or more numbers (shortest round-trip form).
    pub fn put(&mut self, key: &str, values: &[f64]) {
        self.0.push_str(key);
        for v in values {
            let _ = write!(self.0, " {v:?}");
        }
        self.0.push('\n');
    }

    /// Writes the figures to `out_dir()/<name>.txt` (temporary file, then rename).
    pub fn write(&self, name: &str) {
        let path = out_dir().join(format!("{name}.txt"));
        let tmp = path.with_extension("txt.tmp");
        std::fs::write(&tmp, &self.0)
            .and_then(|()| std::fs::rename(&tmp, &path))
            .unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
        eprintln!("figures written to {}", path.display());
    }
}
