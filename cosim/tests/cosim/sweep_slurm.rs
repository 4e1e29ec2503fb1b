//! The sharded sweep on a real Slurm cluster, submitted as a user does it: the ±30 %
//! friction-robustness study of docs/sweep-study.md (Coulomb + viscous, fewer samples) as a
//! 4-task job array of `examples/slurm/sweep-task.sbatch` plus the dependent merge job,
//! through `examples/slurm/submit.sh`.
//!
//! - The merged table and manifest equal those of one `cosim sweep` process byte for byte
//!   (numbers are written in shortest round-trip form, so that is bit for bit), each array
//!   task K holds exactly the sets of shard K/4, and every set converged as the study found.
//! - A task cancelled mid-run (`scancel`, while it runs and before its table exists) leaves
//!   an empty shard directory and no unpacked FMU; the merge job is cancelled with it
//!   (`--kill-on-invalid-dep`); resubmitting that task alone (`submit.sh --tasks K`) and
//!   merging gives the same table again.
//! - With `--isolate` after `--` (each set's plant in a process of its own inside its task),
//!   a smaller array's merged table and manifest equal the in-process single process's, and
//!   a task whose FMU segfaults in one set completes with that set's failure.
//!
//! The cluster is whatever `SLURM_CONF` (or the default configuration) names:
//! `scripts/slurm/start-local-cluster.sh` starts one on this machine, and
//! `cargo xtask test --only slurm` starts one, runs these tests with `ILCOSIM_SLURM=1` and
//! stops it. Without a cluster that answers the tests are skipped with a printed reason,
//! unless `ILCOSIM_SLURM=1` is set: then they fail. They also need TwoLinkArm.fmu
//! (`ILCOSIM_FMU` or `target/fmu/TwoLinkArm.fmu`). Every wait is bounded.

use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::{Mutex, MutexGuard, OnceLock};
use std::time::{Duration, Instant};

/// Shards of the study, i.e. array tasks.
const SHARDS: u64 = 4;
/// Monte Carlo samples: 6 sets per task, a few seconds of work each, so that a task can be
/// caught running and the whole file runs in well under a minute on 2 cores.
const SAMPLES: u64 = 24;
/// Longest wait for a job (or a state) on the cluster.
const JOB_TIMEOUT: Duration = Duration::from_secs(240);
/// Longest wait for one client command (sinfo, squeue, ...).
const COMMAND_TIMEOUT: Duration = Duration::from_secs(30);

/// One test at a time on the cluster, so that the timing of one does not depend on the other.
static CLUSTER: Mutex<()> = Mutex::new(());

