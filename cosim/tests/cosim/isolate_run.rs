//! `cosim run --isolate`: each component of a system runs in a child process of its own
//! (`cosim __fmu-worker run ARGS --component INDEX`). The result equals the in-process run's
//! byte for byte under both algorithms; a component that crashes or hangs is named with its
//! FMU, the function and the signal (or the timeout), and the rows computed so far are kept
//! in `--out`'s `.partial` file, with no process and no unpacked FMU left, as after a Ctrl-C.

use crate::cosim_cli::interrupt_group_when;
use crate::isolate_ilc::processes_mentioning;
use crate::system_fixtures::*;

use std::os::unix::process::ExitStatusExt;
use std::path::Path;
use std::process::{Command, Output};
use std::time::Duration;

use test_support::stub::{compile_stub, stub_description, stub_fmu_with, stub_library};

/// `cosim run SYSTEM --out OUT extra` in `dir` with TMPDIR `dir/tmp`, ended by the test (and
/// failed) if it runs longer than a minute.
fn run(system: &Path, dir: &Path, out: &str, extra: &[&str]) -> (Output, Duration) {
    let tmp = dir.join("tmp");
    std::fs::create_dir_all(&tmp).unwrap();
    let mut command = Command::new(env!("CARGO_BIN_EXE_cosim"));
    command
        .arg("run")
        .arg(system)
        .args(["--out", out])
        .args(extra)
        .current_dir(dir)
        .env("TMPDIR", &tmp);
    crate::cosim_cli::within(Duration::from_secs(60), &mut command)
}

/// Asserts exit status 0 and returns the bytes of `dir/out`.
fn result(dir: &Path, out: &str, (output, _): (Output, Duration)) -> Vec<u8> {
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "{stderr}");
    std::fs::read(dir.join(out)).unwrap()
}

