//! The importer's instance API against the Stub FMU (`test-support/csrc/stub_fmu.c`, compiled at
//! test time): missing symbols, GUID mismatch, logging, Pending/Discard/Error handling, type and
//! causality checks, FMU states, threads and lifetime.
//!
//! The stub integrates dx/dt = k·u exactly for inputs held over a step, so after n steps of h
//! with constant u, x = k·u·n·h.

use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use fmi_import::{
    Fmu, ImportError, InstanceOptions, InstanceState, LogMessage, Status, Value, ValueType,
    FMI2_CS_FUNCTIONS,
};
use test_support::stub::*;
use test_support::*;

fn open_stub() -> (tempfile::TempDir, Fmu) {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(stub_fmu(dir.path())).unwrap();
    (dir, fmu)
}

/// An initialized instance with `mode` and `k`, u = 0.5.
fn initialized(fmu: &Fmu, name: &str, mode: &str, k: f64) -> fmi_import::Instance {
    let mut instance = fmu.instantiate(name, false).unwrap();
    instance.set_parameter_str(&format!("mode={mode}")).unwrap();
    instance.set_real("k", k).unwrap();
    instance.set_real("u", 0.5).unwrap();
    instance.initialize(0.0, Some(1.0)).unwrap();
    instance
}

#[test]
fn every_fmi2_cs_function_is_required_and_a_missing_one_is_named() {
    assert_eq!(FMI2_CS_FUNCTIONS.len(), 34);
    let dir = tempfile::tempdir().unwrap();
    for omitted in [
        "fmi2DoStep",
        "fmi2FreeFMUstate",
        "fmi2GetStringStatus",
        "fmi2SetRealInputDerivatives",
    ] {
        let library = compile_stub(&[&format!("-DOMIT_{omitted}")]);
        let path = stub_fmu_with(dir.path(), "partial.fmu", &stub_description(), &library);
        let error = Fmu::open(&path).expect_err("a library without {omitted} must be rejected");
        let ImportError::MissingSymbol { symbol, .. } = error else {
            panic!("expected a missing-symbol error, got {error}");
        };
        assert_eq!(symbol, omitted);
        assert_mentions(&error, &["binaries/linux64/Stub.so", omitted]);
    }
    // With several missing, the first in FMI order is named.
    let library = compile_stub(&[
        "-DOMIT_fmi2GetStatus",
        "-DOMIT_fmi2Reset",
        "-DOMIT_fmi2CancelStep",
    ]);
    let path = stub_fmu_with(dir.path(), "partial.fmu", &stub_description(), &library);
    assert_mentions(&Fmu::open(&path).unwrap_err(), &["fmi2Reset"]);
}

#[test]
fn a_library_reporting_another_fmi_version_is_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let library = compile_stub(&["-DSTUB_VERSION=\"3.0\""]);
    let path = stub_fmu_with(dir.path(), "v3.fmu", &stub_description(), &library);
    let error = Fmu::open(&path).unwrap_err();
    assert!(
        matches!(error, ImportError::LibraryMismatch { .. }),
        "{error}"
    );
    assert_mentions(&error, &["fmi2GetVersion", "\"3.0\"", "expected \"2.0\""]);
}

#[test]
fn a_guid_mismatch_fails_instantiation_with_the_fmus_message() {
    let dir = tempfile::tempdir().unwrap();
    let description = stub_description_with("{not-the-right-guid}", STUB_CO_SIMULATION);
    let path = stub_fmu_with(dir.path(), "guid.fmu", &description, stub_library());
    let fmu = Fmu::open(&path).unwrap();
    let error = fmu.instantiate("wrong", false).unwrap_err();
    assert!(matches!(error, ImportError::Instantiate { .. }), "{error}");
    // The FMU's printf-style message, formatted by the C shim.
    assert_mentions(
        &error,
        &[
            "fmi2Instantiate failed for instance 'wrong'",
            &format!("wrong GUID {{not-the-right-guid}}, expected {STUB_GUID}"),
        ],
    );
}

