//! A hostile importer (issue 7): random sequences of FMI calls with random arguments (NULL
//! pointers, unknown value references, NaN, zero, negative and huge steps, wrong times,
//! corrupt serialized states, calls in the wrong state) through the C ABI, checked call by
//! call against a model of the FMI 2.0 state machine: the status is the one the standard
//! and the FMU's documented checks prescribe, every fmi2Error is logged (whatever
//! fmi2SetDebugLogging selected), nothing crashes, and a fresh instance afterwards behaves
//! normally.

use crate::fmi_support;

use fmi_support::{api, vr, Inst, DISCARD, ERROR, FATAL, OK, OUTPUTS};
use fmi_sys::fmi2::*;
use plant_fmu::physics::{Plant, PlantConfig};
use proptest::prelude::*;
use std::ptr;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum S {
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
    Error,
}

/// The model's view of one saved FMU state.
#[derive(Clone, Copy, Debug)]
struct Saved {
    state: S,
    time: f64,
    params_valid: bool,
}

#[derive(Clone, Debug)]
struct Model {
    state: S,
    time: f64,
    /// Whether the parameters would pass validation (only `m1` is ever made invalid).
    params_valid: bool,
    saved: Vec<(fmi2FMUstate, Saved)>,
    serialized: Option<(Vec<u8>, Saved)>,
}

#[derive(Clone, Copy, Debug)]
enum Categories {
    All,
    OnlyErrors,
    OnlyCalls,
    Unknown,
    NullEntry,
    NullArray,
}

#[derive(Clone, Copy, Debug)]
enum Target {
    Input,
    Output,
    Parameter,
    Unknown,
}

#[derive(Clone, Copy, Debug)]
enum Time {
    Current,
    Off,
    NaN,
}

#[derive(Clone, Debug)]
enum Op {
    SetDebugLogging(bool, Categories),
    SetupExperiment {
        tolerance: Option<f64>,
        start: f64,
    },
    Enter,
    Exit,
    Terminate,
    Reset,
    GetReal {
        target: Target,
        null_vr: bool,
        null_value: bool,
    },
    SetTorque(f64),
    SetM1(f64),
    SetOutput,
    SetFrictionModel(i32),
    GetStringWithVr,
    DoStep {
        time: Time,
        h: f64,
    },
    GetState,
    SetState(usize),
    SetForeignState,
    FreeState(usize),
    Serialize(usize),
    Deserialize {
        corrupt: bool,
    },
    Unsupported(u8),
    CancelStep,
    Status {
        function: u8,
        kind: u32,
    },
}