/// `cosim sweep` options of the study (docs/sweep-study.md) with `SAMPLES` samples.
fn study_options() -> Vec<String> {
    let mut options: Vec<String> = ["--friction", "coulomb-viscous"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    for param in ["joint1.fv", "joint1.fc", "joint2.fv", "joint2.fc"] {
        options.extend(["--param".into(), format!("{param}=±30%")]);
    }
    options.extend(
        [
            "--samples",
            &SAMPLES.to_string(),
            "--seed",
            "1",
            "--trials",
            "100",
        ]
        .map(String::from),
    );
    options
}

/// Whether the tests must run (`ILCOSIM_SLURM` set to anything but empty or 0).
fn required() -> bool {
    std::env::var("ILCOSIM_SLURM").is_ok_and(|v| !v.is_empty() && v != "0")
}

/// Skips (returns None, printing why) or, when [`required`], fails.
fn unavailable<T>(test: &str, why: &str) -> Option<T> {
    assert!(!required(), "ILCOSIM_SLURM is set, but {why}");
    println!("skipping {test}: {why}");
    None
}

/// What a test needs: the cluster to itself, the FMU and the cosim binary.
struct Setup {
    _cluster: MutexGuard<'static, ()>,
    fmu: PathBuf,
}

fn setup(test: &str) -> Option<Setup> {
    let fmu = test_support::artifacts::two_link_arm_path();
    if !fmu.is_file() {
        return unavailable(
            test,
            &format!(
                "{} does not exist (cargo xtask fmu, or set ILCOSIM_FMU)",
                fmu.display()
            ),
        );
    }
    let guard = CLUSTER.lock().unwrap_or_else(|e| e.into_inner());
    let states = match slurm("sinfo", &["-h", "-o", "%T"]) {
        Ok(states) => states,
        Err(why) => {
            return unavailable(
                test,
                &format!(
                    "no Slurm cluster answers ({why}); start one with \
                     scripts/slurm/start-local-cluster.sh and export the SLURM_CONF it prints, \
                     or run cargo xtask test --only slurm"
                ),
            )
        }
    };
    let usable = ["idle", "mixed", "allocated"];
    if !states
        .lines()
        .any(|s| usable.contains(&s.trim().trim_end_matches('*')))
    {
        return unavailable(
            test,
            &format!(
                "the Slurm cluster has no node up (sinfo: {})",
                states.trim()
            ),
        );
    }
    let fmu = std::fs::canonicalize(&fmu).unwrap();
    Some(Setup {
        _cluster: guard,
        fmu,
    })
}

/// Runs a Slurm client command with a bounded wait; its stdout, or why it failed.
fn slurm(program: &str, args: &[&str]) -> Result<String, String> {
    run_bounded(Command::new(program).args(args))
}

fn run_bounded(cmd: &mut Command) -> Result<String, String> {
    let line = format!("{cmd:?}");
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot run {line}: {e}"))?;
    let deadline = Instant::now() + COMMAND_TIMEOUT;
    let status = loop {
        if let Some(status) = child.try_wait().map_err(|e| e.to_string())? {
            break status;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("{line} did not end within {COMMAND_TIMEOUT:?}"));
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut stdout = String::new();
    let mut stderr = String::new();
    child
        .stdout
        .take()
        .unwrap()
        .read_to_string(&mut stdout)
        .unwrap();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut stderr)
        .unwrap();
    if status.success() {
        Ok(stdout)
    } else {
        Err(format!("{line} failed ({status}): {}", stderr.trim()))
    }
}

/// Polls `probe` every 100 ms until it gives a value, for at most [`JOB_TIMEOUT`].
fn wait_for<T>(what: &str, mut probe: impl FnMut() -> Option<T>) -> T {
    let deadline = Instant::now() + JOB_TIMEOUT;
    loop {
        if let Some(value) = probe() {
            return value;
        }
        assert!(
            Instant::now() < deadline,
            "gave up after {JOB_TIMEOUT:?} waiting for {what}"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// Waits until none of `jobs` is pending, running or completing.
fn wait_until_gone(jobs: &[&str]) {
    let list = jobs.join(",");
    wait_for(&format!("jobs {list} to end"), || {
        let queued = slurm("squeue", &["-h", "-j", &list, "-o", "%i %T"]).unwrap();
        queued.trim().is_empty().then_some(())
    });
}

/// The final state of each record of `job` (an array gives one per task), by task id
/// (`None` for a job that is no array), from `scontrol show job`.
fn states(job: &str) -> BTreeMap<Option<u64>, (String, String)> {
    let text = slurm("scontrol", &["-o", "show", "job", job]).unwrap();
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|line| {
            let field = |name: &str| {
                line.split_whitespace()
                    .find_map(|w| w.strip_prefix(name)?.strip_prefix('='))
                    .map(str::to_owned)
            };
            let task = field("ArrayTaskId").map(|t| t.parse().unwrap());
            let state = field("JobState").unwrap_or_default();
            let exit = field("ExitCode").unwrap_or_default();
            (task, (state, exit))
        })
        .collect()
}

/// Submits the study with `submit.sh` (extra arguments `extra`, e.g. `--tasks 2`) into
/// `out`; returns the ids of the array job and the merge job.
fn submit(setup: &Setup, out: &Path, tmp: &Path, extra: &[&str]) -> (String, String) {
    let shards = ["--shards".to_owned(), SHARDS.to_string()];
    let submit: Vec<&str> = shards
        .iter()
        .map(String::as_str)
        .chain(extra.iter().copied())
        .collect();
    submit_sweep(&setup.fmu, out, tmp, &submit, &study_options())
}

/// Submits `cosim sweep --fmu FMU OPTIONS` with `submit.sh EXTRA` into `out`; returns the ids
/// of the array job and the merge job.
fn submit_sweep(
    fmu: &Path,
    out: &Path,
    tmp: &Path,
    extra: &[&str],
    options: &[String],
) -> (String, String) {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/slurm/submit.sh");
    let mut cmd = Command::new(script);
    cmd.arg("--fmu")
        .arg(fmu)
        .arg("--out")
        .arg(out)
        .args(extra)
        .arg("--")
        .args(options)
        .env("COSIM", env!("CARGO_BIN_EXE_cosim"))
        .env("TMPDIR", tmp);
    let printed = run_bounded(&mut cmd).unwrap();
    let id = |label: &str| {
        printed
            .lines()
            .find_map(|l| l.strip_prefix(label))
            .and_then(|rest| rest.split(':').next())
            .unwrap_or_else(|| panic!("submit.sh printed no `{label}` line: {printed}"))
            .to_owned()
    };
    (id("array job "), id("merge job "))
}

/// A fresh directory `name` under cargo's scratch directory for integration tests (inside
/// the target directory, which the jobs on this machine see too). A test removes its own
/// when it passes and leaves it, logs included, when it fails.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("sweep_slurm")
        .join(name);
    if dir.exists() {
        std::fs::remove_dir_all(&dir).unwrap();
    }
    std::fs::create_dir_all(dir.join("tmp")).unwrap();
    dir
}

/// `cosim sweep --fmu FMU OPTIONS --out OUT` in this process's TMPDIR, which must succeed.
fn single_process(fmu: &Path, options: &[String], out: &Path) {
    let run = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .arg("sweep")
        .arg("--fmu")
        .arg(fmu)
        .args(options)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "cosim sweep: {}",
        String::from_utf8_lossy(&run.stderr)
    );
}

/// The single-process run of the study (all cores), made once per test binary.
fn reference(setup: &Setup) -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = scratch("single-process").join("whole");
        let started = Instant::now();
        single_process(&setup.fmu, &study_options(), &dir);
        println!(
            "single process: {SAMPLES} sets in {:.1} s",
            started.elapsed().as_secs_f64()
        );
        dir
    })
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Every file of a directory tree, as paths relative to it.
fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let mut stack = vec![dir.to_owned()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path.clone());
            }
            found.push(path.strip_prefix(dir).unwrap().to_owned());
        }
    }
    found
}