#[test]
fn model_inspection_and_value_reference_lookup() {
    let (_dir, fmu) = open_stub();
    assert_eq!(fmu.model_description().model_name, "Stub");
    assert_eq!(fmu.co_simulation().model_identifier, "Stub");
    assert!(fmu.resource_uri().starts_with("file:///"));
    assert!(fmu.resource_uri().ends_with("/resources"));
    assert!(fmu.unpacked_dir().join("resources/data.txt").is_file());
    // Value references are per base type; enumerations share the Integer space.
    assert_eq!(
        fmu.variable_by_value_reference(ValueType::Real, 2)
            .unwrap()
            .name,
        "k"
    );
    assert_eq!(
        fmu.variable_by_value_reference(ValueType::Integer, 0)
            .unwrap()
            .name,
        "mode"
    );
    assert_eq!(
        fmu.variable_by_value_reference(ValueType::Boolean, 0)
            .unwrap()
            .name,
        "flag"
    );
    let error = fmu
        .refs_by_value_reference(ValueType::Real, &[0, 7])
        .unwrap_err();
    assert_mentions(&error, &["no Real variable with value reference 7"]);
    let error = fmu.refs(ValueType::Real, &["x", "mode"]).unwrap_err();
    assert_mentions(&error, &["'mode'", "Enumeration, not Real"]);
    assert_mentions(
        &fmu.variable("nope").unwrap_err(),
        &["no variable named 'nope'"],
    );
}

#[test]
fn steps_integrate_the_stub_model_and_variables_round_trip() {
    let (_dir, fmu) = open_stub();
    let mut instance = fmu.instantiate("stepper", false).unwrap();
    instance.set_parameter_str("k=2").unwrap();
    instance.set_parameter_str("mode=normal").unwrap();
    instance.set_string("label", "hello").unwrap();
    instance.set_boolean("flag", true).unwrap();
    instance.initialize(0.0, Some(1.0)).unwrap();
    assert_eq!(instance.state(), InstanceState::StepComplete);
    let u = fmu.refs(ValueType::Real, &["u"]).unwrap();
    let x = fmu.refs(ValueType::Real, &["x"]).unwrap();
    let (h, mut t, mut out) = (1e-3, 0.0, [0.0]);
    for _ in 0..1000 {
        instance.set_reals(&u, &[0.25]).unwrap();
        instance.do_step(t, h, true).unwrap();
        t += h;
    }
    instance.get_reals(&x, &mut out).unwrap();
    // x = k·u·t = 2 · 0.25 · 1.0, summed in 1000 steps of 5e-4.
    assert!((out[0] - 0.5).abs() < 1e-12, "x = {}", out[0]);
    assert_eq!(
        instance.get("label").unwrap(),
        Value::String("hello".into())
    );
    assert_eq!(instance.get("flag").unwrap(), Value::Boolean(true));
    assert_eq!(instance.get("mode").unwrap(), Value::Integer(1));
    assert_eq!(instance.get_real("k").unwrap(), 2.0);
    instance.terminate().unwrap();
    assert_eq!(instance.state(), InstanceState::Terminated);
    assert_eq!(instance.get_real("x").unwrap(), out[0]);
    instance.reset().unwrap();
    assert_eq!(instance.state(), InstanceState::Instantiated);
    instance.initialize(0.0, None).unwrap();
    assert_eq!(instance.get_real("x").unwrap(), 0.0);
    assert_eq!(instance.get_real("k").unwrap(), 1.0);
}

#[test]
fn type_causality_and_state_checks_name_the_problem() {
    let (_dir, fmu) = open_stub();
    let mut instance = fmu.instantiate("checks", false).unwrap();
    let before = instance.get_real("x").unwrap_err();
    assert_mentions(&before, &["fmi2GetReal", "'checks'", "state instantiated"]);
    assert_mentions(
        &instance.set_real("mode", 1.0).unwrap_err(),
        &["'mode'", "Enumeration, not Real"],
    );
    assert_mentions(
        &instance.set_real("nope", 1.0).unwrap_err(),
        &["no variable named 'nope'"],
    );
    // live_states is a calculated local: never settable.
    let error = instance.set_integer("live_states", 3).unwrap_err();
    assert!(matches!(error, ImportError::NotSettable { .. }), "{error}");
    assert_mentions(
        &error,
        &["'live_states'", "causality local", "before initialization"],
    );
    let error = instance.set_integer("mode", 9).unwrap_err();
    assert_mentions(
        &error,
        &[
            "'9'",
            "enumeration 'Mode'",
            "normal=1, pending=2, discard=3, hang=4",
        ],
    );
    let u = fmu.refs(ValueType::Real, &["u", "k"]).unwrap();
    assert_mentions(
        &instance.set_reals(&u, &[1.0]).unwrap_err(),
        &["2 value references but 1 values"],
    );
    let ints = fmu.refs(ValueType::Integer, &["log_width"]).unwrap();
    assert_mentions(
        &instance.set_reals(&ints, &[1.0]).unwrap_err(),
        &["'log_width'", "Integer, not Real"],
    );
    assert_mentions(
        &instance.do_step(0.0, 0.1, true).unwrap_err(),
        &["fmi2DoStep is not allowed", "state instantiated"],
    );

    instance.initialize(0.0, None).unwrap();
    // After initialization: outputs and fixed parameters are not settable, inputs and tunable
    // parameters are.
    let error = instance.set_real("x", 1.0).unwrap_err();
    assert_mentions(&error, &["'x'", "causality output", "after initialization"]);
    let error = instance.set_real("k", 3.0).unwrap_err();
    assert_mentions(
        &error,
        &[
            "'k'",
            "causality parameter, variability fixed",
            "after initialization",
        ],
    );
    instance.set_real("u", 1.0).unwrap();
    instance.set_integer("log_width", 0).unwrap();
    assert_eq!(instance.state(), InstanceState::StepComplete);
}

