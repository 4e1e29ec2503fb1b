//! `cosim sweep` and `cosim sweep-merge` as a user runs them: three shards merged in any
//! order give byte for byte the files of one unsharded run (on a different number of
//! workers), each shard holds exactly its round-robin slice, shards of different sweeps or
//! incomplete sets of shards are refused, shards whose table contradicts their spec are
//! refused by file, line and column, and bad specifications (a bad `--out` among them,
//! before any set runs) exit non-zero with a message naming the problem. A value list under
//! `--samples` draws its values as documented, the same for any `--jobs`, and a `--jobs`
//! far above the number of sets runs one worker per set. The runs need TwoLinkArm.fmu
//! (`ILCOSIM_FMU` or `target/fmu/TwoLinkArm.fmu`) and are skipped with a printed reason
//! without it.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Duration;

fn fmu(test: &str) -> Option<PathBuf> {
    test_support::artifacts::two_link_arm(test)
}

fn cosim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args(args)
        .output()
        .unwrap()
}

fn ok(args: &[&str]) {
    let out = cosim(args);
    assert!(
        out.status.success(),
        "cosim {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Runs and expects failure; returns stderr.
fn fails(args: &[&str]) -> String {
    let out = cosim(args);
    assert!(!out.status.success(), "cosim {} succeeded", args.join(" "));
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A 10-set grid (5 friction levels × 2 controller weights), 3 trials each.
fn sweep_args<'a>(fmu: &'a str, out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "sweep",
        "--fmu",
        fmu,
        "--friction",
        "coulomb-viscous",
        "--param",
        "joint1.fc=1.4..2.6:5",
        "--param",
        "ilc.lambda=2,3",
        "--trials",
        "3",
        "--out",
        out,
    ];
    args.extend_from_slice(extra);
    args
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The set indices (first column) of a sweep.csv.
fn sets(dir: &Path) -> Vec<u64> {
    read(&dir.join("sweep.csv"))
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect()
}

#[test]
fn merged_shards_equal_one_run() {
    let Some(fmu) = fmu("merged_shards_equal_one_run") else {
        return;
    };
    let fmu = fmu.to_str().unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let dir = |name: &str| tmp.path().join(name).to_str().unwrap().to_owned();
    let (whole, s1, s2, s3, merged) =
        (dir("whole"), dir("s1"), dir("s2"), dir("s3"), dir("merged"));
    ok(&sweep_args(fmu, &whole, &["--jobs", "2"]));
    ok(&sweep_args(fmu, &s1, &["--shard", "1/3", "--jobs", "1"]));
    ok(&sweep_args(fmu, &s2, &["--shard", "2/3", "--jobs", "2"]));
    ok(&sweep_args(fmu, &s3, &["--shard", "3/3"]));
    assert_eq!(sets(Path::new(&whole)), (0..10).collect::<Vec<_>>());
    assert_eq!(sets(Path::new(&s1)), [0, 3, 6, 9]);
    assert_eq!(sets(Path::new(&s2)), [1, 4, 7]);
    assert_eq!(sets(Path::new(&s3)), [2, 5, 8]);
    ok(&["sweep-merge", &s3, &s1, &s2, "--out", &merged]);
    for file in ["sweep.csv", "sweep.json"] {
        let (a, b) = (Path::new(&whole).join(file), Path::new(&merged).join(file));
        assert_eq!(read(&a), read(&b), "{file} differs");
    }
    assert!(Path::new(&merged).join("sweep.png").is_file());
    // The friction level reaches the plant: a larger Coulomb level on joint 1 gives a
    // larger first-trial error (same controller, λ = 2: sets 0, 2, 4, 6, 8).
    let first: Vec<f64> = read(&Path::new(&whole).join("sweep.csv"))
        .lines()
        .skip(1)
        .step_by(2)
        .map(|l| l.split(',').nth(3).unwrap().parse().unwrap())
        .collect();
    assert!(first.windows(2).all(|w| w[1] > w[0]), "{first:?}");

    let err = fails(&["sweep-merge", &s1, &s2, "--out", &merged]);
    assert!(err.contains("shard(s) 3/3 missing"), "{err}");
    let err = fails(&["sweep-merge", &s1, &s1, &s2, &s3, "--out", &merged]);
    assert!(err.contains("shard 1/3 is given twice"), "{err}");
    let other = dir("other");
    ok(&sweep_args(
        fmu,
        &other,
        &["--shard", "3/3", "--converged-ratio", "0.01"],
    ));
    let err = fails(&["sweep-merge", &s1, &s2, &other, "--out", &merged]);
    assert!(
        err.contains("is from another sweep") && err.contains("other"),
        "{err}"
    );
    // A shard whose table lost a row is refused, naming the file.
    let csv = Path::new(&s2).join("sweep.csv");
    let text = read(&csv);
    let truncated: Vec<&str> = text.lines().take(3).collect();
    std::fs::write(&csv, truncated.join("\n") + "\n").unwrap();
    let err = fails(&["sweep-merge", &s1, &s2, &s3, "--out", &merged]);
    assert!(
        err.contains("s2/sweep.csv") && err.contains("holds 2 sets"),
        "{err}"
    );
}

#[test]
fn bad_specifications_name_the_problem() {
    let Some(fmu) = fmu("bad_specifications_name_the_problem") else {
        return;
    };
    let fmu = fmu.to_str().unwrap();
    let out = tempfile::tempdir().unwrap();
    let out = out.path().to_str().unwrap();
    for (args, wanted) in [
        (
            vec!["--param", "m1=1..0:3"],
            vec!["m1=1..0:3", "LO = 1 must be below HI = 0"],
        ),
        (vec!["--param", "foo=1,2"], vec!["foo=1,2", "foo"]),
        (vec!["--param", "m1=1..2:0"], vec!["m1=1..2:0", "N = 0"]),
        (
            vec!["--param", "m1=5..7", "--samples", "0"],
            vec!["--samples", "0"],
        ),
        (
            vec!["--param", "m1=5..7"],
            vec!["m1=5..7", "needs a point count"],
        ),
        (
            vec!["--param", "m1=5..7:3", "--samples", "4"],
            vec!["m1=5..7:3", "with --samples"],
        ),
        (
            vec!["--param", "ilc.kp3=1"],
            vec!["ilc.kp3", "joint 3 does not exist"],
        ),
        (
            vec!["--param", "ilc.gain=1"],
            vec![
                "unknown controller parameter `ilc.gain`",
                "ilc.learning_gain",
            ],
        ),
        (
            vec!["--param", "friction_model=1"],
            vec!["friction_model", "not a Real"],
        ),
        (
            vec!["--param", "tau1=1,2"],
            vec!["`tau1` is an input the controller sets at every communication point"],
        ),
        (
            vec!["--param", "m1=6", "--param", "m1=7"],
            vec!["`m1` is swept twice"],
        ),
        (vec!["--shard", "3/2"], vec!["--shard", "3/2"]),
        (vec!["--jobs", "0"], vec!["--jobs", "0"]),
        (vec!["--step", "0.0007"], vec!["--step 0.0007"]),
        (
            vec!["--law", "pid"],
            vec!["--law pid", "unknown learning law `pid` (known: pd, p, d"],
        ),
        (
            vec!["--law-param", "gamma=0.5"],
            vec!["`pd` has no parameter `gamma` (it takes: none)"],
        ),
    ] {
        let mut full = vec!["sweep", "--fmu", fmu, "--trials", "1", "--out", out];
        full.extend(args.iter().copied());
        let err = fails(&full);
        for w in &wanted {
            assert!(err.contains(w), "{args:?}: `{err}` lacks `{w}`");
        }
    }
    let err = fails(&["sweep", "--fmu", "/nonexistent/x.fmu", "--out", out]);
    assert!(err.contains("/nonexistent/x.fmu"), "{err}");
}

/// The cells of column `name` of a sweep.csv.
fn column(dir: &Path, name: &str) -> Vec<String> {
    let text = read(&dir.join("sweep.csv"));
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let c = header.iter().position(|h| *h == name).unwrap();
    lines
        .map(|l| l.split(',').nth(c).unwrap().to_owned())
        .collect()
}

/// Replaces cell `column` (0-based) of line `line` (1-based, the header is line 1) of
/// `dir/sweep.csv`; returns the original text.
fn edit_cell(dir: &Path, line: usize, column: usize, value: &str) -> String {
    let path = dir.join("sweep.csv");
    let text = read(&path);
    let edited: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i + 1 != line {
                return l.to_owned();
            }
            let mut cells: Vec<&str> = l.split(',').collect();
            cells[column] = value;
            cells.join(",")
        })
        .collect();
    std::fs::write(&path, edited.join("\n") + "\n").unwrap();
    text
}

