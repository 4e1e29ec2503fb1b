//! `cosim ilc --isolate` and `cosim sweep --isolate` with a law that learns from a model
//! (norm-optimal ILC): the model instances of the sensitivity (finite differences through
//! FMU state save and restore, [`cosim::master::sensitivity`]) live in a child process of
//! their own, this program run as `cosim __model-worker ilc ARGS` (the run's arguments,
//! parsed again) or, for each set of a sweep, `cosim __model-worker sweep ARGS --set INDEX`
//! (the sweep's arguments, planned again). The worker sets the model up as the run does in
//! process ([`IlcArgs::sensitivity_model`], [`cosim::sweep::set_model`]) and answers each
//! linearisation through [`slave_host::isolate::IsolatedService`]: the master sends the
//! feedforward (n joints × (N + 1) f64), the worker returns G (nN × nN f64, column-major)
//! and the time it took; the master checks the length before it reads G and builds the
//! [`Sensitivity`] from it (which refuses a non-finite entry), so G is the in-process one
//! bit for bit. `--call-timeout` applies to each linearisation.

use super::ilc::IlcArgs;
use super::isolate::IlcWorkerArgs;
use super::passed_input::PassedInput;
use super::sweep::SweepSetArgs;
use anyhow::Context;
use clap::Subcommand;
use controller::Sensitivity;
use cosim::master::{Laws, Linearisation, Linearise, MasterError, SensitivityModel};
use cosim::sweep::set_model;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use slave_host::isolate::{IsolatedService, Isolation, ServiceChannel};
use std::ffi::OsString;
use std::path::Path;
use std::time::Instant;

/// The name of the hidden subcommand of the model's worker.
pub const MODEL_WORKER_COMMAND: &str = "__model-worker";

/// The request, as errors name it.
const LINEARISE: &str = "the sensitivity (linearise)";

/// The worker's set-up, as errors name it.
const SET_UP: &str = "the set-up of the model (opening the FMU, checking its parameters)";

/// The commands a model worker serves the model of.
#[derive(Debug, Subcommand)]
pub enum ModelWorkerCommand {
    /// The model of `cosim ilc ARGS`'s law (with the `--trajectory` the master passed).
    Ilc(Box<IlcWorkerArgs>),
    /// The model of the law of one set of `cosim sweep ARGS --isolate`.
    Sweep(Box<SweepSetArgs>),
}

/// What the model's worker tells the master.
#[derive(Debug, Serialize, Deserialize)]
struct ModelGreeting {
    /// What the memory records of the model (`ilc::model_records`).
    records: Vec<(String, String)>,
}

/// The model of a model-based law in a worker process.
pub(super) struct IsolatedModel {
    service: IsolatedService,
}

/// Starts the model's worker of `cosim ilc`, passing it the bytes of the `--trajectory` file
/// the master read; returns it with what the memory records of the model.
pub(super) fn spawn(
    args: &IlcArgs,
    trajectory: Option<&[u8]>,
) -> anyhow::Result<(IsolatedModel, Vec<(String, String)>)> {
    let isolation = args.isolation.isolation()?;
    let passed = trajectory.map(PassedInput::new).transpose()?;
    let worker_args: Vec<OsString> = std::iter::once(OsString::from(MODEL_WORKER_COMMAND))
        .chain(std::env::args_os().skip(1))
        .chain(passed.iter().flat_map(PassedInput::args))
        .collect();
    let (fmu, _) = args.model_fmu();
    let (service, greeting): (_, ModelGreeting) =
        IsolatedService::spawn(&isolation, &worker_args, fmu, SET_UP)?;
    // The worker has greeted: it has read the trajectory.
    drop(passed);
    Ok((IsolatedModel { service }, greeting.records))
}

/// Starts the model's worker of set `set` of this process's `cosim sweep`, whose plant (and
/// model) FMU is `fmu`.
pub(super) fn spawn_sweep_model(
    isolation: &Isolation,
    fmu: &Path,
    set: u64,
) -> anyhow::Result<IsolatedModel> {
    let worker_args = SweepSetArgs::worker_args(MODEL_WORKER_COMMAND, set);
    let (service, _): (_, ModelGreeting) =
        IsolatedService::spawn(isolation, &worker_args, fmu, SET_UP)?;
    Ok(IsolatedModel { service })
}

impl Linearise for IsolatedModel {
    /// G from the worker; the elapsed time is the whole request's (the worker's build, and
    /// the transfer of the feedforward and of G).
    fn linearise(&mut self, about: &[Vec<f64>]) -> Result<Linearisation, MasterError> {
        let started = Instant::now();
        let n = about.len();
        let size = n * about.first().map_or(0, Vec::len).saturating_sub(1);
        // Zeroed lazily (calloc): the transfer writes each page once.
        let mut g = vec![0.0; size * size];
        let built = self.service.call(LINEARISE, &about.concat(), &mut g)?;
        let sensitivity = Sensitivity::new(n, DMatrix::from_vec(size, size, g), about.to_vec())?;
        let elapsed = started.elapsed();
        log::info!(
            "the model's process built G ({size} × {size}) in {:.3} s; with the transfer of \
             the feedforward and G ({:.1} MB) the linearisation took {:.3} s",
            built.as_secs_f64(),
            (8 * size * size) as f64 / 1e6,
            elapsed.as_secs_f64()
        );
        Ok(Linearisation {
            sensitivity,
            elapsed,
        })
    }
}