#[test]
fn parameter_assignments_accept_enumeration_items_and_name_bad_input() {
    let (_dir, fmu) = open_stub();
    let parse = |text: &str| fmu.parse_assignment(text);
    assert_eq!(parse("mode=discard").unwrap().value, Value::Integer(3));
    assert_eq!(parse(" mode = 2 ").unwrap().value, Value::Integer(2));
    assert_eq!(parse("k=2.5e0").unwrap().value, Value::Real(2.5));
    assert_eq!(parse("flag=1").unwrap().value, Value::Boolean(true));
    assert_eq!(
        parse("label=a=b").unwrap().value,
        Value::String("a=b".into())
    );
    let error = parse("nope=1").unwrap_err();
    assert!(
        matches!(error, ImportError::UnknownParameter { .. }),
        "{error}"
    );
    assert_mentions(
        &error,
        &[
            "no parameter named 'nope'",
            "k, mode, log_width, flag, label",
        ],
    );
    let error = parse("mode=turbo").unwrap_err();
    assert!(
        matches!(error, ImportError::UnknownEnumerationItem { .. }),
        "{error}"
    );
    assert_mentions(&error, &["'turbo'", "'mode'", "normal=1, pending=2"]);
    assert_mentions(
        &parse("k=11").unwrap_err(),
        &["'11'", "'k'", "outside the range [0, 10]"],
    );
    assert_mentions(&parse("k=NaN").unwrap_err(), &["'k'", "NaN"]);
    assert_mentions(&parse("k=fast").unwrap_err(), &["'fast'", "not a number"]);
    assert_mentions(
        &parse("log_width=-1").unwrap_err(),
        &["outside the range [0, unbounded]"],
    );
    assert_mentions(
        &parse("log_width=1.5").unwrap_err(),
        &["not a 32-bit integer"],
    );
    assert_mentions(
        &parse("flag=yes").unwrap_err(),
        &["expected true, false, 1 or 0"],
    );
    assert_mentions(&parse("k").unwrap_err(), &["expected NAME=VALUE"]);
    assert_mentions(
        &parse("x=1").unwrap_err(),
        &["'x'", "causality output", "only parameters and inputs"],
    );
}

/// A log hook collecting every message.
fn collecting_hook() -> (Arc<Mutex<Vec<LogMessage>>>, InstanceOptions) {
    let seen = Arc::new(Mutex::new(Vec::new()));
    let sink = Arc::clone(&seen);
    let options = InstanceOptions {
        logging_on: true,
        log_hook: Some(Arc::new(move |m: &LogMessage| {
            sink.lock().unwrap().push(m.clone())
        })),
        ..InstanceOptions::default()
    };
    (seen, options)
}