#[test]
fn merge_refuses_rows_that_contradict_the_spec() {
    let Some(fmu) = fmu("merge_refuses_rows_that_contradict_the_spec") else {
        return;
    };
    let fmu = fmu.to_str().unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let dir = |name: &str| tmp.path().join(name).to_str().unwrap().to_owned();
    let (s1, s2, merged) = (dir("s1"), dir("s2"), dir("merged"));
    // Sets 0 and 1 (m1 = -1) fail: their rows have empty metrics and a reason, and merge.
    for (shard, out) in [("1/2", &s1), ("2/2", &s2)] {
        ok(&[
            "sweep",
            "--fmu",
            fmu,
            "--trials",
            "2",
            "--param",
            "m1=-1,4.5",
            "--param",
            "ilc.lambda=2,3",
            "--shard",
            shard,
            "--out",
            out,
        ]);
    }
    ok(&["sweep-merge", &s1, &s2, "--out", &merged]);
    let failures = column(Path::new(&merged), "failure");
    assert!(
        !failures[0].is_empty() && !failures[1].is_empty(),
        "{failures:?}"
    );
    assert!(
        failures[2].is_empty() && failures[3].is_empty(),
        "{failures:?}"
    );

    // s2 holds sets 1 and 3; set 3 (line 3) has m1 = 4.5, λ = 3.
    let s2_path = Path::new(&s2);
    for (column, value, want) in [
        (
            1,
            "99",
            "line 3: m1 `99` is not the value of set 3 in sweep.json, 4.5",
        ),
        (
            2,
            "2",
            "line 3: ilc.lambda `2` is not the value of set 3 in sweep.json, 3.0",
        ),
        (
            5,
            "NaN",
            "line 3: error_l1_final `NaN` is not a finite number",
        ),
        (6, "nan", "line 3: reduction `nan` is not a finite number"),
        (3, "0.2x", "line 3: error_l1_trial1 `0.2x` is not a number"),
    ] {
        let original = edit_cell(s2_path, 3, column, value);
        let err = fails(&["sweep-merge", &s1, &s2, "--out", &merged]);
        assert!(err.contains("s2/sweep.csv") && err.contains(want), "{err}");
        std::fs::write(s2_path.join("sweep.csv"), original).unwrap();
    }
    ok(&["sweep-merge", &s1, &s2, "--out", &merged]);
}