/// The merged table and manifest equal the single-process run's, and every set converged
/// (the study's finding at ±30 %: reduction error_l1(100)/error_l1(1) about 7.4e-4).
fn assert_merged_equals_reference(out: &Path, whole: &Path) {
    for file in ["sweep.csv", "sweep.json"] {
        assert_eq!(
            read(&out.join("merged").join(file)),
            read(&whole.join(file)),
            "merged {file} differs from the single-process run's"
        );
    }
    assert!(out.join("merged/sweep.png").is_file());
    let table = read(&whole.join("sweep.csv"));
    let header: Vec<&str> = table.lines().next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (reduction, converged) = (column("reduction"), column("converged"));
    let rows: Vec<Vec<&str>> = table
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len() as u64, SAMPLES);
    for row in &rows {
        let r: f64 = row[reduction].parse().unwrap();
        assert!(r > 5e-4 && r < 1e-3 && row[converged] == "true", "{row:?}");
    }
}

/// The set indices in a shard's table.
fn sets(dir: &Path) -> Vec<u64> {
    read(&dir.join("sweep.csv"))
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect()
}

/// Every job log under `out/logs`, for failure messages.
fn logs(out: &Path) -> String {
    let mut text = String::new();
    for name in files_under(&out.join("logs")) {
        let path = out.join("logs").join(name);
        text += &format!("--- {}\n{}", path.display(), read(&path));
    }
    text
}

/// Checks that the tasks `tasks` of `array` ended in `state` (and, for COMPLETED, with exit
/// code 0:0).
fn assert_tasks(array: &str, tasks: &[u64], state: &str, out: &Path) {
    let found = states(array);
    for k in tasks {
        let (s, e) = found
            .get(&Some(*k))
            .unwrap_or_else(|| panic!("no record of task {array}_{k}: {found:?}"));
        assert!(
            s == state && (state != "COMPLETED" || e == "0:0"),
            "task {array}_{k}: {s} (exit code {e}), expected {state}\n{}",
            logs(out)
        );
    }
}

/// The state of the job `job` (no array).
fn state(job: &str) -> String {
    states(job)
        .remove(&None)
        .map(|(s, _)| s)
        .unwrap_or_default()
}

/// The modification times of the tables of shards `ks` under `out`.
fn table_times(out: &Path, ks: &[u64]) -> Vec<std::time::SystemTime> {
    ks.iter()
        .map(|k| {
            let path = out.join(format!("shard-{k}-of-{SHARDS}/sweep.csv"));
            std::fs::metadata(path).unwrap().modified().unwrap()
        })
        .collect()
}

