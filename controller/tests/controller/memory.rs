//! Trial memory: JSON round trip, atomic writes, load errors, settings mismatches.

use atomic_write::write_atomically;
use controller::{ControllerError, MemorySettings, TrialMemory};
use std::collections::BTreeMap;
use std::fs;
use std::io::Write;
use std::path::Path;

fn settings() -> MemorySettings {
    MemorySettings {
        law: "pd".into(),
        learning_gain: vec![6.0, 6.0],
        lambda: vec![7.0 / 3.0, 7.0 / 3.0],
        kp: vec![160.0, 80.0],
        kv: vec![80.0, 40.0],
        q_filter_hz: Some(12.5),
        trajectory: "paper".into(),
        extra: BTreeMap::from([("friction".to_owned(), "stribeck".to_owned())]),
    }
}

/// A memory with awkward values (non-terminating binary fractions, extremes, −0, subnormal)
/// and 3 completed trials.
fn sample_memory() -> TrialMemory {
    let mut m = TrialMemory::new(settings(), 2, 1001, 1e-3).unwrap();
    let special = [
        1.0 / 3.0,
        0.1 + 0.2,
        -0.0,
        1e308,
        5e-324,
        -std::f64::consts::PI * 1e-300,
    ];
    for (j, v) in m.feedforward_mut().iter_mut().enumerate() {
        for (k, x) in v.iter_mut().enumerate() {
            *x = special[(k + j) % special.len()] + (k as f64 * 0.37 + j as f64).sin() * 1e-3;
        }
    }
    for _ in 0..3 {
        m.complete_trial();
    }
    m
}

fn dir_entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn save_load_round_trip_is_bit_exact() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("memory.json");
    let m = sample_memory();
    m.save(&path).unwrap();
    let back = TrialMemory::load(&path).unwrap();
    assert_eq!(back.trials(), 3);
    assert_eq!(back.step(), 1e-3);
    assert_eq!(back.settings(), &settings());
    assert_eq!((back.n_joints(), back.samples()), (2, 1001));
    for j in 0..2 {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits(back.feedforward(j)),
            bits(m.feedforward(j)),
            "joint {}",
            j + 1
        );
    }
    // Only the target file is left in the directory.
    assert_eq!(dir_entries(dir.path()), ["memory.json"]);
    // Overwriting works and also leaves no temporary file.
    let mut m2 = m.clone();
    m2.complete_trial();
    m2.save(&path).unwrap();
    assert_eq!(TrialMemory::load(&path).unwrap().trials(), 4);
    assert_eq!(dir_entries(dir.path()), ["memory.json"]);
}

#[test]
fn failed_writes_leave_the_old_file_intact_and_no_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("memory.json");
    sample_memory().save(&path).unwrap();
    let before = fs::read(&path).unwrap();

    // The writer fails half-way through.
    let err = ControllerError::from(
        write_atomically(&path, |out: &mut dyn Write| {
            out.write_all(b"{\"format\": \"ilcosim-trial-mem")?;
            Err(std::io::Error::other("disk full (simulated)"))
        })
        .unwrap_err(),
    );
    assert!(matches!(err, ControllerError::Write { .. }), "{err:?}");
    assert!(err.to_string().contains("memory.json") && err.to_string().contains("disk full"));
    assert_eq!(fs::read(&path).unwrap(), before);
    assert_eq!(dir_entries(dir.path()), ["memory.json"]);

    // A memory with a non-finite value is refused before anything is written.
    let mut bad = sample_memory();
    bad.feedforward_mut()[1][500] = f64::NAN;
    let msg = bad.save(&path).unwrap_err().to_string();
    assert!(msg.contains("joint 2 sample 500 is NaN"), "{msg}");
    assert_eq!(fs::read(&path).unwrap(), before);
    assert_eq!(dir_entries(dir.path()), ["memory.json"]);

    // The rename fails: the target is a non-empty directory.
    let target = dir.path().join("occupied");
    fs::create_dir(&target).unwrap();
    fs::write(target.join("keep"), b"x").unwrap();
    let err = sample_memory().save(&target).unwrap_err();
    assert!(err.to_string().contains("occupied"), "{err}");
    assert_eq!(dir_entries(&target), ["keep"]);
    assert_eq!(dir_entries(dir.path()), ["memory.json", "occupied"]);

    // The directory does not exist.
    let err = sample_memory()
        .save(&dir.path().join("no/such/dir/m.json"))
        .unwrap_err();
    assert!(err.to_string().contains("no/such/dir/m.json"), "{err}");
}