/// Runs `cosim args`, killing it and failing the test if it takes longer than `limit`;
/// returns its output.
fn within(limit: Duration, args: &[&str]) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_cosim"));
    command.args(args);
    crate::cosim_cli::within(limit, &mut command).0
}

#[test]
fn a_huge_jobs_runs_one_worker_per_set_with_the_same_results() {
    let Some(fmu) = fmu("a_huge_jobs_runs_one_worker_per_set_with_the_same_results") else {
        return;
    };
    let fmu = fmu.to_str().unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let dir = |name: &str| tmp.path().join(name).to_str().unwrap().to_owned();
    let (one, huge) = (dir("one"), dir("huge"));
    let sweep = ["sweep", "--fmu", fmu, "--trials", "2", "--param", "m1=5,6"];
    let huge_args = [&sweep[..], &["--jobs", "100000", "--out", &huge]].concat();
    let out = within(Duration::from_secs(60), &huge_args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("on 2 workers"), "{stderr}");
    ok(&[&sweep[..], &["--jobs", "1", "--out", &one]].concat());
    for file in ["sweep.csv", "sweep.json"] {
        let (a, b) = (Path::new(&one).join(file), Path::new(&huge).join(file));
        assert_eq!(read(&a), read(&b), "{file} differs");
    }
}

#[test]
fn a_bad_out_fails_before_any_set_runs() {
    let Some(fmu) = fmu("a_bad_out_fails_before_any_set_runs") else {
        return;
    };
    let fmu = fmu.to_str().unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("afile");
    std::fs::write(&file, "x\n").unwrap();
    let under = file.join("sub");
    for (out, want) in [
        (&file, "exists and is not a directory"),
        (&under, "cannot create the results directory"),
    ] {
        let out_arg = out.to_str().unwrap();
        let err = fails(&[
            "sweep", "--fmu", fmu, "--trials", "2", "--param", "m1=5,6", "--out", out_arg,
        ]);
        assert!(err.contains(out_arg) && err.contains(want), "{err}");
        assert!(!err.contains("sweep: ran"), "the sets ran first: {err}");
    }
    assert_eq!(read(&file), "x\n");
}