#[test]
fn log_messages_are_formatted_and_carry_instance_status_and_category() {
    let (_dir, fmu) = open_stub();
    let (seen, options) = collecting_hook();
    let mut instance = fmu.instantiate_with("logger", options).unwrap();
    let first = seen.lock().unwrap()[0].clone();
    assert_eq!(first.instance, "logger");
    assert_eq!(first.status, Status::Ok);
    assert_eq!(first.category, "logEvents");
    assert_eq!(
        first.message,
        format!(
            "instantiated 'logger' (resources {}), 1 of 1",
            fmu.resource_uri()
        )
    );
    instance.set_debug_logging(true, &["logEvents"]).unwrap();
    assert_eq!(
        instance.recent_log().last().unwrap().message,
        "debug logging on for 1 categories, first logEvents"
    );
    // Long messages: 5000 characters go through the heap buffer, 2 000 000 are cut at 1 MiB.
    instance.set_integer("log_width", 5000).unwrap();
    instance.initialize(0.0, None).unwrap();
    instance.do_step(0.0, 0.1, true).unwrap();
    let long = instance.recent_log().last().unwrap().message.clone();
    assert_eq!(long, format!("{}7", "0".repeat(4999)));
    instance.set_integer("log_width", 2_000_000).unwrap();
    instance.do_step(0.1, 0.1, true).unwrap();
    let cut = instance.recent_log().last().unwrap().message.clone();
    assert_eq!(cut, format!("{} [truncated]", "0".repeat((1 << 20) - 1)));
    assert_eq!(seen.lock().unwrap().len(), instance.recent_log().len());
}

#[test]
fn pending_steps_are_polled_and_odd_log_statuses_are_kept() {
    let (_dir, fmu) = open_stub();
    let mut instance = initialized(&fmu, "async", "pending", 2.0);
    for i in 0..10 {
        instance.do_step(f64::from(i) * 0.1, 0.1, true).unwrap();
    }
    assert_eq!(instance.state(), InstanceState::StepComplete);
    assert!((instance.get_real("x").unwrap() - 1.0).abs() < 1e-12);
    let log = instance.recent_log();
    assert!(log
        .iter()
        .any(|m| m.status == Status::Pending && m.message == "step to 1 runs asynchronously"));
    assert!(log.iter().any(|m| m.status == Status::Unknown(42)));
}

#[test]
fn a_step_pending_too_long_is_cancelled() {
    let (_dir, fmu) = open_stub();
    let mut instance = fmu
        .instantiate_with(
            "hang",
            InstanceOptions {
                pending_timeout: Duration::from_millis(50),
                ..InstanceOptions::default()
            },
        )
        .unwrap();
    instance.set_parameter_str("mode=hang").unwrap();
    instance.initialize(0.0, None).unwrap();
    let started = std::time::Instant::now();
    let error = instance.do_step(0.0, 0.1, true).unwrap_err();
    assert!(started.elapsed() >= Duration::from_millis(50));
    assert!(started.elapsed() < Duration::from_secs(5));
    assert!(matches!(error, ImportError::StepTimeout { .. }), "{error}");
    assert_mentions(
        &error,
        &["'hang'", "t = 0", "cancelled", "pending status: computing"],
    );
    assert_eq!(instance.state(), InstanceState::StepCanceled);
    assert_eq!(
        instance.recent_log().last().unwrap().message,
        "step cancelled"
    );
    instance.terminate().unwrap();
}

#[test]
fn a_discarded_step_reports_the_last_successful_time() {
    let (_dir, fmu) = open_stub();
    let mut instance = initialized(&fmu, "discard", "discard", 1.0);
    let mut t = 0.0;
    let error = loop {
        match instance.do_step(t, 0.125, true) {
            Ok(()) => t += 0.125,
            Err(error) => break error,
        }
    };
    let ImportError::StepDiscarded {
        time,
        step,
        last_successful_time,
        terminated,
        ..
    } = error
    else {
        panic!("expected a discarded step, got {error}");
    };
    assert_eq!((time, step), (0.5, 0.125));
    assert_eq!(last_successful_time, Some(0.5));
    assert!(terminated);
    assert_mentions(
        &error,
        &[
            "fmi2Discard",
            "'discard'",
            "t = 0.5",
            "last successful time 0.5",
            "rejected (limit 0.5)",
        ],
    );
    assert_eq!(instance.state(), InstanceState::StepFailed);
    // x = k·u·0.5 with the state left at the last successful time.
    assert_eq!(instance.get_real("x").unwrap(), 0.25);
    instance.terminate().unwrap();
}