fn op() -> impl Strategy<Value = Op> {
    let categories = prop_oneof![
        Just(Categories::All),
        Just(Categories::OnlyErrors),
        Just(Categories::OnlyCalls),
        Just(Categories::Unknown),
        Just(Categories::NullEntry),
        Just(Categories::NullArray),
    ];
    let target = prop_oneof![
        Just(Target::Input),
        Just(Target::Output),
        Just(Target::Parameter),
        Just(Target::Unknown),
    ];
    let time = prop_oneof![8 => Just(Time::Current), 1 => Just(Time::Off), 1 => Just(Time::NaN)];
    let step = prop_oneof![
        8 => Just(1e-3),
        4 => Just(2.5e-4),
        1 => Just(0.0),
        1 => Just(-1e-3),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(0.5),
    ];
    let torque =
        prop_oneof![4 => -20.0..20.0f64, 1 => Just(f64::NAN), 1 => Just(f64::NEG_INFINITY)];
    prop_oneof![
        1 => (any::<bool>(), categories).prop_map(|(on, c)| Op::SetDebugLogging(on, c)),
        1 => (prop_oneof![Just(None), Just(Some(1e-8)), Just(Some(-1.0))], prop_oneof![Just(0.0), Just(f64::NAN)])
            .prop_map(|(tolerance, start)| Op::SetupExperiment { tolerance, start }),
        3 => Just(Op::Enter),
        3 => Just(Op::Exit),
        1 => Just(Op::Terminate),
        2 => Just(Op::Reset),
        1 => (target, any::<bool>(), any::<bool>())
            .prop_map(|(target, a, b)| Op::GetReal { target, null_vr: a && b, null_value: a && !b }),
        3 => torque.prop_map(Op::SetTorque),
        1 => prop_oneof![Just(6.0), Just(-1.0), Just(f64::NAN)].prop_map(Op::SetM1),
        1 => Just(Op::SetOutput),
        1 => (0..6i32).prop_map(Op::SetFrictionModel),
        1 => Just(Op::GetStringWithVr),
        10 => (time, step).prop_map(|(time, h)| Op::DoStep { time, h }),
        3 => Just(Op::GetState),
        3 => any::<usize>().prop_map(Op::SetState),
        1 => Just(Op::SetForeignState),
        1 => any::<usize>().prop_map(Op::FreeState),
        1 => any::<usize>().prop_map(Op::Serialize),
        1 => any::<bool>().prop_map(|corrupt| Op::Deserialize { corrupt }),
        1 => (0..3u8).prop_map(Op::Unsupported),
        1 => Just(Op::CancelStep),
        1 => (0..5u8, 0..6u32).prop_map(|(function, kind)| Op::Status { function, kind }),
    ]
}

fn allowed(op: &Op, s: S) -> bool {
    use S::*;
    let all = matches!(
        s,
        Instantiated | InitializationMode | StepComplete | Terminated | Error
    );
    match op {
        Op::SetDebugLogging(..) | Op::Reset => all,
        Op::SetupExperiment { .. } | Op::Enter => s == Instantiated,
        Op::Exit => s == InitializationMode,
        Op::Terminate | Op::DoStep { .. } => s == StepComplete,
        Op::GetReal { .. } | Op::GetStringWithVr => s != Instantiated,
        Op::SetTorque(_) | Op::SetM1(_) | Op::SetOutput | Op::SetFrictionModel(_) => {
            matches!(s, Instantiated | InitializationMode | StepComplete)
        }
        Op::GetState
        | Op::SetState(_)
        | Op::SetForeignState
        | Op::FreeState(_)
        | Op::Serialize(_)
        | Op::Deserialize { .. } => all,
        Op::Unsupported(0) => s != Instantiated,
        Op::Unsupported(1) => matches!(s, Instantiated | InitializationMode | StepComplete),
        Op::Unsupported(_) => matches!(s, StepComplete | Terminated | Error),
        Op::CancelStep => false,
        Op::Status { .. } => matches!(s, StepComplete | Terminated),
    }
}

/// What the model predicts for an allowed call.
#[derive(Debug, PartialEq, Eq)]
enum Expect {
    Ok,
    Error,
    Discard,
    /// A huge step may fail in the integrator or succeed; both are acceptable.
    OkOrError,
}

fn snapshot(m: &Model) -> Saved {
    Saved {
        state: m.state,
        time: m.time,
        params_valid: m.params_valid,
    }
}

fn restore(m: &mut Model, saved: Saved) {
    m.state = saved.state;
    m.time = saved.time;
    m.params_valid = saved.params_valid;
}

