//! Running the built `cosim` binary from a test.

use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Exit status, stdout and stderr of `cosim args`.
pub fn cosim(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_cosim"))
        .args(args)
        .output()
        .expect("the cosim binary runs");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs `command` with its standard input a pipe that carries `text` once and then ends
/// (what `cmd | cosim … /dev/stdin` or `<(cmd)` give cosim: a stream only one reader can
/// read, once); returns its output.
pub fn with_piped_stdin(command: &mut Command, text: &str) -> Output {
    use std::io::Write;
    let mut child = command
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let text = text.to_owned();
    let writer = std::thread::spawn(move || stdin.write_all(text.as_bytes()));
    let output = child.wait_with_output().unwrap();
    writer.join().unwrap().unwrap();
    output
}

/// Runs `command`, killing it and failing the test if it takes longer than `limit`; returns
/// its output and how long it ran.
pub fn within(limit: Duration, command: &mut Command) -> (Output, Duration) {
    let mut child = command
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if started.elapsed() > limit {
            child.kill().unwrap();
            child.wait().unwrap();
            panic!("{command:?} ran longer than {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let elapsed = started.elapsed();
    (child.wait_with_output().unwrap(), elapsed)
}

/// Starts `command` (stderr piped) in a process group of its own, waits until `progress`
/// says it has come far enough (failing the test if it ends before or takes longer than
/// `limit`), then sends SIGINT to its whole group, as a terminal's Ctrl-C does, and returns
/// its output.
pub fn interrupt_group_when(
    command: &mut Command,
    progress: impl Fn() -> bool,
    limit: Duration,
) -> Output {
    use std::os::unix::process::CommandExt;
    let mut child = command
        .process_group(0)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while !progress() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "{command:?} ended early"
        );
        assert!(started.elapsed() < limit, "{command:?}: no progress");
        std::thread::sleep(Duration::from_millis(2));
    }
    let group = format!("-{}", child.id());
    let status = Command::new("kill")
        .args(["-INT", "--", &group])
        .status()
        .unwrap();
    assert!(status.success());
    child.wait_with_output().unwrap()
}

/// `dir/short.csv`: the paper's q_d over 0.25 s, sampled every 10 ms (short trials keep a
/// norm-optimal G small).
pub fn short_trajectory(dir: &std::path::Path) -> std::path::PathBuf {
    let path = dir.join("short.csv");
    let paper = controller::PaperTrajectory::new();
    let (mut q, mut dq, mut ddq) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    let mut text = String::from("time,q1,q2\n");
    for i in 0..=25 {
        let t = i as f64 * 0.01;
        controller::Trajectory::eval(&paper, t, &mut q, &mut dq, &mut ddq);
        text += &format!("{t:?},{:?},{:?}\n", q[0], q[1]);
    }
    std::fs::write(&path, text).unwrap();
    path
}