#[test]
fn slurm_array_of_four_shards_merges_to_the_single_process_table() {
    let Some(setup) = setup("slurm_array_of_four_shards_merges_to_the_single_process_table") else {
        return;
    };
    let whole = reference(&setup);
    let dir = scratch("array");
    let (out, tmp) = (dir.join("study"), dir.join("tmp"));
    let started = Instant::now();
    let (array, merge) = submit(&setup, &out, &tmp, &[]);
    wait_until_gone(&[&array, &merge]);
    println!(
        "4-task array and merge: {:.1} s from submission to the merged table",
        started.elapsed().as_secs_f64()
    );
    assert_tasks(&array, &[1, 2, 3, 4], "COMPLETED", &out);
    assert_eq!(state(&merge), "COMPLETED", "merge job\n{}", logs(&out));
    for k in 1..=SHARDS {
        let expected: Vec<u64> = (k - 1..SAMPLES).step_by(SHARDS as usize).collect();
        assert_eq!(
            sets(&out.join(format!("shard-{k}-of-{SHARDS}"))),
            expected,
            "array task {k} runs shard {k}/{SHARDS}"
        );
    }
    assert_merged_equals_reference(&out, whole);
    assert!(files_under(&tmp).is_empty(), "{:?}", files_under(&tmp));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn slurm_task_cancelled_mid_run_and_resubmitted_alone_gives_the_same_table() {
    let Some(setup) =
        setup("slurm_task_cancelled_mid_run_and_resubmitted_alone_gives_the_same_table")
    else {
        return;
    };
    let whole = reference(&setup);
    let dir = scratch("cancelled");
    let (out, tmp) = (dir.join("study"), dir.join("tmp"));
    let (array, merge) = submit(&setup, &out, &tmp, &[]);
    let victim = 2;
    let task = format!("{array}_{victim}");
    let shard = out.join(format!("shard-{victim}-of-{SHARDS}"));
    let log = out.join(format!("logs/cosim-sweep-{array}_{victim}.out"));
    // Mid-run: Slurm says it runs and cosim has started on its sets (its first line), and
    // its table is not written yet.
    wait_for(&format!("task {task} to run its sets"), || {
        let state = slurm("squeue", &["-h", "-j", &task, "-o", "%T"]).unwrap();
        let started = std::fs::read_to_string(&log)
            .is_ok_and(|text| text.contains(&format!("sets (shard {victim}/{SHARDS})")));
        (state.trim() == "RUNNING" && started).then_some(())
    });
    assert!(
        !shard.join("sweep.csv").exists(),
        "task {task} already finished"
    );
    slurm("scancel", &[&task]).unwrap();
    wait_until_gone(&[&array, &merge]);
    println!("log of the cancelled task {task}:\n{}", read(&log));
    assert_tasks(&array, &[victim], "CANCELLED", &out);
    assert_tasks(&array, &[1, 3, 4], "COMPLETED", &out);
    assert_eq!(
        state(&merge),
        "CANCELLED",
        "the merge job needs every task to succeed"
    );
    assert!(!out.join("merged").exists());
    // What the cancelled task completed is in sweep.csv.partial (no table the merge could
    // take for the shard's): the header and a row per completed set of shard 2.
    assert_eq!(
        files_under(&shard),
        [PathBuf::from("sweep.csv.partial")],
        "a cancelled task leaves only the rows of the sets it completed"
    );
    let partial = read(&shard.join("sweep.csv.partial"));
    assert!(partial.starts_with("set,"), "{partial}");
    for set in column(&partial, "set") {
        let set: u64 = set.parse().unwrap();
        assert_eq!(set % SHARDS, victim - 1, "{partial}");
    }
    assert!(
        files_under(&tmp).is_empty(),
        "the cancelled cosim left its unpacked FMU: {:?}",
        files_under(&tmp)
    );

    let others = [1, 3, 4];
    let before = table_times(&out, &others);
    let (again, merge) = submit(&setup, &out, &tmp, &["--tasks", &victim.to_string()]);
    wait_until_gone(&[&again, &merge]);
    assert_tasks(&again, &[victim], "COMPLETED", &out);
    assert_eq!(
        states(&again).len(),
        1,
        "only task {victim} was resubmitted"
    );
    assert_eq!(state(&merge), "COMPLETED", "merge job\n{}", logs(&out));
    assert_eq!(
        table_times(&out, &others),
        before,
        "the other shards are not rerun"
    );
    assert_merged_equals_reference(&out, whole);
    assert!(
        !shard.join("sweep.csv.partial").exists(),
        "the rerun task's complete table replaces the partial rows"
    );
    assert!(files_under(&tmp).is_empty(), "{:?}", files_under(&tmp));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The cells of column `name` of a sweep table, row by row.
fn column<'a>(table: &'a str, name: &str) -> Vec<&'a str> {
    let header: Vec<&str> = table.lines().next().unwrap().split(',').collect();
    let j = header.iter().position(|h| *h == name).unwrap();
    table
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(j).unwrap_or(""))
        .collect()
}