/// Runs `op` on `inst`, returns the status and the model's prediction (updating the model
/// for the success case; the caller applies the error transition).
fn execute(inst: &Inst, m: &mut Model, op: &Op) -> (fmi2Status, Expect) {
    let a = api();
    let c = inst.c;
    let mut real = [0.0f64; 1];
    let mut int = [0i32; 1];
    let allowed_now = allowed(op, m.state);
    // SAFETY (all unsafe blocks below): every pointer passed is NULL on purpose or refers
    // to a local of the announced length.
    let (status, expect) = match op {
        Op::SetDebugLogging(on, cats) => {
            let (status, valid) = unsafe {
                match cats {
                    Categories::All => (
                        (a.set_debug_logging)(c, i32::from(*on), 0, ptr::null()),
                        true,
                    ),
                    Categories::OnlyErrors => {
                        let list = [c"logStatusError".as_ptr()];
                        (
                            (a.set_debug_logging)(c, i32::from(*on), 1, list.as_ptr()),
                            true,
                        )
                    }
                    Categories::OnlyCalls => {
                        let list = [c"logCalls".as_ptr()];
                        (
                            (a.set_debug_logging)(c, i32::from(*on), 1, list.as_ptr()),
                            true,
                        )
                    }
                    Categories::Unknown => {
                        let list = [c"logEverything".as_ptr()];
                        (
                            (a.set_debug_logging)(c, i32::from(*on), 1, list.as_ptr()),
                            false,
                        )
                    }
                    Categories::NullEntry => {
                        let list = [ptr::null()];
                        (
                            (a.set_debug_logging)(c, i32::from(*on), 1, list.as_ptr()),
                            false,
                        )
                    }
                    Categories::NullArray => (
                        (a.set_debug_logging)(c, i32::from(*on), 2, ptr::null()),
                        false,
                    ),
                }
            };
            if allowed_now && valid {
                (status, Expect::Ok)
            } else {
                (status, Expect::Error)
            }
        }
        Op::SetupExperiment { tolerance, start } => {
            let status = unsafe {
                (a.setup_experiment)(
                    c,
                    i32::from(tolerance.is_some()),
                    tolerance.unwrap_or(0.0),
                    *start,
                    0,
                    0.0,
                )
            };
            let valid = start.is_finite() && tolerance.is_none_or(|t| t > 0.0);
            if valid && allowed_now {
                m.time = *start;
            }
            (status, if valid { Expect::Ok } else { Expect::Error })
        }
        Op::Enter => {
            let status = inst.enter_initialization_mode();
            if allowed_now {
                m.state = S::InitializationMode;
            }
            (status, Expect::Ok)
        }
        Op::Exit => {
            let status = inst.exit_initialization_mode();
            if allowed_now && m.params_valid {
                m.state = S::StepComplete;
            }
            (
                status,
                if m.params_valid {
                    Expect::Ok
                } else {
                    Expect::Error
                },
            )
        }
        Op::Terminate => {
            let status = inst.terminate();
            if allowed_now {
                m.state = S::Terminated;
            }
            (status, Expect::Ok)
        }
        Op::Reset => {
            let status = inst.reset();
            if allowed_now {
                m.state = S::Instantiated;
                m.time = 0.0;
                m.params_valid = true;
            }
            (status, Expect::Ok)
        }
        Op::GetReal {
            target,
            null_vr,
            null_value,
        } => {
            let vrs = [match target {
                Target::Input => vr("tau1"),
                Target::Output => vr("tau_f2"),
                Target::Parameter => vr("joint1.beta2"),
                Target::Unknown => 4_000_000,
            }];
            let vr_ptr = if *null_vr { ptr::null() } else { vrs.as_ptr() };
            let value_ptr = if *null_value {
                ptr::null_mut()
            } else {
                real.as_mut_ptr()
            };
            let status = unsafe { (a.get_real)(c, vr_ptr, 1, value_ptr) };
            let ok = !null_vr
                && !null_value
                && match target {
                    Target::Output => m.params_valid,
                    Target::Unknown => false,
                    _ => true,
                };
            (status, if ok { Expect::Ok } else { Expect::Error })
        }
        Op::SetTorque(tau) => (
            inst.set_real(&["tau2"], &[*tau]),
            if tau.is_finite() {
                Expect::Ok
            } else {
                Expect::Error
            },
        ),
        Op::SetM1(value) => {
            let status = inst.set_real(&["m1"], &[*value]);
            let ok = value.is_finite() && m.state != S::StepComplete;
            if ok && allowed_now {
                m.params_valid = *value > 0.0;
            }
            (status, if ok { Expect::Ok } else { Expect::Error })
        }
        Op::SetOutput => (inst.set_real(&["dq1"], &[0.0]), Expect::Error),
        Op::SetFrictionModel(code) => {
            let status = inst.set_integer(&["friction_model"], &[*code]);
            let ok = (1..=4).contains(code) && m.state != S::StepComplete;
            (status, if ok { Expect::Ok } else { Expect::Error })
        }
        Op::GetStringWithVr => {
            let vrs = [vr("q1")];
            let mut out = [ptr::null::<fmi2Char>()];
            let status = unsafe { (a.get_string)(c, vrs.as_ptr(), 1, out.as_mut_ptr()) };
            (status, Expect::Error)
        }
        Op::DoStep { time, h } => {
            let t = match time {
                Time::Current => m.time,
                Time::Off => m.time + 0.5,
                Time::NaN => f64::NAN,
            };
            let status = inst.do_step(t, *h);
            let valid = matches!(time, Time::Current) && h.is_finite() && *h > 0.0;
            if valid && allowed_now && status == OK {
                m.time = t + h;
            }
            let expect = match valid {
                false => Expect::Error,
                true if *h >= 0.5 => Expect::OkOrError,
                true => Expect::Ok,
            };
            (status, expect)
        }
        Op::GetState => {
            let (status, handle) = inst.get_state();
            if allowed_now && status == OK {
                m.saved.push((handle, snapshot(m)));
            }
            (status, Expect::Ok)
        }
        Op::SetState(i) => match m.saved.get(i % m.saved.len().max(1)).copied() {
            Some((handle, saved)) => {
                let status = inst.set_state(handle);
                if allowed_now {
                    restore(m, saved);
                }
                (status, Expect::Ok)
            }
            None => (inst.set_state(ptr::null_mut()), Expect::Error),
        },
        Op::SetForeignState => (
            inst.set_state(0xdead_0000usize as fmi2FMUstate),
            Expect::Error,
        ),
        Op::FreeState(i) => {
            if m.saved.is_empty() {
                let mut null: fmi2FMUstate = ptr::null_mut();
                (inst.free_state(&mut null), Expect::Ok)
            } else {
                let index = i % m.saved.len();
                let mut handle = m.saved[index].0;
                let status = inst.free_state(&mut handle);
                if allowed_now {
                    m.saved.remove(index);
                }
                (status, Expect::Ok)
            }
        }
        Op::Serialize(i) => match m.saved.get(i % m.saved.len().max(1)).copied() {
            Some((handle, saved)) => {
                let (status, bytes) = inst.serialize(handle);
                if allowed_now && status == OK {
                    m.serialized = Some((bytes, saved));
                }
                (status, Expect::Ok)
            }
            None => (inst.serialize(ptr::null_mut()).0, Expect::Error),
        },
        Op::Deserialize { corrupt } => {
            let (mut bytes, saved) = m.serialized.clone().unwrap_or((Vec::new(), snapshot(m)));
            let valid = !bytes.is_empty() && !corrupt;
            if *corrupt && !bytes.is_empty() {
                let middle = bytes.len() / 2;
                bytes[middle] ^= 0x55;
            }
            let (status, handle) = inst.deserialize(&bytes);
            if allowed_now && valid && status == OK {
                m.saved.push((handle, saved));
            }
            (status, if valid { Expect::Ok } else { Expect::Error })
        }
        Op::Unsupported(which) => {
            let vrs = [vr("q1")];
            let order = [1];
            let status = unsafe {
                match which {
                    0 => (a.get_directional_derivative)(
                        c,
                        vrs.as_ptr(),
                        1,
                        vrs.as_ptr(),
                        1,
                        [1.0].as_ptr(),
                        real.as_mut_ptr(),
                    ),
                    1 => (a.set_real_input_derivatives)(
                        c,
                        vrs.as_ptr(),
                        1,
                        order.as_ptr(),
                        [1.0].as_ptr(),
                    ),
                    _ => (a.get_real_output_derivatives)(
                        c,
                        vrs.as_ptr(),
                        1,
                        order.as_ptr(),
                        real.as_mut_ptr(),
                    ),
                }
            };
            (status, Expect::Error)
        }
        Op::CancelStep => (unsafe { (a.cancel_step)(c) }, Expect::Error),
        Op::Status { function, kind } => {
            let mut status_out = OK;
            let mut string = ptr::null::<fmi2Char>();
            let status = unsafe {
                match function {
                    0 => (a.get_status)(c, *kind, &mut status_out),
                    1 => (a.get_real_status)(c, *kind, real.as_mut_ptr()),
                    2 => (a.get_integer_status)(c, *kind, int.as_mut_ptr()),
                    3 => (a.get_boolean_status)(c, *kind, int.as_mut_ptr()),
                    _ => (a.get_string_status)(c, *kind, &mut string),
                }
            };
            let expect = match (function, *kind) {
                (_, k) if k > fmi2StatusKind_fmi2Terminated => Expect::Error,
                (1, k) if k == fmi2StatusKind_fmi2LastSuccessfulTime => Expect::Ok,
                (3, k) if k == fmi2StatusKind_fmi2Terminated => Expect::Ok,
                _ => Expect::Discard,
            };
            (status, expect)
        }
    };
    if allowed_now {
        (status, expect)
    } else {
        (status, Expect::Error)
    }
}