#[test]
fn a_list_under_samples_draws_its_values_with_the_seeded_generator() {
    let Some(fmu) = fmu("a_list_under_samples_draws_its_values_with_the_seeded_generator") else {
        return;
    };
    let fmu = fmu.to_str().unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let samples = 12u64;
    // 12 sets, 1 trial each, of a value list and a range; returns the directory.
    let run = |name: &str, seed: &str, jobs: &str| {
        let out = tmp.path().join(name);
        let list = [
            "--param",
            "m1=4.5,5.5",
            "--param",
            "m2=1..2",
            "--samples",
            "12",
        ];
        let rest = [
            "--seed",
            seed,
            "--jobs",
            jobs,
            "--out",
            out.to_str().unwrap(),
        ];
        ok(&[&["sweep", "--fmu", fmu, "--trials", "1"][..], &list, &rest].concat());
        out
    };
    let one = run("one", "1", "1");
    let three = run("three", "1", "3");
    assert_eq!(read(&one.join("sweep.csv")), read(&three.join("sweep.csv")));
    // Set i draws m1 from output 2i of SplitMix64 seeded with 1 (m2 from output 2i + 1):
    // the value at ⌊u·2⌋ of the list.
    let rng = param_sweep::SplitMix64::new(1);
    let expected: Vec<String> = (0..samples)
        .map(|i| ["4.5", "5.5"][(rng.nth_unit(2 * i) * 2.0) as usize].to_owned())
        .collect();
    let m1 = column(&one, "m1");
    assert_eq!(m1, expected);
    assert!(
        m1.contains(&"4.5".into()) && m1.contains(&"5.5".into()),
        "{m1:?}"
    );
    let m2 = column(&one, "m2");
    assert!(m2
        .iter()
        .all(|v| (1.0..2.0).contains(&v.parse::<f64>().unwrap())));
    // Another seed draws other sets.
    assert_ne!(column(&run("other", "2", "2"), "m2"), m2);
}

#[test]
fn a_sweep_whose_every_set_fails_is_an_error_with_the_reasons_written() {
    let Some(fmu) = fmu("a_sweep_whose_every_set_fails_is_an_error") else {
        return;
    };
    let fmu = fmu.to_str().unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("d");
    let out = out.to_str().unwrap();
    let sweep = |m1: &'static str| {
        vec![
            "sweep", "--fmu", fmu, "--trials", "1", "--param", m1, "--out", out,
        ]
    };
    ok(&sweep("m1=5,6"));
    assert!(Path::new(out).join("sweep.png").is_file());
    // Negative masses, which the plant refuses at initialization: no set can run.
    let stderr = fails(&sweep("m1=-1,-2"));
    assert!(
        stderr.contains("every set failed (set 0: ") && stderr.contains("m1 = -1"),
        "{stderr}"
    );
    assert_eq!(sets(Path::new(out)), [0, 1]);
    // The earlier sweep's plot does not stay beside the new table.
    assert!(!Path::new(out).join("sweep.png").exists());
}

#[test]
fn a_shard_count_edited_to_10_to_the_18_is_merged_without_sizing_anything_by_it() {
    let Some(fmu) = fmu("a_shard_count_edited_to_10_to_the_18") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let shard = tmp.path().join("s1");
    let merged = tmp.path().join("merged");
    let (shard, merged) = (shard.to_str().unwrap(), merged.to_str().unwrap());
    // One set: shard 1 of any N holds exactly set 0, so the edited manifest is consistent.
    ok(&[
        "sweep",
        "--fmu",
        fmu.to_str().unwrap(),
        "--param",
        "m1=6",
        "--trials",
        "1",
        "--out",
        shard,
    ]);
    let manifest = Path::new(shard).join("sweep.json");
    let text = read(&manifest);
    let edited = text.replace("\"count\": 1", "\"count\": 1000000000000000000");
    assert_ne!(edited, text);
    std::fs::write(&manifest, edited).unwrap();
    // It allocated a slot per shard (8 · 10^18 bytes: an abort).
    let err = fails(&["sweep-merge", shard, "--out", merged]);
    assert!(
        err.contains(
            "shard(s) 2/1000000000000000000, 3/1000000000000000000, 4/1000000000000000000"
        ) && err.contains("11/1000000000000000000, and 999999999999999989 more missing"),
        "{err}"
    );
}

#[test]
fn a_sweep_of_10_to_the_15_trials_runs_until_stopped() {
    let Some(fmu) = fmu("a_sweep_of_10_to_the_15_trials_runs_until_stopped") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    // It reserved room for every trial's error_l1 up front (8 · 10^15 bytes: an abort).
    let mut child = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args([
            "sweep",
            "--param",
            "m1=6",
            "--trials",
            "1000000000000000",
            "--fmu",
        ])
        .arg(&fmu)
        .arg("--out")
        .arg(&out)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    while !out.join("sweep.csv.partial").exists() {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "no sweep started"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    std::thread::sleep(Duration::from_millis(300));
    assert!(child.try_wait().unwrap().is_none(), "the sweep ended early");
    crate::ilc_resume::signal(&child, "-TERM");
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(130), "{stderr}");
}