#[test]
fn an_isolated_run_equals_the_in_process_run_byte_for_byte() {
    let Some(fmu) = two_link_arm(module_path!()) else {
        return;
    };
    let arm = std::fs::read(&fmu).unwrap();
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let two_arms = SystemDir::new(
        &String::from_utf8(example("SystemStructure.ssd")).unwrap(),
        &[
            ("arm_b.ssv", &example("arm_b.ssv")),
            ("resources/TwoLinkArm.fmu", &arm),
        ],
    );
    let dir = two_arms.dir.path();
    // Two arms, B driven by A's friction torques: Jacobi delays them by a step, Gauss-Seidel
    // does not, so the two algorithms give different results, each the same isolated.
    let mut by_algorithm = Vec::new();
    for algorithm in ["jacobi", "gauss-seidel"] {
        let args = ["--stop", "0.2", "--step", "1e-3", "--algorithm", algorithm];
        let in_process = result(dir, "in.csv", run(&two_arms.ssd(), dir, "in.csv", &args));
        let isolated: Vec<&str> = args.iter().copied().chain(["--isolate"]).collect();
        let iso = result(
            dir,
            "iso.csv",
            run(&two_arms.ssd(), dir, "iso.csv", &isolated),
        );
        assert_eq!(iso, in_process, "{algorithm}: the isolated result differs");
        let text = String::from_utf8(iso).unwrap();
        assert_eq!(text.lines().count(), 202, "header and t = 0 … 0.2");
        by_algorithm.push(text);
    }
    assert_ne!(by_algorithm[0], by_algorithm[1], "Jacobi's delay shows");
    // External inputs from a CSV, set on the isolated component.
    let driven = SystemDir::new(
        &std::fs::read_to_string(examples.join("driven_arm.ssd")).unwrap(),
        &[
            (
                "driven_arm.csv",
                &std::fs::read(examples.join("driven_arm.csv")).unwrap(),
            ),
            ("resources/TwoLinkArm.fmu", &arm),
        ],
    );
    let dir = driven.dir.path();
    let args = ["--input", "driven_arm.csv", "--stop", "0.6"];
    let in_process = result(dir, "in.csv", run(&driven.ssd(), dir, "in.csv", &args));
    let isolated: Vec<&str> = args.iter().copied().chain(["--isolate"]).collect();
    let iso = result(
        dir,
        "iso.csv",
        run(&driven.ssd(), dir, "iso.csv", &isolated),
    );
    assert_eq!(iso, in_process, "driven arm: the isolated result differs");
    // The arm stays put until t = 0.5 s (examples/README.md), then moves: the input reached it.
    let q1 = first_output(&iso);
    assert!(
        (q1[q1.len() - 1] - q1[0]).abs() > 1e-6,
        "q1 {} … {}",
        q1[0],
        q1[q1.len() - 1]
    );
    // A component its FMU refuses at initialization (B's m2 = 1e308 overflows the inertia)
    // fails with the same message isolated, reported from its worker.
    let ssv = String::from_utf8(example("arm_b.ssv"))
        .unwrap()
        .replace(r#"value="3.0" unit="kg""#, r#"value="1e308" unit="kg""#);
    let bad = SystemDir::new(
        &String::from_utf8(example("SystemStructure.ssd")).unwrap(),
        &[
            ("arm_b.ssv", ssv.as_bytes()),
            ("resources/TwoLinkArm.fmu", &arm),
        ],
    );
    let dir = bad.dir.path();
    let error = |extra: &[&str]| {
        let (output, _) = run(&bad.ssd(), dir, "out.csv", extra);
        let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
        assert_eq!(output.status.code(), Some(1), "{stderr}");
        let line = stderr
            .lines()
            .find(|l| l.starts_with("error: "))
            .unwrap_or("");
        line.to_owned()
    };
    let in_process = error(&[]);
    assert!(
        in_process.contains("component 'B' (")
            && in_process.contains("fmi2ExitInitializationMode failed")
            && in_process.contains("largest inertia term"),
        "{in_process}"
    );
    assert_eq!(error(&["--isolate"]), in_process);
}

/// The first column after `time` of a result CSV, row by row.
fn first_output(csv: &[u8]) -> Vec<f64> {
    std::str::from_utf8(csv)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect()
}

/// A → B: the sound Stub A (u bound to 2, so A.x = 2 t) drives B's input with A.x; B is the
/// Stub compiled with `defines`, as `dir/resources/b.fmu`. Returns the SSD.
pub(crate) fn stub_chain(dir: &Path, defines: &[&str]) -> std::path::PathBuf {
    stub_system(dir, &stub_description(), &compile_stub(defines))
}

/// [`stub_chain`] with both model descriptions `description` and B's library `library`.
fn stub_system(dir: &Path, description: &str, library: &[u8]) -> std::path::PathBuf {
    let connectors = [("x", "output"), ("u", "input")];
    let binding = inline_binding("", &parameter("u", "Real", "2", None));
    let text = ssd(
        &format!(
            "<ssd:Elements>{}{}</ssd:Elements><ssd:Connections>{}</ssd:Connections>",
            component(
                "A",
                "resources/a.fmu",
                &connectors,
                &format!("<ssd:ParameterBindings>{binding}</ssd:ParameterBindings>")
            ),
            component("B", "resources/b.fmu", &connectors, ""),
            connection("A", "x", "B", "u"),
        ),
        "",
    );
    let resources = dir.join("resources");
    std::fs::create_dir_all(&resources).unwrap();
    stub_fmu_with(&resources, "a.fmu", description, stub_library());
    stub_fmu_with(&resources, "b.fmu", description, library);
    std::fs::write(dir.join("system.ssd"), text).unwrap();
    dir.join("system.ssd")
}

/// Asserts that `out.csv.partial` holds the header and the rows t = 0 … 0.05 (A.x = 2 t),
/// that `out.csv` does not exist, that TMPDIR is empty and that no worker of `dir` runs.
fn assert_rows_kept_and_cleaned_up(dir: &Path) {
    let partial = std::fs::read_to_string(dir.join("out.csv.partial")).unwrap();
    let lines: Vec<&str> = partial.lines().collect();
    assert_eq!(lines.len(), 7, "header and t = 0 … 0.05: {partial}");
    let last: Vec<f64> = lines[6].split(',').map(|c| c.parse().unwrap()).collect();
    assert!(
        (last[0] - 0.05).abs() < 1e-12 && (last[1] - 0.1).abs() < 1e-12,
        "{partial}"
    );
    assert!(!dir.join("out.csv").exists());
    let left: Vec<_> = std::fs::read_dir(dir.join("tmp")).unwrap().collect();
    assert!(left.is_empty(), "left in TMPDIR: {left:?}");
    let workers = processes_mentioning(&dir.display().to_string());
    assert!(workers.is_empty(), "workers left: {workers:?}");
}

#[test]
fn a_segfaulting_component_is_named_and_the_rows_are_kept() {
    let dir = tempfile::tempdir().unwrap();
    let system = stub_chain(dir.path(), &["-DSTUB_CRASH_IN_DOSTEP=0.055"]);
    let args = ["--stop", "0.1", "--step", "0.01"];
    // In process the crash is cosim's own; the rows reached the partial file all the same.
    let (output, _) = run(&system, dir.path(), "out.csv", &args);
    assert_eq!(
        output.status.signal(),
        Some(11),
        "cosim died by the FMU's SIGSEGV"
    );
    assert_eq!(
        std::fs::read_to_string(dir.path().join("out.csv.partial"))
            .unwrap()
            .lines()
            .count(),
        7
    );
    for entry in std::fs::read_dir(dir.path().join("tmp")).unwrap() {
        std::fs::remove_dir_all(entry.unwrap().path()).unwrap();
    }
    let isolated: Vec<&str> = args.iter().copied().chain(["--isolate"]).collect();
    let (output, _) = run(&system, dir.path(), "out.csv", &isolated);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("the rows computed so far are in out.csv.partial")
            && stderr.contains("component 'B' failed in get at t = 0.06")
            && stderr.contains("the isolated process of FMU")
            && stderr.contains("b.fmu died in fmi2DoStep (t = 0.05")
            && stderr.contains("killed by signal 11 (SIGSEGV)"),
        "{stderr}"
    );
    assert_rows_kept_and_cleaned_up(dir.path());
}

