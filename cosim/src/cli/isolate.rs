//! `cosim simulate --isolate`: the FMU instance lives in a child process, this program run
//! as `cosim __fmu-worker` with the same arguments, and the master talks to it over its
//! stdin and stdout. A crash, abort or exit of the FMU ends only the child: the master
//! reports the FMU, the FMI function and the signal or exit status, and keeps the rows it
//! has (in `--out`'s `.partial` file).
//!
//! The protocol: the worker first writes one line of JSON ([`Hello`]: columns, input kinds,
//! experiment); then each request is a byte (`S` set inputs + n f64, `D` do step + t, h,
//! `G` get outputs, `T` terminate) and each answer `K` (+ the outputs for `G`) or `E`
//! + a u32 length + the error message, all little-endian.

use std::io::{BufRead, BufReader, Read, Write};
use std::os::unix::process::ExitStatusExt;
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};

use anyhow::Context;
use serde::{Deserialize, Serialize};

use super::simulate::{prepare, EndingSlave, Prepared, SimulateArgs};
use cosim::master::input::InputKind;
use cosim::master::{InputTable, SimulationSpec, Slave, SlaveError};
use result_files::ColumnKind;

/// The name of the hidden worker subcommand.
pub const WORKER_COMMAND: &str = "__fmu-worker";

/// What the worker tells the master once the instance is initialized.
#[derive(Debug, Serialize, Deserialize)]
struct Hello {
    names: Vec<String>,
    /// Column kinds: `r`eal, `i`nteger, `b`oolean.
    kinds: String,
    /// Input kinds: `c`ontinuous, `d`iscrete Real, `i`nteger, `b`oolean.
    input_kinds: String,
    start: f64,
    stop: f64,
    step: f64,
    variable_step: bool,
    n_inputs: usize,
}

