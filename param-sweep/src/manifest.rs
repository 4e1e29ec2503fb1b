//! `sweep.json`: the complete specification of a sweep ([`SweepSpec`]), its hash, and which
//! shard of it a results directory holds ([`Manifest`]).

use crate::design::{set_count, Design, SweptParam};
use crate::shard::Shard;
use crate::spec::SweepError;
use atomic_write::write_atomically;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// File name of the manifest in a results directory.
pub const SWEEP_JSON: &str = "sweep.json";

/// Everything that determines a sweep's results: the FMU (model name and GUID), the
/// experiment settings and the resolved parameters and design. Two runs with equal specs
/// give the same rows, whatever `--jobs` and however the sets are sharded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepSpec {
    /// `modelName` of the FMU.
    pub model: String,
    /// `guid` of the FMU.
    pub guid: String,
    /// Friction model (`cosim ilc --friction` name).
    pub friction: String,
    /// Learning law name.
    pub law: String,
    /// The law's parameters (`--law-param`); absent from the JSON when there are none, so
    /// the specs (and hashes) of sweeps without law parameters are as before.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub law_params: BTreeMap<String, f64>,
    /// Identifier of the reference trajectory.
    pub trajectory: String,
    /// Trials per set.
    pub trials: u64,
    /// Communication step h \[s\].
    pub step: f64,
    /// Largest error_l1(final)/error_l1(1) that counts as converged.
    pub converged_ratio: f64,
    /// The swept parameters, in `--param` order.
    pub params: Vec<SweptParam>,
    /// Grid or Monte Carlo.
    pub design: Design,
}

impl SweepSpec {
    /// The swept parameters' names, in `--param` order (the parameter columns of
    /// `sweep.csv`).
    pub fn param_names(&self) -> Vec<String> {
        self.params.iter().map(|p| p.name.clone()).collect()
    }
}

/// The spec's hash: 64-bit FNV-1a over its JSON text (serde field order, floats in shortest
/// round-trip form), as 16 hex digits.
pub fn spec_hash(spec: &SweepSpec) -> String {
    let text = serde_json::to_string(spec).expect("a sweep spec serializes");
    let hash = text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    });
    format!("{hash:016x}")
}

/// The content of `sweep.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// [`spec_hash`] of `spec`.
    pub spec_hash: String,
    /// Which slice of the sets the directory holds (1/1 for a whole sweep).
    pub shard: Shard,
    /// Number of sets of the whole sweep.
    pub sets: u64,
    /// The sweep.
    pub spec: SweepSpec,
}

impl Manifest {
    /// The manifest of `shard` of a sweep with `sets` sets.
    pub fn new(spec: SweepSpec, sets: u64, shard: Shard) -> Self {
        Self {
            spec_hash: spec_hash(&spec),
            shard,
            sets,
            spec,
        }
    }

    /// The manifest's path in `dir`.
    pub fn path(dir: &Path) -> PathBuf {
        dir.join(SWEEP_JSON)
    }

    /// Writes `dir/sweep.json` atomically.
    pub fn write(&self, dir: &Path) -> Result<(), SweepError> {
        let text = serde_json::to_string_pretty(self).expect("a manifest serializes");
        write_atomically(&Self::path(dir), |out| {
            out.write_all(text.as_bytes())?;
            out.write_all(b"\n")
        })?;
        Ok(())
    }