#[test]
fn load_errors_say_what_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("absent.json");
    let err = TrialMemory::load(&missing).unwrap_err();
    assert!(
        matches!(err, ControllerError::MemoryNotFound { .. }),
        "{err:?}"
    );
    assert!(err.to_string().contains("absent.json") && err.to_string().contains("does not exist"));

    let path = dir.path().join("m.json");
    sample_memory().save(&path).unwrap();
    let good = fs::read_to_string(&path).unwrap();
    let load_text = |text: &str| {
        fs::write(&path, text).unwrap();
        TrialMemory::load(&path).unwrap_err()
    };

    // Truncated JSON: a parse error with line and column.
    let err = load_text(&good[..good.len() / 2]);
    assert!(matches!(err, ControllerError::MemoryJson { .. }), "{err:?}");
    assert!(err.to_string().contains("line"), "{err}");

    // Wrong grid: joint 2 lost a sample.
    let mut value: serde_json::Value = serde_json::from_str(&good).unwrap();
    value["feedforward"][1].as_array_mut().unwrap().pop();
    let err = load_text(&value.to_string());
    assert!(matches!(err, ControllerError::MemoryGrid { .. }), "{err:?}");
    assert!(
        err.to_string()
            .contains("joint 2 has 1000 samples, joint 1 has 1001"),
        "{err}"
    );
    assert!(err.to_string().contains("m.json"), "{err}");

    let mut value: serde_json::Value = serde_json::from_str(&good).unwrap();
    value["step"] = serde_json::json!(-1e-3);
    assert!(load_text(&value.to_string())
        .to_string()
        .contains("step -0.001"));

    let mut value: serde_json::Value = serde_json::from_str(&good).unwrap();
    value["format"] = serde_json::json!("something-else/9");
    assert!(load_text(&value.to_string())
        .to_string()
        .contains("something-else/9"));

    // A NaN written by hand (JSON has no NaN; serde writes null).
    let mut value: serde_json::Value = serde_json::from_str(&good).unwrap();
    value["feedforward"][0][3] = serde_json::Value::Null;
    let err = load_text(&value.to_string());
    assert!(matches!(err, ControllerError::MemoryJson { .. }), "{err:?}");

    // A missing field.
    let mut value: serde_json::Value = serde_json::from_str(&good).unwrap();
    value.as_object_mut().unwrap().remove("trials");
    assert!(load_text(&value.to_string()).to_string().contains("trials"));
}

#[test]
fn mismatched_settings_name_the_field() {
    let m = sample_memory();
    m.check_compatible(&settings(), 1001, 1e-3).unwrap();
    let check = |s: MemorySettings, samples: usize, h: f64, parts: &[&str]| {
        let err = m.check_compatible(&s, samples, h).unwrap_err();
        assert!(
            matches!(err, ControllerError::MemoryMismatch { .. }),
            "{err:?}"
        );
        let msg = err.to_string();
        for part in parts {
            assert!(msg.contains(part), "`{msg}` lacks `{part}`");
        }
    };
    let s = settings;
    check(s(), 1001, 2e-3, &["`step`", "0.001", "0.002"]);
    check(s(), 2001, 1e-3, &["`samples`", "1001", "2001"]);
    check(
        MemorySettings {
            law: "d".into(),
            ..s()
        },
        1001,
        1e-3,
        &["`law`", "pd", "d"],
    );
    let other_l = MemorySettings {
        learning_gain: vec![6.0, 5.0],
        ..s()
    };
    check(other_l, 1001, 1e-3, &["`learning_gain`", "[6.0, 5.0]"]);
    check(
        MemorySettings {
            lambda: vec![1.0, 1.0],
            ..s()
        },
        1001,
        1e-3,
        &["`lambda`"],
    );
    check(
        MemorySettings {
            kp: vec![160.0, 81.0],
            ..s()
        },
        1001,
        1e-3,
        &["`kp`", "81"],
    );
    check(
        MemorySettings {
            kv: vec![80.0, 41.0],
            ..s()
        },
        1001,
        1e-3,
        &["`kv`", "41"],
    );
    let no_q = MemorySettings {
        q_filter_hz: None,
        ..s()
    };
    check(no_q, 1001, 1e-3, &["`q_filter_hz`", "12.5 Hz", "none"]);
    let traj = MemorySettings {
        trajectory: "csv: x".into(),
        ..s()
    };
    check(traj, 1001, 1e-3, &["`trajectory`", "paper", "csv: x"]);
    let mut extra = s();
    extra.extra.insert("friction".into(), "lugre".into());
    check(extra, 1001, 1e-3, &["`friction`", "stribeck", "lugre"]);
    let mut more = s();
    more.extra.insert("mass".into(), "4".into());
    check(more, 1001, 1e-3, &["`mass`", "unset", "4"]);
    let three = MemorySettings {
        learning_gain: vec![6.0; 3],
        lambda: vec![1.0; 3],
        kp: vec![1.0; 3],
        kv: vec![1.0; 3],
        ..s()
    };
    check(three, 1001, 1e-3, &["`joints`", "2", "3"]);
}