#[test]
fn a_hanging_component_is_ended_by_the_call_timeout() {
    let dir = tempfile::tempdir().unwrap();
    let system = stub_chain(dir.path(), &["-DSTUB_HANG_IN_DOSTEP=0.055"]);
    let args = [
        "--stop",
        "0.1",
        "--step",
        "0.01",
        "--algorithm",
        "gauss-seidel",
    ];
    let isolated: Vec<&str> = args
        .iter()
        .copied()
        .chain(["--isolate", "--call-timeout", "0.5"])
        .collect();
    let (output, elapsed) = run(&system, dir.path(), "out.csv", &isolated);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("component 'B' failed in")
            && stderr.contains("b.fmu: fmi2DoStep (t = 0.05) exceeded --call-timeout 0.5 s"),
        "{stderr}"
    );
    assert!(
        elapsed >= Duration::from_millis(500) && elapsed < Duration::from_secs(20),
        "{elapsed:?}"
    );
    assert_rows_kept_and_cleaned_up(dir.path());
}

#[test]
fn ctrl_c_to_the_process_group_ends_an_isolated_run_keeping_the_rows() {
    let dir = tempfile::tempdir().unwrap();
    let system = stub_chain(dir.path(), &[]);
    let tmp = dir.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    // As a terminal's Ctrl-C does, the signal goes to cosim's whole process group; the
    // workers, in groups of their own, do not get it: cosim ends them and exits 130.
    let partial = dir.path().join("out.csv.partial");
    let rows = || std::fs::read_to_string(&partial).map_or(0, |s| s.lines().count());
    let output = interrupt_group_when(
        Command::new(env!("CARGO_BIN_EXE_cosim"))
            .arg("run")
            .arg(&system)
            .args([
                "--stop",
                "50000",
                "--step",
                "0.01",
                "--isolate",
                "--out",
                "out.csv",
            ])
            .current_dir(dir.path())
            .env("TMPDIR", &tmp),
        || rows() >= 100,
        Duration::from_secs(60),
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(130), "{stderr}");
    assert!(rows() >= 100, "the rows computed stay in out.csv.partial");
    assert!(!dir.path().join("out.csv").exists());
    let left: Vec<_> = std::fs::read_dir(&tmp).unwrap().collect();
    assert!(left.is_empty(), "left in TMPDIR: {left:?}");
    // The workers die with their master (PR_SET_PDEATHSIG), a moment after it.
    let ended = std::time::Instant::now();
    let mut workers = processes_mentioning(&dir.path().display().to_string());
    while !workers.is_empty() && ended.elapsed() < Duration::from_secs(5) {
        std::thread::sleep(Duration::from_millis(10));
        workers = processes_mentioning(&dir.path().display().to_string());
    }
    assert!(workers.is_empty(), "workers left: {workers:?}");
}