    /// Reads `dir/sweep.json`, checking that the recorded hash is the spec's and `sets` the
    /// spec's number of parameter sets.
    pub fn read(dir: &Path) -> Result<Self, SweepError> {
        let path = Self::path(dir);
        let fail = |reason: String| SweepError::File {
            path: path.clone(),
            reason,
        };
        let text = atomic_write::read_to_string_capped(&path, atomic_write::MAX_INPUT_FILE_BYTES)
            .map_err(|e| fail(format!("cannot read the sweep manifest: {e}")))?;
        let manifest: Self =
            serde_json::from_str(&text).map_err(|e| fail(format!("malformed manifest: {e}")))?;
        let actual = spec_hash(&manifest.spec);
        if actual != manifest.spec_hash {
            return Err(fail(format!(
                "spec_hash {} does not match the spec (whose hash is {actual}); the file was \
                 edited",
                manifest.spec_hash
            )));
        }
        let sets = set_count(&manifest.spec.params, manifest.spec.design)
            .map_err(|e| fail(format!("the spec is not a valid sweep: {e}")))?;
        if sets != manifest.sets {
            return Err(fail(format!(
                "sets is {}, but the spec defines {sets} parameter sets; the file was edited",
                manifest.sets
            )));
        }
        Ok(manifest)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::Axis;

    fn spec() -> SweepSpec {
        SweepSpec {
            model: "TwoLinkArm".into(),
            guid: "{1}".into(),
            friction: "stribeck".into(),
            law: "pd".into(),
            law_params: BTreeMap::new(),
            trajectory: "paper".into(),
            trials: 10,
            step: 1e-3,
            converged_ratio: 0.002,
            params: vec![SweptParam {
                name: "m1".into(),
                axis: Axis::Uniform { lo: 5.0, hi: 7.0 },
            }],
            design: Design::MonteCarlo {
                samples: 4,
                seed: 3,
            },
        }
    }

    #[test]
    fn hash_is_fnv1a_of_the_json_and_changes_with_any_setting() {
        // FNV-1a 64 test vectors (Fowler/Noll/Vo reference): "" and "a".
        let fnv = |s: &str| {
            s.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
                (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
            })
        };
        assert_eq!(fnv(""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv("a"), 0xaf63_dc4c_8601_ec8c);
        let base = spec_hash(&spec());
        assert_eq!(base.len(), 16);
        let mut other = spec();
        other.params[0].axis = Axis::Uniform {
            lo: 5.0,
            hi: 7.000000000000001,
        };
        assert_ne!(spec_hash(&other), base);
        let mut other = spec();
        other.design = Design::MonteCarlo {
            samples: 4,
            seed: 4,
        };
        assert_ne!(spec_hash(&other), base);
    }

    #[test]
    fn round_trips_and_detects_edits() {
        let dir = tempfile::tempdir().unwrap();
        let m = Manifest::new(spec(), 4, "2/3".parse().unwrap());
        m.write(dir.path()).unwrap();
        assert_eq!(Manifest::read(dir.path()).unwrap(), m);
        let path = Manifest::path(dir.path());
        let edited = std::fs::read_to_string(&path)
            .unwrap()
            .replace("\"trials\": 10", "\"trials\": 11");
        std::fs::write(&path, edited).unwrap();
        let err = Manifest::read(dir.path()).unwrap_err().to_string();
        assert!(
            err.contains("sweep.json") && err.contains("does not match"),
            "{err}"
        );
        // `sets` is outside the hashed spec, so it is checked against the spec itself.
        m.write(dir.path()).unwrap();
        let edited = std::fs::read_to_string(&path)
            .unwrap()
            .replace("\"sets\": 4", "\"sets\": 5");
        std::fs::write(&path, edited).unwrap();
        let err = Manifest::read(dir.path()).unwrap_err().to_string();
        assert!(
            err.contains("sweep.json") && err.contains("sets is 5, but the spec defines 4"),
            "{err}"
        );
        // The shard is outside the hash too: checked as `--shard` is.
        for (k, count) in [(0, 3), (4, 3), (1, 0)] {
            m.write(dir.path()).unwrap();
            let text = std::fs::read_to_string(&path).unwrap();
            let edited = text
                .replace("\"k\": 2", &format!("\"k\": {k}"))
                .replace("\"count\": 3", &format!("\"count\": {count}"));
            assert_ne!(edited, text);
            std::fs::write(&path, edited).unwrap();
            let err = Manifest::read(dir.path()).unwrap_err().to_string();
            assert!(
                err.contains("malformed manifest") && err.contains("1 ≤ K ≤ N"),
                "{k}/{count}: {err}"
            );
        }
    }
}
