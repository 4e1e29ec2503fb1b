//! Fuzz target: `CsvTrajectory::from_reader` on arbitrary bytes (what `cosim ilc
//! --trajectory` and the controller FMU's `resources/trajectory.csv` read).
//!
//! Oracles: reading never panics; every error formats and names the file; a trajectory the
//! reader accepts has at least one joint and a positive duration, and q_d, q̇_d and q̈_d are
//! finite at 65 points of [0, T] (so an accepted file never feeds a NaN or an infinity into
//! the controller).
#![no_main]

use controller::{CsvTrajectory, Trajectory};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let path = Path::new("fuzz.csv");
    match CsvTrajectory::from_reader(path, data) {
        Err(error) => {
            let message = error.to_string();
            assert!(message.contains("fuzz.csv"), "{message}");
        }
        Ok(trajectory) => {
            let n = trajectory.n_joints();
            let duration = trajectory.duration();
            assert!(n >= 1);
            assert!(duration > 0.0 && duration.is_finite(), "T = {duration}");
            let (mut q, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            for k in 0..=64 {
                let t = duration * f64::from(k) / 64.0;
                trajectory.eval(t, &mut q, &mut dq, &mut ddq);
                let values = q.iter().chain(&dq).chain(&ddq);
                assert!(
                    values.clone().all(|v| v.is_finite()),
                    "not finite at t = {t}: q {q:?}, dq {dq:?}, ddq {ddq:?}"
                );
            }
        }
    }
});