/// Starts the worker for `args` (the master already read `input`) and returns it as a slave.
pub(super) fn spawn(
    args: &SimulateArgs,
    input: Option<InputTable>,
) -> anyhow::Result<Prepared<dyn EndingSlave>> {
    let exe =
        std::env::current_exe().context("cannot find the cosim program to isolate the FMU")?;
    let mut worker_args: Vec<std::ffi::OsString> = std::env::args_os().skip(1).collect();
    let at = worker_args
        .iter()
        .position(|a| a == "simulate")
        .context("--isolate: no `simulate` on the command line")?;
    worker_args[at] = WORKER_COMMAND.into();
    let mut child = Command::new(exe)
        .args(&worker_args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .context("cannot start the isolated FMU process")?;
    let stdin = child.stdin.take().expect("piped");
    let mut stdout = BufReader::new(child.stdout.take().expect("piped"));
    let fmu = args.fmu.display().to_string();
    let mut line = String::new();
    let hello: Hello = match stdout.read_line(&mut line) {
        Ok(n) if n > 0 => serde_json::from_str(&line).context("the FMU worker's greeting")?,
        _ => {
            let status = child.wait()?;
            anyhow::bail!(
                "the isolated process of FMU {fmu} ended before the instance was ready ({})",
                describe(status)
            );
        }
    };
    let kinds = hello.kinds.chars().map(column_kind).collect();
    let input_kinds: Vec<InputKind> = hello.input_kinds.chars().map(input_kind).collect();
    let input = input.map(|t| t.with_kinds(&input_kinds)).transpose()?;
    let n_outputs = hello.names.len() - 1;
    Ok(Prepared {
        slave: Box::new(IsolatedSlave {
            child,
            stdin: Some(stdin),
            stdout,
            fmu,
            n_inputs: hello.n_inputs,
            n_outputs,
            buffer: Vec::new(),
        }),
        input,
        spec: SimulationSpec {
            start: hello.start,
            stop: hello.stop,
            step: hello.step,
            variable_step: hello.variable_step,
        },
        names: hello.names,
        kinds,
    })
}

/// `cosim __fmu-worker ARGS`: prepares the instance as `simulate ARGS` does, greets the
/// master and serves its requests until stdin closes.
pub(super) fn worker(args: &SimulateArgs) -> anyhow::Result<()> {
    let input = args
        .input
        .as_deref()
        .map(InputTable::from_csv)
        .transpose()?;
    let prepared = prepare(args, input)?;
    let mut slave = prepared.slave;
    let hello = Hello {
        names: prepared.names,
        kinds: prepared.kinds.iter().map(|k| kind_char(*k)).collect(),
        input_kinds: prepared
            .input
            .as_ref()
            .map(|t| t.kinds().iter().map(|k| input_kind_char(*k)).collect())
            .unwrap_or_default(),
        start: prepared.spec.start,
        stop: prepared.spec.stop,
        step: prepared.spec.step,
        variable_step: prepared.spec.variable_step,
        n_inputs: slave.n_inputs(),
    };
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    serde_json::to_writer(&mut out, &hello)?;
    out.write_all(b"\n")?;
    out.flush()?;
    let mut stdin = std::io::stdin().lock();
    let (n_in, n_out) = (slave.n_inputs(), slave.n_outputs());
    let mut values = vec![0.0; n_in.max(n_out)];
    let mut op = [0u8; 1];
    while stdin.read(&mut op)? == 1 {
        let result: Result<(), String> = match op[0] {
            b'S' => {
                read_f64s(&mut stdin, &mut values[..n_in])?;
                slave.set_inputs(&values[..n_in]).map_err(|e| e.to_string())
            }
            b'D' => {
                let mut th = [0.0; 2];
                read_f64s(&mut stdin, &mut th)?;
                slave.do_step(th[0], th[1]).map_err(|e| e.to_string())
            }
            b'G' => {
                values[..n_out].fill(f64::NAN);
                slave
                    .get_outputs(&mut values[..n_out])
                    .map_err(|e| e.to_string())
            }
            b'T' => slave.end().map_err(|e| format!("{e:#}")),
            other => Err(format!("unknown request {other}")),
        };
        match result {
            Ok(()) => {
                out.write_all(b"K")?;
                if op[0] == b'G' {
                    for v in &values[..n_out] {
                        out.write_all(&v.to_le_bytes())?;
                    }
                }
            }
            Err(message) => {
                out.write_all(b"E")?;
                out.write_all(&(message.len() as u32).to_le_bytes())?;
                out.write_all(message.as_bytes())?;
            }
        }
        out.flush()?;
    }
    Ok(())
}

/// The master's side of an isolated FMU instance.
struct IsolatedSlave {
    child: Child,
    /// `None` once closed (which ends the worker).
    stdin: Option<ChildStdin>,
    stdout: BufReader<ChildStdout>,
    fmu: String,
    n_inputs: usize,
    n_outputs: usize,
    buffer: Vec<u8>,
}

impl IsolatedSlave {
    /// Sends one request and reads its answer (the outputs into `outputs`); a worker that
    /// died is an error naming the FMU, the function and how it ended.
    fn request(
        &mut self,
        function: &str,
        request: &[u8],
        outputs: Option<&mut [f64]>,
    ) -> Result<(), SlaveError> {
        let exchange =
            |this: &mut Self, outputs: Option<&mut [f64]>| -> std::io::Result<Result<(), String>> {
                let stdin = this.stdin.as_mut().ok_or(std::io::ErrorKind::BrokenPipe)?;
                stdin.write_all(request)?;
                stdin.flush()?;
                let mut answer = [0u8; 1];
                this.stdout.read_exact(&mut answer)?;
                if answer[0] == b'E' {
                    let mut len = [0u8; 4];
                    this.stdout.read_exact(&mut len)?;
                    let mut message = vec![0u8; u32::from_le_bytes(len) as usize];
                    this.stdout.read_exact(&mut message)?;
                    return Ok(Err(String::from_utf8_lossy(&message).into_owned()));
                }
                if let Some(outputs) = outputs {
                    read_f64s(&mut this.stdout, outputs)?;
                }
                Ok(Ok(()))
            };
        match exchange(self, outputs) {
            Ok(result) => result.map_err(SlaveError::from),
            Err(_) => {
                let status = self.child.wait().map_err(SlaveError::from)?;
                Err(format!(
                    "the isolated process of FMU {} died in {function} ({})",
                    self.fmu,
                    describe(status)
                )
                .into())
            }
        }
    }
}

impl Slave for IsolatedSlave {
    fn n_inputs(&self) -> usize {
        self.n_inputs
    }

    fn n_outputs(&self) -> usize {
        self.n_outputs
    }

    fn set_inputs(&mut self, u: &[f64]) -> Result<(), SlaveError> {
        let mut request = std::mem::take(&mut self.buffer);
        request.clear();
        request.push(b'S');
        for v in u {
            request.extend_from_slice(&v.to_le_bytes());
        }
        let result = self.request("fmi2SetReal (inputs)", &request, None);
        self.buffer = request;
        result
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), SlaveError> {
        let mut request = [0u8; 17];
        request[0] = b'D';
        request[1..9].copy_from_slice(&t.to_le_bytes());
        request[9..].copy_from_slice(&h.to_le_bytes());
        self.request(&format!("fmi2DoStep (t = {t})"), &request, None)
    }

    fn get_outputs(&mut self, y: &mut [f64]) -> Result<(), SlaveError> {
        self.request("fmi2GetReal (outputs)", b"G", Some(y))
    }

    fn restart(&mut self) -> Result<(), SlaveError> {
        Err("an isolated FMU cannot be restarted".into())
    }
}

impl EndingSlave for IsolatedSlave {
    fn end(&mut self) -> anyhow::Result<()> {
        self.request("fmi2Terminate", b"T", None)
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        // Closing stdin ends the worker, which frees the instance (fmi2FreeInstance).
        drop(self.stdin.take());
        let status = self.child.wait()?;
        if !status.success() {
            anyhow::bail!(
                "the isolated process of FMU {} failed after fmi2Terminate, in fmi2FreeInstance ({})",
                self.fmu,
                describe(status)
            );
        }
        Ok(())
    }
}

/// How a process ended: `killed by signal 11 (SIGSEGV)` or `exit status 70`.
fn describe(status: std::process::ExitStatus) -> String {
    match (status.signal(), status.code()) {
        (Some(signal), _) => {
            let name = match signal {
                4 => "SIGILL",
                6 => "SIGABRT",
                7 => "SIGBUS",
                8 => "SIGFPE",
                9 => "SIGKILL",
                11 => "SIGSEGV",
                15 => "SIGTERM",
                _ => "another signal",
            };
            format!("killed by signal {signal} ({name})")
        }
        (None, Some(code)) => format!("exit status {code}"),
        (None, None) => "unknown end".to_owned(),
    }
}

/// Reads `out.len()` little-endian f64s.
fn read_f64s(reader: &mut impl Read, out: &mut [f64]) -> std::io::Result<()> {
    let mut bytes = [0u8; 8];
    for v in out {
        reader.read_exact(&mut bytes)?;
        *v = f64::from_le_bytes(bytes);
    }
    Ok(())
}

fn kind_char(kind: ColumnKind) -> char {
    match kind {
        ColumnKind::Real => 'r',
        ColumnKind::Integer => 'i',
        ColumnKind::Boolean => 'b',
    }
}

fn column_kind(c: char) -> ColumnKind {
    match c {
        'i' => ColumnKind::Integer,
        'b' => ColumnKind::Boolean,
        _ => ColumnKind::Real,
    }
}

fn input_kind_char(kind: InputKind) -> char {
    match kind {
        InputKind::Continuous => 'c',
        InputKind::DiscreteReal => 'd',
        InputKind::Integer => 'i',
        InputKind::Boolean => 'b',
    }
}

fn input_kind(c: char) -> InputKind {
    match c {
        'd' => InputKind::DiscreteReal,
        'i' => InputKind::Integer,
        'b' => InputKind::Boolean,
        _ => InputKind::Continuous,
    }
}