/// G of a linearisation, as the worker sends it.
struct Matrix(Linearisation);

impl AsRef<[f64]> for Matrix {
    fn as_ref(&self) -> &[f64] {
        self.0.sensitivity.matrix().as_slice()
    }
}

/// `cosim __model-worker COMMAND ARGS`: sets the model up as COMMAND does in process (a
/// sweep's law looked up in `laws`), greets the master and answers its linearisations until
/// it closes the pipe. A failed set-up is reported to the master, which reports it as its
/// own error.
pub fn worker(command: &ModelWorkerCommand, laws: &Laws) -> anyhow::Result<()> {
    let channel = ServiceChannel::take_stdio().context("the model worker's pipes")?;
    let model = match command {
        ModelWorkerCommand::Ilc(args) => args
            .trajectory()
            .and_then(|t| args.ilc.sensitivity_model(None, t)),
        ModelWorkerCommand::Sweep(args) => sweep_set_model(args, laws).map(|m| (m, Vec::new())),
    };
    let served = match model {
        Ok((model, records)) => {
            let (n, samples) = model.feedforward_shape();
            let greeting = ModelGreeting { records };
            channel.serve(&greeting, n * samples, |request| {
                if request.len() != n * samples {
                    return Err(format!(
                        "a feedforward of {} values, where the model's is {n} joints × {samples} \
                         samples",
                        request.len()
                    ));
                }
                let about: Vec<Vec<f64>> = request.chunks(samples).map(<[f64]>::to_vec).collect();
                model
                    .linearise(&about)
                    .map(Matrix)
                    .map_err(|e| super::report(&e.into()))
            })
        }
        Err(e) => channel.refuse(&super::report(&e)),
    };
    Ok(served?)
}

/// The model of set `--set` of the sweep: the set's experiment as the sweep's process planned
/// it, and its model built as in process ([`set_model`]).
fn sweep_set_model(args: &SweepSetArgs, laws: &Laws) -> anyhow::Result<SensitivityModel> {
    let (fmu, config) = args.set(laws)?;
    Ok(set_model(&fmu, &config)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use slave_host::isolate::Isolation;
    use std::path::Path;
    use std::time::Duration;

    /// A model worker that is a shell script: it greets, skips a request about 2 joints × 2
    /// samples (a 2 × 2 G) and answers `g`.
    fn fake_model(g: [f64; 4]) -> IsolatedModel {
        let mut greeting = vec![b'K'];
        let json = br#"{"records":[]}"#;
        greeting.extend_from_slice(&(json.len() as u32).to_le_bytes());
        greeting.extend_from_slice(json);
        let mut answer = vec![b'K'];
        answer.extend_from_slice(&7u64.to_le_bytes());
        answer.extend_from_slice(&4u64.to_le_bytes());
        answer.extend(g.iter().flat_map(|v| v.to_le_bytes()));
        let escaped =
            |bytes: &[u8]| -> String { bytes.iter().map(|b| format!("\\{b:03o}")).collect() };
        let script = format!(
            "printf '{}'; head -c 41 >/dev/null; printf '{}'; cat >/dev/null",
            escaped(&greeting),
            escaped(&answer)
        );
        let isolation = Isolation {
            program: "/bin/sh".into(),
            call_timeout: Some(Duration::from_secs(20)),
        };
        let args = ["-c".into(), OsString::from(script)];
        let (service, greeting): (_, ModelGreeting) =
            IsolatedService::spawn(&isolation, &args, Path::new("Fake.fmu"), SET_UP).unwrap();
        assert!(greeting.records.is_empty());
        IsolatedModel { service }
    }

    #[test]
    fn the_g_of_the_worker_becomes_the_sensitivity_about_the_feedforward_sent() {
        let g = [1.0, 0.25, 0.0, 1.0];
        let about = vec![vec![0.5, 0.0], vec![-0.5, 0.0]];
        let linearisation = fake_model(g).linearise(&about).unwrap();
        let sensitivity = linearisation.sensitivity;
        assert_eq!(sensitivity.matrix().as_slice(), g);
        assert_eq!(sensitivity.about(), about);
    }

    #[test]
    fn a_non_finite_g_from_the_worker_is_refused_naming_the_entry() {
        let about = vec![vec![0.5, 0.0], vec![-0.5, 0.0]];
        let error = fake_model([1.0, f64::NAN, 0.0, 1.0])
            .linearise(&about)
            .unwrap_err()
            .to_string();
        assert!(error.contains("entry (1, 0) is NaN"), "{error}");
    }
}