#[test]
fn an_fmi_error_names_the_function_and_the_fmus_message() {
    let (_dir, fmu) = open_stub();
    let mut instance = initialized(&fmu, "failing", "normal", 1.0);
    let error = instance.do_step(0.0, 0.0, true).unwrap_err();
    let ImportError::Call {
        function, status, ..
    } = error
    else {
        panic!("expected a call error, got {error}");
    };
    assert_eq!((function, status), ("fmi2DoStep", Status::Error));
    assert_mentions(
        &error,
        &[
            "fmi2DoStep failed with fmi2Error on instance 'failing'",
            "non-positive step size 0 at t = 0",
        ],
    );
    assert_eq!(instance.state(), InstanceState::Error);
    assert_mentions(
        &instance.do_step(0.0, 0.1, true).unwrap_err(),
        &["state error"],
    );
    // Unsupported optional functions fail the same way, and reset recovers.
    instance.reset().unwrap();
    instance.initialize(0.0, None).unwrap();
    instance.do_step(0.0, 0.1, true).unwrap();
}

#[test]
fn fmu_states_round_trip_and_are_freed() {
    let (_dir, fmu) = open_stub();
    let mut a = initialized(&fmu, "a", "normal", 1.0);
    let step = |i: &mut fmi_import::Instance, from: usize, n: usize| {
        for k in from..from + n {
            i.do_step(k as f64 * 0.01, 0.01, false).unwrap();
        }
    };
    step(&mut a, 0, 10);
    let x1 = a.get_real("x").unwrap();
    let saved = a.get_fmu_state().unwrap();
    assert_eq!(saved.owner(), "a");
    assert_eq!(a.get_integer("live_states").unwrap(), 1);
    step(&mut a, 10, 10);
    let x2 = a.get_real("x").unwrap();
    assert!(x2 > x1);
    a.set_fmu_state(&saved).unwrap();
    assert_eq!(a.get_real("x").unwrap(), x1);
    step(&mut a, 10, 10);
    assert_eq!(a.get_real("x").unwrap().to_bits(), x2.to_bits());

    // Serialize in one instance, deserialize in another.
    let bytes = a.serialize_fmu_state(&saved).unwrap();
    assert!(bytes.starts_with(b"STUBSTAT"));
    let mut b = initialized(&fmu, "b", "normal", 1.0);
    let restored = b.deserialize_fmu_state(&bytes).unwrap();
    b.set_fmu_state(&restored).unwrap();
    assert_eq!(b.get_real("x").unwrap(), x1);
    assert_eq!(b.serialize_fmu_state(&restored).unwrap(), bytes);
    let error = b.set_fmu_state(&saved).unwrap_err();
    assert!(matches!(error, ImportError::ForeignState { .. }), "{error}");
    assert_mentions(&error, &["taken from instance 'a'", "instance 'b'"]);
    let error = b
        .deserialize_fmu_state(&bytes[..bytes.len() - 1])
        .unwrap_err();
    assert_mentions(
        &error,
        &["fmi2DeSerializeFMUstate failed", "is not a Stub state"],
    );

    // A dropped state is freed at the next FMU-state call; free_fmu_state frees at once.
    drop(saved);
    assert_eq!(a.get_integer("live_states").unwrap(), 1);
    let again = a.get_fmu_state().unwrap();
    assert_eq!(a.get_integer("live_states").unwrap(), 1);
    a.free_fmu_state(again).unwrap();
    assert_eq!(a.get_integer("live_states").unwrap(), 0);
}

#[test]
fn a_serialized_state_size_over_the_limit_is_refused_before_allocating() {
    let dir = tempfile::tempdir().unwrap();
    let library = compile_stub(&["-DSTUB_HUGE_STATE_SIZE"]);
    let path = stub_fmu_with(dir.path(), "Huge.fmu", &stub_description(), &library);
    let fmu = Fmu::open(path).unwrap();
    let mut a = initialized(&fmu, "a", "normal", 1.0);
    let state = a.get_fmu_state().unwrap();
    // SIZE_MAX bytes: allocating them aborted the process.
    let error = a.serialize_fmu_state(&state).unwrap_err();
    assert!(
        matches!(error, ImportError::StateTooLarge { .. }),
        "{error}"
    );
    assert_mentions(
        &error,
        &[
            &format!("reported {} bytes", usize::MAX),
            &format!("limit of {} bytes", fmi_import::MAX_SERIALIZED_STATE_BYTES),
        ],
    );
    // The instance is still usable.
    a.do_step(0.0, 0.01, false).unwrap();
}