#[test]
fn the_ilc_system_example_runs_isolated_as_in_process() {
    use test_support::artifacts::{controller_fmu_or_skip, fmu_or_skip};
    let (Some(arm), Some(controller)) = (
        fmu_or_skip(module_path!()),
        controller_fmu_or_skip(module_path!()),
    ) else {
        return;
    };
    // Two different FMUs in a closed loop: the controller's torques feed straight through
    // from the plant's q, q̇ under Gauss-Seidel, a step late under Jacobi.
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let system = SystemDir::new(
        &std::fs::read_to_string(examples.join("ilc_system.ssd")).unwrap(),
        &[
            ("resources/TwoLinkArm.fmu", &std::fs::read(arm).unwrap()),
            (
                "resources/IlcController.fmu",
                &std::fs::read(controller).unwrap(),
            ),
        ],
    );
    let dir = system.dir.path();
    for algorithm in ["gauss-seidel", "jacobi"] {
        let args = ["--stop", "0.2", "--algorithm", algorithm];
        let in_process = result(dir, "in.csv", run(&system.ssd(), dir, "in.csv", &args));
        let isolated: Vec<&str> = args.iter().copied().chain(["--isolate"]).collect();
        let iso = result(
            dir,
            "iso.csv",
            run(&system.ssd(), dir, "iso.csv", &isolated),
        );
        assert_eq!(iso, in_process, "{algorithm}: the isolated result differs");
        assert!(String::from_utf8(iso).unwrap().lines().count() > 2);
    }
}

/// Writes `text` into the named pipe `fifo` (created here) from a thread of its own, once a
/// reader opens it; a second reader finds no writer and waits.
fn serve_once_through_fifo(fifo: &Path, text: String) {
    let name = std::ffi::CString::new(fifo.as_os_str().as_encoded_bytes()).unwrap();
    // SAFETY: mkfifo with a NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(name.as_ptr(), 0o600) }, 0, "mkfifo");
    let fifo = fifo.to_owned();
    std::thread::spawn(move || {
        use std::io::Write;
        let mut pipe = std::fs::OpenOptions::new().write(true).open(fifo).unwrap();
        pipe.write_all(text.as_bytes()).unwrap();
    });
}

