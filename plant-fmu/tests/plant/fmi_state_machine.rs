//! The FMI 2.0 Co-Simulation state machine through the C ABI: every function called in every
//! state. Calls the standard forbids return fmi2Error, are logged naming the function and
//! the state, and put the instance into the error state; allowed calls succeed.

use crate::fmi_support;

use fmi_support::{api, guid, vr, Inst, DISCARD, ERROR, OK};
use fmi_sys::fmi2::*;
use std::ptr;

/// The instance states reachable through the API (stepInProgress, stepFailed and
/// stepCanceled need asynchronous or failing steps).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum S {
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
}

const STATES: [S; 5] = [
    S::Instantiated,
    S::InitializationMode,
    S::StepComplete,
    S::Terminated,
    S::Error,
];

impl S {
    fn fmi_name(self) -> &'static str {
        match self {
            S::Instantiated => "instantiated",
            S::InitializationMode => "initializationMode",
            S::StepComplete => "stepComplete",
            S::Terminated => "terminated",
            S::Error => "error",
        }
    }
}

/// The functions taking an instance, except fmi2FreeInstance (tested separately): the 34 of
/// FMI 2.0 CS but the two queries of the library, fmi2Instantiate and fmi2FreeInstance.
fn functions() -> impl Iterator<Item = &'static str> {
    const WITHOUT_INSTANCE: [&str; 4] = [
        "fmi2GetTypesPlatform",
        "fmi2GetVersion",
        "fmi2Instantiate",
        "fmi2FreeInstance",
    ];
    fmi_import::FMI2_CS_FUNCTIONS
        .iter()
        .copied()
        .filter(|f| !WITHOUT_INSTANCE.contains(f))
}

/// The oracle: FMI 2.0.4 section 4.2.4, table of the allowed function calls of a
/// Co-Simulation slave, restricted to the reachable states.
fn allowed(function: &str, state: S) -> bool {
    use S::*;
    let states: &[S] = match function {
        "fmi2SetDebugLogging" | "fmi2Reset" => &[
            Instantiated,
            InitializationMode,
            StepComplete,
            Terminated,
            Error,
        ],
        "fmi2SetupExperiment" | "fmi2EnterInitializationMode" => &[Instantiated],
        "fmi2ExitInitializationMode" => &[InitializationMode],
        "fmi2Terminate" | "fmi2DoStep" => &[StepComplete],
        "fmi2GetReal" | "fmi2GetInteger" | "fmi2GetBoolean" | "fmi2GetString" => {
            &[InitializationMode, StepComplete, Terminated, Error]
        }
        "fmi2SetReal" | "fmi2SetInteger" | "fmi2SetBoolean" | "fmi2SetString" => {
            &[Instantiated, InitializationMode, StepComplete]
        }
        "fmi2GetFMUstate"
        | "fmi2SetFMUstate"
        | "fmi2FreeFMUstate"
        | "fmi2SerializedFMUstateSize"
        | "fmi2SerializeFMUstate"
        | "fmi2DeSerializeFMUstate" => &[
            Instantiated,
            InitializationMode,
            StepComplete,
            Terminated,
            Error,
        ],
        "fmi2GetDirectionalDerivative" => &[InitializationMode, StepComplete, Terminated, Error],
        "fmi2SetRealInputDerivatives" => &[Instantiated, InitializationMode, StepComplete],
        "fmi2GetRealOutputDerivatives" => &[StepComplete, Terminated, Error],
        "fmi2CancelStep" => &[], // stepInProgress only
        "fmi2GetStatus"
        | "fmi2GetRealStatus"
        | "fmi2GetIntegerStatus"
        | "fmi2GetBooleanStatus"
        | "fmi2GetStringStatus" => &[StepComplete, Terminated],
        other => panic!("unknown function {other}"),
    };
    states.contains(&state)
}

/// What an allowed call with the well-formed arguments of [`invoke`] returns: the
/// unsupported optional functions fail, status kinds the FMU does not provide are
/// discarded, everything else succeeds.
fn expected_when_allowed(function: &str) -> fmi2Status {
    match function {
        "fmi2GetDirectionalDerivative"
        | "fmi2SetRealInputDerivatives"
        | "fmi2GetRealOutputDerivatives" => ERROR,
        "fmi2GetStatus" | "fmi2GetIntegerStatus" | "fmi2GetStringStatus" => DISCARD,
        _ => OK,
    }
}

/// A saved FMU state and its serialized form, taken right after instantiation.
struct Fixture {
    state: fmi2FMUstate,
    bytes: Vec<u8>,
}