#[test]
fn instances_run_in_parallel_threads() {
    let (_dir, fmu) = open_stub();
    let handles: Vec<_> = [1.0, 2.0, 3.0, 4.0]
        .into_iter()
        .map(|k| {
            let mut instance = initialized(&fmu, &format!("k{k}"), "normal", k);
            std::thread::spawn(move || {
                for i in 0..1000 {
                    instance.do_step(f64::from(i) * 1e-3, 1e-3, true).unwrap();
                }
                (k, instance.get_real("x").unwrap())
            })
        })
        .collect();
    for handle in handles {
        let (k, x) = handle.join().unwrap();
        assert!((x - k * 0.5).abs() < 1e-12, "k = {k}: x = {x}");
    }
}

#[test]
fn the_library_and_directory_live_until_the_last_instance_is_dropped() {
    let (_dir, fmu) = open_stub();
    let unpacked = fmu.unpacked_dir().to_owned();
    let mut instance = initialized(&fmu, "last", "normal", 1.0);
    let state = instance.get_fmu_state().unwrap();
    drop(fmu);
    assert!(unpacked.is_dir());
    instance.do_step(0.0, 0.5, true).unwrap();
    assert_eq!(instance.get_real("x").unwrap(), 0.25);
    drop(instance);
    assert!(!unpacked.exists(), "{} still exists", unpacked.display());
    // The state was freed with its instance; dropping it now does nothing.
    drop(state);
}

/// Collects the `log` records of target "fmu".
struct Capture(Mutex<Vec<(log::Level, String)>>);

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }

    fn log(&self, record: &log::Record) {
        if record.target() == fmi_import::LOG_TARGET {
            let line = record.args().to_string();
            self.0.lock().unwrap().push((record.level(), line));
        }
    }

    fn flush(&self) {}
}

#[test]
fn fmu_messages_reach_the_log_crate_and_a_panicking_hook_is_contained() {
    static CAPTURE: Capture = Capture(Mutex::new(Vec::new()));
    log::set_logger(&CAPTURE).unwrap();
    log::set_max_level(log::LevelFilter::Info);
    let (_dir, fmu) = open_stub();
    let options = InstanceOptions {
        logging_on: true,
        log_hook: Some(Arc::new(|_: &LogMessage| panic!("hook failure"))),
        ..InstanceOptions::default()
    };
    let mut instance = fmu.instantiate_with("to-log", options).unwrap();
    instance.initialize(0.0, None).unwrap();
    let _ = instance.do_step(0.0, -1.0, true).unwrap_err();
    // The hook panicked on every message; the messages are still recorded and forwarded.
    assert_eq!(instance.recent_log().len(), 2);
    let lines = CAPTURE.0.lock().unwrap().clone();
    let ours: Vec<_> = lines
        .iter()
        .filter(|(_, l)| l.starts_with("to-log "))
        .collect();
    assert_eq!(ours.len(), 2, "{lines:?}");
    assert_eq!(ours[0].0, log::Level::Info);
    assert!(
        ours[0]
            .1
            .starts_with("to-log [logEvents] fmi2OK: instantiated 'to-log'"),
        "{}",
        ours[0].1
    );
    assert_eq!(ours[1].0, log::Level::Error);
    assert_eq!(
        ours[1].1,
        "to-log [logStatusError] fmi2Error: non-positive step size -1 at t = 0"
    );
}

/// The crate's example `step` (built by `cargo test` next to this binary) on the Stub FMU:
/// x' = k u with u held, so x(t) = k u t exactly on every row.
#[test]
fn the_step_example_runs_a_third_party_fmu() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = stub_fmu(dir.path());
    let exe = std::env::current_exe().unwrap();
    let example = exe
        .parent()
        .and_then(Path::parent)
        .unwrap()
        .join("examples/step");
    let out = std::process::Command::new(&example)
        .arg(&fmu)
        .args(["1", "0.125", "k=3", "u=2"])
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", example.display()));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("time,x"));
    let rows: Vec<(f64, f64)> = lines
        .map(|l| {
            let (t, x) = l.split_once(',').unwrap();
            (t.parse().unwrap(), x.parse().unwrap())
        })
        .collect();
    assert_eq!(rows.len(), 9);
    for (t, x) in rows {
        assert!(
            (x - 6.0 * t).abs() <= 1e-12,
            "x({t}) = {x}, expected {}",
            6.0 * t
        );
    }
}