#[test]
fn slurm_isolated_array_equals_the_in_process_sweep_and_outlives_a_crashing_fmu() {
    let Some(setup) =
        setup("slurm_isolated_array_equals_the_in_process_sweep_and_outlives_a_crashing_fmu")
    else {
        return;
    };
    let dir = scratch("isolated");
    let tmp = dir.join("tmp");
    let strings = |options: &[&str]| options.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let two = ["--shards", "2"];
    // 1. TwoLinkArm, 4 sets of 5 trials, each set's plant in a process of its own inside
    //    its array task (`--isolate` after `--`, as any option of cosim sweep).
    let options = strings(&[
        "--friction",
        "coulomb-viscous",
        "--param",
        "joint1.fv=±30%",
        "--param",
        "joint1.fc=±30%",
        "--samples",
        "4",
        "--seed",
        "1",
        "--trials",
        "5",
    ]);
    let isolated: Vec<String> = options
        .iter()
        .cloned()
        .chain(strings(&["--isolate", "--call-timeout", "60"]))
        .collect();
    let arm_out = dir.join("arm");
    let started = Instant::now();
    let (arm_array, arm_merge) = submit_sweep(&setup.fmu, &arm_out, &tmp, &two, &isolated);
    // 2. The Stub arm (q'' = tau) that segfaults in fmi2DoStep past t = 0.1 in the instance
    //    with dq2_0 = 0.5 only: set 1. In process that kills the task; isolated it is that
    //    set's failure, and the task completes. Submitted as one task of sweep-task.sbatch
    //    alone (no merge job to wait for: its shard 1/1 is the whole sweep).
    let library = test_support::stub::compile_stub(&[
        "-DSTUB_CRASH_IN_DOSTEP=0.105",
        "-DSTUB_ONLY_IF_DQ2_0=0.5",
    ]);
    let stub = test_support::stub::stub_fmu_with(
        &dir,
        "Arm.fmu",
        &test_support::stub::stub_arm_description(),
        &library,
    );
    let stub_options = strings(&[
        "--friction",
        "normal",
        "--step",
        "0.01",
        "--trials",
        "2",
        "--param",
        "dq2_0=0,0.5,1,1.5",
        "--isolate",
    ]);
    let stub_out = dir.join("stub");
    let task = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/slurm/sweep-task.sbatch");
    std::fs::create_dir_all(stub_out.join("logs")).unwrap();
    let submitted = run_bounded(
        Command::new("sbatch")
            .args(["--parsable", "--array=1"])
            .arg(format!(
                "--export=ALL,COSIM={}",
                env!("CARGO_BIN_EXE_cosim")
            ))
            .arg(format!("--output={}/logs/%x-%A_%a.out", stub_out.display()))
            .arg(task)
            .arg("1")
            .arg(&stub_out)
            .arg(&stub)
            .args(&stub_options)
            .env("TMPDIR", &tmp),
    )
    .unwrap();
    let stub_array = submitted.trim().split(';').next().unwrap().to_owned();
    // The single process, in process, meanwhile.
    let whole = dir.join("whole");
    single_process(&setup.fmu, &options, &whole);
    wait_until_gone(&[&arm_array, &arm_merge, &stub_array]);
    println!(
        "an isolated array of 2 tasks and its merge, and one of 1 task: {:.1} s from \
         submission to the tables",
        started.elapsed().as_secs_f64()
    );
    assert_tasks(&arm_array, &[1, 2], "COMPLETED", &arm_out);
    assert_eq!(
        state(&arm_merge),
        "COMPLETED",
        "merge job\n{}",
        logs(&arm_out)
    );
    for file in ["sweep.csv", "sweep.json"] {
        assert_eq!(
            read(&arm_out.join("merged").join(file)),
            read(&whole.join(file)),
            "merged {file} of the isolated array differs from the in-process single process's"
        );
    }
    let table = read(&whole.join("sweep.csv"));
    assert_eq!(column(&table, "failure"), ["", "", "", ""], "{table}");

    assert_tasks(&stub_array, &[1], "COMPLETED", &stub_out);
    let shard = read(&stub_out.join("shard-1-of-1/sweep.csv"));
    let failures = column(&shard, "failure");
    assert!(
        failures[1].contains("Arm.fmu died in fmi2DoStep (t = 0.1)")
            && failures[1].contains("the isolated process of FMU")
            && failures[1].contains("killed by signal 11 (SIGSEGV)"),
        "{shard}"
    );
    assert_eq!(
        [failures[0], failures[2], failures[3]],
        ["", "", ""],
        "{shard}"
    );
    assert!(files_under(&tmp).is_empty(), "{:?}", files_under(&tmp));
    std::fs::remove_dir_all(&dir).unwrap();
}