fn drive(inst: &Inst, state: S) {
    let step_to = |target: S| match target {
        S::Instantiated => {}
        S::InitializationMode => {
            assert_eq!(inst.setup_experiment(0.0), OK);
            assert_eq!(inst.enter_initialization_mode(), OK);
        }
        S::StepComplete | S::Terminated | S::Error => {
            assert_eq!(inst.setup_experiment(0.0), OK);
            assert_eq!(inst.enter_initialization_mode(), OK);
            assert_eq!(inst.exit_initialization_mode(), OK);
        }
    };
    step_to(state);
    match state {
        S::Terminated => assert_eq!(inst.terminate(), OK),
        S::Error => assert_eq!(inst.do_step(0.0, -1.0), ERROR),
        _ => {}
    }
    inst.sink.take();
}

/// Calls `function` with well-formed arguments.
fn invoke(inst: &Inst, function: &str, fixture: &Fixture) -> fmi2Status {
    let a = api();
    let c = inst.c;
    let q1 = [vr("q1")];
    let tau1 = [vr("tau1")];
    let mut real = [0.0f64];
    let mut int = [0i32];
    let mut string: [fmi2String; 1] = [ptr::null()];
    let mut status_out: fmi2Status = OK;
    let mut state: fmi2FMUstate = ptr::null_mut();
    let mut size = 0usize;
    let mut buffer = vec![0u8; fixture.bytes.len()];
    let order = [1i32];
    // SAFETY: every pointer refers to a local of the right type and length.
    unsafe {
        match function {
            "fmi2SetDebugLogging" => (a.set_debug_logging)(c, 1, 0, ptr::null()),
            "fmi2SetupExperiment" => (a.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0),
            "fmi2EnterInitializationMode" => (a.enter_initialization_mode)(c),
            "fmi2ExitInitializationMode" => (a.exit_initialization_mode)(c),
            "fmi2Terminate" => (a.terminate)(c),
            "fmi2Reset" => (a.reset)(c),
            "fmi2GetReal" => (a.get_real)(c, q1.as_ptr(), 1, real.as_mut_ptr()),
            "fmi2GetInteger" => {
                let fm = [vr("friction_model")];
                (a.get_integer)(c, fm.as_ptr(), 1, int.as_mut_ptr())
            }
            "fmi2GetBoolean" => {
                let asym = [vr("joint1.asymmetric")];
                (a.get_boolean)(c, asym.as_ptr(), 1, int.as_mut_ptr())
            }
            "fmi2GetString" => (a.get_string)(c, q1.as_ptr(), 0, string.as_mut_ptr()),
            "fmi2SetReal" => (a.set_real)(c, tau1.as_ptr(), 1, [0.5].as_ptr()),
            "fmi2SetInteger" => (a.set_integer)(c, q1.as_ptr(), 0, int.as_ptr()),
            "fmi2SetBoolean" => (a.set_boolean)(c, q1.as_ptr(), 0, int.as_ptr()),
            "fmi2SetString" => (a.set_string)(c, q1.as_ptr(), 0, string.as_ptr()),
            "fmi2GetFMUstate" => (a.get_fmu_state)(c, &mut state),
            "fmi2SetFMUstate" => (a.set_fmu_state)(c, fixture.state),
            "fmi2FreeFMUstate" => (a.free_fmu_state)(c, &mut state),
            "fmi2SerializedFMUstateSize" => {
                (a.serialized_fmu_state_size)(c, fixture.state, &mut size)
            }
            "fmi2SerializeFMUstate" => {
                (a.serialize_fmu_state)(c, fixture.state, buffer.as_mut_ptr().cast(), buffer.len())
            }
            "fmi2DeSerializeFMUstate" => (a.deserialize_fmu_state)(
                c,
                fixture.bytes.as_ptr().cast(),
                fixture.bytes.len(),
                &mut state,
            ),
            "fmi2GetDirectionalDerivative" => (a.get_directional_derivative)(
                c,
                q1.as_ptr(),
                1,
                tau1.as_ptr(),
                1,
                [1.0].as_ptr(),
                real.as_mut_ptr(),
            ),
            "fmi2SetRealInputDerivatives" => {
                (a.set_real_input_derivatives)(c, tau1.as_ptr(), 1, order.as_ptr(), [1.0].as_ptr())
            }
            "fmi2GetRealOutputDerivatives" => (a.get_real_output_derivatives)(
                c,
                q1.as_ptr(),
                1,
                order.as_ptr(),
                real.as_mut_ptr(),
            ),
            "fmi2DoStep" => (a.do_step)(c, 0.0, 1e-3, 0),
            "fmi2CancelStep" => (a.cancel_step)(c),
            "fmi2GetStatus" => (a.get_status)(c, fmi2StatusKind_fmi2DoStepStatus, &mut status_out),
            "fmi2GetRealStatus" => {
                (a.get_real_status)(c, fmi2StatusKind_fmi2LastSuccessfulTime, real.as_mut_ptr())
            }
            "fmi2GetIntegerStatus" => {
                (a.get_integer_status)(c, fmi2StatusKind_fmi2LastSuccessfulTime, int.as_mut_ptr())
            }
            "fmi2GetBooleanStatus" => {
                (a.get_boolean_status)(c, fmi2StatusKind_fmi2Terminated, int.as_mut_ptr())
            }
            "fmi2GetStringStatus" => {
                (a.get_string_status)(c, fmi2StatusKind_fmi2PendingStatus, string.as_mut_ptr())
            }
            other => panic!("unknown function {other}"),
        }
    }
}