#[test]
fn an_isolated_run_takes_its_input_from_a_fifo_as_in_process_from_the_file() {
    let Some(fmu) = two_link_arm(module_path!()) else {
        return;
    };
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let csv = std::fs::read_to_string(examples.join("driven_arm.csv")).unwrap();
    let driven = SystemDir::new(
        &std::fs::read_to_string(examples.join("driven_arm.ssd")).unwrap(),
        &[
            ("driven_arm.csv", csv.as_bytes()),
            ("resources/TwoLinkArm.fmu", &std::fs::read(&fmu).unwrap()),
        ],
    );
    let dir = driven.dir.path();
    let args = ["--stop", "0.6"];
    let file: Vec<&str> = args
        .iter()
        .copied()
        .chain(["--input", "driven_arm.csv"])
        .collect();
    let in_process = result(dir, "in.csv", run(&driven.ssd(), dir, "in.csv", &file));
    // `--input <(cat driven_arm.csv)` as a named pipe: the master reads it, the worker gets
    // the text from the master. A worker that opened the pipe again would wait for a writer
    // that never comes, until --call-timeout ended its set-up (before: `input file …, line
    // 1: the file is empty (no header)` for a process substitution).
    serve_once_through_fifo(&dir.join("input.fifo"), csv);
    let fifo: Vec<&str> = args
        .iter()
        .copied()
        .chain(["--input", "input.fifo", "--isolate", "--call-timeout", "20"])
        .collect();
    let iso = result(dir, "iso.csv", run(&driven.ssd(), dir, "iso.csv", &fifo));
    assert_eq!(iso, in_process, "the isolated result from the FIFO differs");
    // The input reached the arm: it stays put until t = 0.5 s, then moves.
    let q1 = first_output(&iso);
    assert_eq!(q1.len(), 601);
    assert!((q1[600] - q1[0]).abs() > 1e-6, "q1 {} … {}", q1[0], q1[600]);
    let left: Vec<_> = std::fs::read_dir(dir.join("tmp")).unwrap().collect();
    assert!(left.is_empty(), "left in TMPDIR: {left:?}");
}

#[test]
fn an_isolated_run_logs_each_components_findings_once_as_in_process() {
    let dir = tempfile::tempdir().unwrap();
    // Both components' FMUs (two files) break the rule initial-unknowns-complete.
    let description = crate::importer_findings::missing_initial_unknown();
    let system = stub_system(dir.path(), &description, stub_library());
    let args = ["--stop", "0.1", "--step", "0.01"];
    let mut counts = Vec::new();
    for extra in [&[][..], &["--isolate"]] {
        let all: Vec<&str> = args.iter().copied().chain(extra.iter().copied()).collect();
        let (output, _) = run(&system, dir.path(), "out.csv", &all);
        let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
        assert_eq!(output.status.code(), Some(0), "{stderr}");
        let lines = crate::isolate_simulate::finding_lines(&stderr, "initial-unknowns-complete");
        let of = |fmu: &str| lines.iter().filter(|l| l.contains(fmu)).count();
        counts.push((of("a.fmu"), of("b.fmu")));
    }
    // Before, each worker logged both descriptions again: (3, 3) isolated.
    assert_eq!(counts, [(1, 1), (1, 1)], "in process, isolated");
}

#[test]
fn a_component_whose_library_is_cut_short_is_refused_before_any_worker_starts() {
    let dir = tempfile::tempdir().unwrap();
    let full = stub_library();
    let system = stub_system(dir.path(), &stub_description(), &full[..full.len() / 2]);
    // A's library marks that a process loaded it: A's worker, had it been started.
    let marker = dir.path().join("a-loaded");
    let define = format!("-DSTUB_CONSTRUCTOR_FILE=\"{}\"", marker.display());
    let resources = dir.path().join("resources");
    stub_fmu_with(
        &resources,
        "a.fmu",
        &stub_description(),
        &compile_stub(&[&define]),
    );
    let (output, _) = run(&system, dir.path(), "out.csv", &["--isolate"]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    // The master read B's library as an ELF file and refused it; no worker was spawned, so
    // no worker's set-up is named.
    assert!(
        stderr.contains("component 'B'")
            && stderr.contains("shared library binaries/linux64/Stub.so")
            && stderr.contains("cannot be used")
            && !stderr.contains("isolated process"),
        "{stderr}"
    );
    assert!(!dir.path().join("out.csv.partial").exists());
    assert!(
        !marker.exists(),
        "A's worker was started (and loaded A's library)"
    );
}