#[test]
fn invalid_new_memories_are_rejected() {
    assert!(TrialMemory::new(settings(), 0, 1001, 1e-3).is_err());
    assert!(TrialMemory::new(settings(), 2, 1, 1e-3).is_err());
    assert!(TrialMemory::new(settings(), 2, 1001, 0.0).is_err());
    let m = TrialMemory::new(settings(), 2, 11, 0.1).unwrap();
    assert_eq!(m.trials(), 0);
    assert!(m
        .feedforward(0)
        .iter()
        .chain(m.feedforward(1))
        .all(|&v| v == 0.0));
}

/// FNV-1a, 64 bits, written from its definition (offset basis and prime of Fowler, Noll
/// and Vo); checked below against two of their published test vectors.
fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    })
}

#[test]
fn the_digest_is_fnv1a_of_the_compact_json_without_it() {
    assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
    assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
    let pretty = String::from_utf8(sample_memory().to_json().unwrap()).unwrap();
    // The file's own text without its digest line, minified (no string holds white space).
    let (digest_line, rest): (Vec<&str>, Vec<&str>) = pretty
        .lines()
        .partition(|l| l.trim_start().starts_with("\"digest\""));
    let stored = digest_line[0].split('"').nth(3).unwrap();
    let mut text: String = rest.concat().split_whitespace().collect();
    // The line before the digest ends with the comma that separated it.
    text = text.replace(",}", "}");
    assert!(
        text.starts_with("{\"format\":") && text.ends_with("]]}"),
        "{text}"
    );
    assert_eq!(stored, format!("fnv1a64:{:016x}", fnv1a64(text.as_bytes())));
}

#[test]
fn an_edited_memory_is_noticed_and_one_without_digest_is_taken() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("memory.json");
    let m = sample_memory();
    m.save(&path).unwrap();
    let good = fs::read_to_string(&path).unwrap();
    assert!(good.contains("\"digest\": \"fnv1a64:"), "{good}");

    // Reformatted but equal: the digest is of the content, not of the text.
    let value: serde_json::Value = serde_json::from_str(&good).unwrap();
    fs::write(&path, value.to_string()).unwrap();
    assert_eq!(TrialMemory::load(&path).unwrap(), m);

    // A lowered trial count and one changed sample are both noticed, naming the file.
    for edit in [good.replacen("\"trials\": 3", "\"trials\": 2", 1), {
        let mut v: serde_json::Value = serde_json::from_str(&good).unwrap();
        v["feedforward"][1][500] = serde_json::json!(0.25);
        v.to_string()
    }] {
        assert_ne!(edit, good);
        fs::write(&path, &edit).unwrap();
        let err = TrialMemory::load(&path).unwrap_err();
        assert!(
            matches!(err, ControllerError::MemoryEdited { .. }),
            "{err:?}"
        );
        let msg = err.to_string();
        assert!(
            msg.contains("memory.json") && msg.contains("digest"),
            "{msg}"
        );
    }

    // Without its digest (the user's explicit choice, or a memory written by hand) the
    // edited memory is taken as it is.
    let mut v: serde_json::Value = serde_json::from_str(&good).unwrap();
    v.as_object_mut().unwrap().remove("digest");
    v["trials"] = serde_json::json!(2);
    fs::write(&path, v.to_string()).unwrap();
    assert_eq!(TrialMemory::load(&path).unwrap().trials(), 2);
}