/// A fresh instance steps exactly like the plant library.
fn fresh_instance_behaves_normally() {
    let inst = Inst::new("fresh after fuzzing");
    inst.initialize();
    let mut plant = Plant::new(PlantConfig::default()).unwrap();
    for k in 0..5 {
        let tau = [3.0, -1.0];
        assert_eq!(inst.set_real(&["tau1", "tau2"], &tau), OK);
        assert_eq!(inst.do_step(k as f64 * 1e-3, 1e-3), OK);
        plant.step(tau, 1e-3).unwrap();
        let o = plant.outputs(tau);
        let (_, got) = inst.get_real(&OUTPUTS);
        assert_eq!(
            got,
            [o.q[0], o.q[1], o.dq[0], o.dq[1], o.tau_f[0], o.tau_f[1]]
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn random_call_sequences_follow_the_state_machine(
        initialized in any::<bool>(),
        ops in prop::collection::vec(op(), 1..60),
    ) {
        let inst = Inst::new("hostile importer");
        if initialized {
            inst.initialize();
        }
        let mut m = Model {
            state: if initialized { S::StepComplete } else { S::Instantiated },
            time: 0.0,
            params_valid: true,
            saved: Vec::new(),
            serialized: None,
        };
        for (i, op) in ops.iter().enumerate() {
            let before = m.clone();
            inst.sink.take();
            let (status, expect) = execute(&inst, &mut m, op);
            prop_assert_ne!(status, FATAL, "call {} {:?}", i, op);
            let matches = match expect {
                Expect::Ok => status == OK,
                Expect::Error => status == ERROR,
                Expect::Discard => status == DISCARD,
                Expect::OkOrError => status == OK || status == ERROR,
            };
            let log = inst.sink.take();
            prop_assert!(matches, "call {} {:?} in {:?}: status {} expected {:?}; log {:?}", i, op, before.state, status, expect, log);
            if status == ERROR {
                m.state = S::Error;
                prop_assert!(
                    log.iter().any(|e| e.status == ERROR && e.category == "logStatusError"),
                    "call {} {:?}: fmi2Error without a log line: {:?}", i, op, log
                );
            }
        }
        drop(inst);
        fresh_instance_behaves_normally();
    }
}