fn fixture(inst: &Inst) -> Fixture {
    let (status, state) = inst.get_state();
    assert_eq!(status, OK);
    let (status, bytes) = inst.serialize(state);
    assert_eq!(status, OK);
    Fixture { state, bytes }
}

#[test]
fn every_function_in_every_state_follows_the_standard() {
    let mut forbidden = 0;
    let mut permitted = 0;
    for function in functions() {
        for state in STATES {
            let inst = Inst::new(&format!("sm {function} {state:?}"));
            let fixture = fixture(&inst);
            drive(&inst, state);
            let status = invoke(&inst, function, &fixture);
            let log = inst.sink.take();
            let wrong_state = format!("{function}: not allowed in state {}", state.fmi_name());
            if allowed(function, state) {
                permitted += 1;
                assert_eq!(
                    status,
                    expected_when_allowed(function),
                    "{function} in {state:?}: {log:?}"
                );
                assert!(
                    log.iter()
                        .all(|e| !e.message.contains("not allowed in state")),
                    "{function} in {state:?} refused: {log:?}"
                );
            } else {
                forbidden += 1;
                assert_eq!(status, ERROR, "{function} in {state:?} must fail");
                assert!(
                    log.iter().any(|e| e.status == ERROR
                        && e.category == "logStatusError"
                        && e.message.starts_with(&wrong_state)),
                    "{function} in {state:?}: no log line starting {wrong_state:?}: {log:?}"
                );
                // The instance is now in the error state: stepping is refused as such.
                assert_eq!(inst.do_step(0.0, 1e-3), ERROR);
                let log = inst.sink.take();
                assert!(
                    log.iter().any(|e| e
                        .message
                        .starts_with("fmi2DoStep: not allowed in state error")),
                    "{function} in {state:?} did not lead to the error state: {log:?}"
                );
            }
        }
    }
    // 30 functions × 5 states; 93 combinations are allowed by the standard's table.
    assert_eq!((permitted, forbidden), (93, 57));
}

#[test]
fn reset_leaves_the_error_state() {
    let inst = Inst::new("reset from error");
    drive(&inst, S::Error);
    assert_eq!(inst.reset(), OK);
    inst.initialize();
    assert_eq!(inst.do_step(0.0, 1e-3), OK);
}

#[test]
fn null_and_freed_components_are_refused_without_crashing() {
    let fixture_owner = Inst::new("fixture owner");
    let fixture = fixture(&fixture_owner);
    // A freed instance: its handle must not reach freed memory.
    let freed = Inst::new("freed");
    let freed_handle = freed.c;
    drop(freed);
    for c in [ptr::null_mut(), freed_handle, 0x1234usize as fmi2Component] {
        let fake = Inst::from_handle(c);
        for function in functions() {
            assert_eq!(
                invoke(&fake, function, &fixture),
                ERROR,
                "{function} with {c:?}"
            );
        }
        drop(fake); // fmi2FreeInstance ignores NULL and unknown handles
    }
}

#[test]
fn free_instance_is_accepted_in_every_state() {
    for state in STATES {
        let inst = Inst::new(&format!("free in {state:?}"));
        let _fixture = fixture(&inst);
        drive(&inst, state);
        let c = inst.c;
        drop(inst); // fmi2FreeInstance
        let stale = Inst::from_handle(c);
        assert_eq!(
            stale.do_step(0.0, 1e-3),
            ERROR,
            "freed instance still answers"
        );
        assert!(stale.sink.entries().is_empty());
    }
}

#[test]
fn a_second_instance_with_the_right_guid_still_works_after_errors() {
    let bad = Inst::new("bad");
    drive(&bad, S::Error);
    let name = c"good";
    let good =
        fmi_support::try_instantiate(Some(name), fmi2Type_fmi2CoSimulation, Some(&guid()), false)
            .inst
            .unwrap();
    good.initialize();
    assert_eq!(good.do_step(0.0, 1e-3), OK);
}
