//! Bad arguments through the C ABI: each returns fmi2Error (or NULL from fmi2Instantiate) and
//! logs a message that names the problem.

use crate::fmi_support;

use fmi_support::{api, guid, try_instantiate, vr, Inst, ERROR, OK};
use fmi_sys::fmi2::*;
use std::ffi::CString;
use std::ptr;

/// Asserts that exactly one error was logged and that it contains every fragment.
fn assert_error(inst: &Inst, fragments: &[&str]) {
    let errors = inst.take_errors();
    assert_eq!(errors.len(), 1, "expected one error, got {errors:?}");
    for fragment in fragments {
        assert!(
            errors[0].contains(fragment),
            "error {:?} lacks {fragment:?}",
            errors[0]
        );
    }
}

#[test]
fn instantiate_rejects_bad_arguments_with_a_logged_reason() {
    let name = c"bad instantiate";
    let wrong_guid = c"{00000000-1111-2222-3333-444444444444}";
    let cases: [(Option<&std::ffi::CStr>, fmi2Type, Option<CString>, &str); 5] = [
        (
            None,
            fmi2Type_fmi2CoSimulation,
            Some(guid()),
            "instanceName is NULL",
        ),
        (
            Some(c" "),
            fmi2Type_fmi2CoSimulation,
            Some(guid()),
            "instanceName is empty",
        ),
        (
            Some(name),
            fmi2Type_fmi2ModelExchange,
            Some(guid()),
            "only Co-Simulation",
        ),
        (
            Some(name),
            fmi2Type_fmi2CoSimulation,
            None,
            "fmuGUID is NULL",
        ),
        (
            Some(name),
            fmi2Type_fmi2CoSimulation,
            Some(wrong_guid.to_owned()),
            "does not match this binary's GUID",
        ),
    ];
    for (name, fmu_type, guid, fragment) in cases {
        let result = try_instantiate(name, fmu_type, guid.as_deref(), false);
        assert!(result.inst.is_none(), "{fragment}: an instance was created");
        assert!(
            result
                .log
                .iter()
                .any(|e| e.status == ERROR && e.message.contains(fragment)),
            "{fragment}: {:?}",
            result.log
        );
    }
}

#[test]
fn instantiate_without_callbacks_returns_null() {
    let sink = fmi_support::Sink::new();
    let mut callbacks = sink.callbacks();
    // SAFETY: valid strings; NULL callbacks pointer.
    let c = unsafe {
        (api().instantiate)(
            c"no callbacks".as_ptr(),
            fmi2Type_fmi2CoSimulation,
            guid().as_ptr(),
            ptr::null(),
            ptr::null(),
            0,
            0,
        )
    };
    assert!(c.is_null());
    callbacks.logger = None;
    // SAFETY: valid strings and callbacks without logger.
    let c = unsafe {
        (api().instantiate)(
            c"no logger".as_ptr(),
            fmi2Type_fmi2CoSimulation,
            guid().as_ptr(),
            ptr::null(),
            &*callbacks,
            0,
            0,
        )
    };
    assert!(c.is_null());
}

#[test]
fn null_arrays_with_elements_are_refused() {
    let inst = Inst::new("null arrays");
    inst.initialize();
    let vrs = [vr("q1")];
    let mut out = [0.0];
    // SAFETY: NULL pointers with nvr = 1 are what is tested; the FMU must not read them.
    let statuses = unsafe {
        [
            (api().get_real)(inst.c, ptr::null(), 1, out.as_mut_ptr()),
            (api().get_real)(inst.c, vrs.as_ptr(), 1, ptr::null_mut()),
        ]
    };
    assert_eq!(statuses[0], ERROR);
    assert_eq!(statuses[1], ERROR);
    let errors = inst.take_errors();
    assert!(errors[0].contains("fmi2GetReal: vr is NULL"), "{errors:?}");
    assert!(
        errors[1].contains("fmi2GetReal: value is NULL"),
        "{errors:?}"
    );

    let inst = Inst::new("null values");
    // SAFETY: as above.
    let status = unsafe { (api().set_real)(inst.c, vrs.as_ptr(), 1, ptr::null()) };
    assert_eq!(status, ERROR);
    assert_error(&inst, &["fmi2SetReal", "value is NULL"]);

    // nvr = 0 with NULL arrays is a valid empty call.
    let inst = Inst::new("empty");
    inst.initialize();
    // SAFETY: nothing is read or written for nvr = 0.
    let status = unsafe { (api().get_real)(inst.c, ptr::null(), 0, ptr::null_mut()) };
    assert_eq!(status, OK);
}

#[test]
fn unknown_and_mistyped_value_references_are_named() {
    let inst = Inst::new("unknown vr");
    inst.initialize();
    let (status, _) = inst.get_real_vr(&[9999]);
    assert_eq!(status, ERROR);
    assert_error(&inst, &["unknown value reference 9999"]);

    // A bad reference after good ones: every reference is checked before any value is
    // written, so the caller's array keeps what it held (NaN here).
    let inst = Inst::new("late unknown vr");
    inst.initialize();
    let (status, values) = inst.get_real_vr(&[vr("q1"), vr("m1"), 9999]);
    assert_eq!(status, ERROR);
    assert!(values.iter().all(|v| v.is_nan()), "{values:?}");
    assert_error(&inst, &["unknown value reference 9999"]);

    let inst = Inst::new("mistyped vr");
    inst.initialize();
    let (status, _) = inst.get_integer(&["q1"]);
    assert_eq!(status, ERROR);
    assert_error(&inst, &["(q1) is a Real variable, not Integer"]);

    let inst = Inst::new("string vr");
    let vrs = [vr("m1")];
    let values = [c"x".as_ptr()];
    // SAFETY: arrays of one element.
    let status = unsafe { (api().set_string)(inst.c, vrs.as_ptr(), 1, values.as_ptr()) };
    assert_eq!(status, ERROR);
    assert_error(&inst, &["(m1) is a Real variable, not String"]);
}

#[test]
fn non_finite_inputs_and_parameters_are_refused() {
    for value in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let inst = Inst::new("nan torque");
        inst.initialize();
        assert_eq!(inst.set_real(&["tau2"], &[value]), ERROR);
        assert_error(
            &inst,
            &["fmi2SetReal", "tau2", &value.to_string(), "not a finite"],
        );
    }
    let inst = Inst::new("nan parameter");
    assert_eq!(inst.set_real(&["joint2.beta1"], &[f64::NAN]), ERROR);
    assert_error(&inst, &["joint2.beta1 = NaN"]);
}

#[test]
fn a_failing_multi_value_set_changes_nothing() {
    let inst = Inst::new("atomic set");
    assert_eq!(inst.set_real(&["m1", "tau1"], &[7.0, 0.25]), OK);
    // Second element fails: neither m1 nor tau1 may change.
    assert_eq!(inst.set_real(&["m1", "q1"], &[8.0, 1.0]), ERROR);
    assert_error(&inst, &["q1 is an output and cannot be set"]);
    // Values can still be read in the error state: both are unchanged.
    assert_eq!(inst.get_real(&["m1", "tau1"]), (OK, vec![7.0, 0.25]));
    assert_eq!(inst.reset(), OK);
    // After reset the start values are back.
    assert_eq!(inst.enter_initialization_mode(), OK);
    let (_, m1) = inst.get_real(&["m1"]);
    assert_eq!(m1, [plant_fmu::physics::PlantConfig::default().arm.m1]);
}

#[test]
fn bad_steps_are_refused() {
    let h = 1e-3;
    let cases: [(f64, f64, &str); 6] = [
        (0.0, 0.0, "communicationStepSize = 0 must be positive"),
        (0.0, -h, "communicationStepSize = -0.001 must be positive"),
        (0.0, f64::NAN, "communicationStepSize = NaN"),
        (0.0, f64::INFINITY, "communicationStepSize = inf"),
        (f64::NAN, h, "currentCommunicationPoint = NaN is not finite"),
        (
            0.5,
            h,
            "currentCommunicationPoint = 0.5 does not match the instance time 0",
        ),
    ];
    for (t, step, fragment) in cases {
        let inst = Inst::new("bad step");
        inst.initialize();
        assert_eq!(inst.do_step(t, step), ERROR, "{fragment}");
        assert_error(&inst, &["fmi2DoStep", fragment]);
    }
}

#[test]
fn the_communication_point_tolerance_is_relative() {
    let inst = Inst::new("tolerance");
    inst.initialize();
    let h = 0.25;
    // The instance time after four steps is 1.0 exactly; masters that accumulate t += h in
    // another order, or compute t = k h, differ by a few ulps, far below the 1e-9 tolerance.
    let mut t = 0.0;
    for _ in 0..4 {
        assert_eq!(inst.do_step(t, h), OK);
        t += h;
    }
    let tol = plant_fmu::fmi::TIME_TOLERANCE;
    assert_eq!(inst.do_step(1.0 + 0.5 * tol, h), OK);
    let t = 1.0 + 0.5 * tol + h; // the instance time is currentCommunicationPoint + h
    assert_eq!(inst.do_step(t + 3.0 * tol * t, h), ERROR);
    assert_error(&inst, &["does not match the instance time"]);
}

#[test]
fn stepping_past_the_stop_time_is_refused() {
    let inst = Inst::new("stop time");
    // SAFETY: valid component.
    let status = unsafe { (api().setup_experiment)(inst.c, 0, 0.0, 0.0, 1, 2e-3) };
    assert_eq!(status, OK);
    assert_eq!(inst.enter_initialization_mode(), OK);
    assert_eq!(inst.exit_initialization_mode(), OK);
    assert_eq!(inst.do_step(0.0, 1e-3), OK);
    assert_eq!(inst.do_step(1e-3, 1e-3), OK);
    assert_eq!(inst.do_step(2e-3, 1e-3), ERROR);
    assert_error(&inst, &["goes past stopTime = 0.002"]);
}

#[test]
fn fixed_parameters_and_outputs_cannot_be_set_after_initialization() {
    let inst = Inst::new("fixed after init");
    inst.initialize();
    assert_eq!(inst.set_real(&["l2"], &[0.5]), ERROR);
    assert_error(
        &inst,
        &["l2 is a fixed parameter and cannot be set after initialization"],
    );

    let inst = Inst::new("enum after init");
    inst.initialize();
    assert_eq!(inst.set_integer(&["stiction"], &[2]), ERROR);
    assert_error(&inst, &["stiction is a fixed parameter"]);

    let inst = Inst::new("set output");
    assert_eq!(inst.set_real(&["tau_f1"], &[1.0]), ERROR);
    assert_error(&inst, &["tau_f1 is an output and cannot be set"]);
}

#[test]
fn enumeration_values_must_be_items() {
    let inst = Inst::new("bad enum");
    assert_eq!(inst.set_integer(&["friction_model"], &[7]), ERROR);
    assert_error(
        &inst,
        &[
            "friction_model = 7 is not an item of FrictionModel",
            "2 coulomb_viscous",
        ],
    );
}

#[test]
fn invalid_parameters_are_named_when_initialization_ends() {
    for (name, value) in [
        ("m1", -1.0),
        ("l2", 0.0),
        ("joint2.beta1", -0.5),
        ("solver.rtol", 0.0),
    ] {
        let inst = Inst::new("invalid parameter");
        assert_eq!(
            inst.set_real(&[name], &[value]),
            OK,
            "{name} is accepted until checked"
        );
        assert_eq!(inst.setup_experiment(0.0), OK);
        assert_eq!(inst.enter_initialization_mode(), OK);
        // Outputs of initialization mode need a valid plant: the same error.
        let (status, _) = inst.get_real(&["q1"]);
        assert_eq!(status, ERROR);
        assert_error(&inst, &["fmi2GetReal", name]);
        assert_eq!(inst.reset(), OK);
        assert_eq!(inst.set_real(&[name], &[value]), OK);
        assert_eq!(inst.enter_initialization_mode(), OK);
        assert_eq!(inst.exit_initialization_mode(), ERROR);
        assert_error(
            &inst,
            &["fmi2ExitInitializationMode", &format!("{name} = {value}")],
        );
    }
}

#[test]
fn parameters_whose_derived_quantities_overflow_are_refused_at_initialization() {
    for (assignments, derived) in [
        (
            &[("m1", 1e308)][..],
            "(m1 + m2)·g·(l1 + l2) (largest gravity torque) = inf",
        ),
        (
            &[("l1", 1e300), ("m1", 1e300)][..],
            "(largest inertia term M11) = inf",
        ),
        (
            &[("m2", 1e160)][..],
            "(inertia determinant, M22 = m2·l2²) = inf",
        ),
        (
            &[("joint1.alpha0", 1e308), ("joint1.alpha1", 1e308)][..],
            "joint1.alpha0 + alpha1 + alpha2 (Stribeck friction level) = inf",
        ),
    ] {
        let inst = Inst::new("derived overflow");
        for (name, value) in assignments {
            assert_eq!(
                inst.set_real(&[name], &[*value]),
                OK,
                "{name} alone is finite"
            );
        }
        assert_eq!(inst.setup_experiment(0.0), OK);
        assert_eq!(inst.enter_initialization_mode(), OK);
        assert_eq!(inst.exit_initialization_mode(), ERROR, "{assignments:?}");
        assert_error(
            &inst,
            &["fmi2ExitInitializationMode", derived, "must be finite"],
        );
    }
}

#[test]
fn setup_experiment_checks_its_arguments() {
    let cases: [(i32, f64, f64, i32, f64, &str); 3] = [
        (
            1,
            -1e-6,
            0.0,
            0,
            0.0,
            "tolerance = -0.000001 must be positive",
        ),
        (0, 0.0, f64::NAN, 0, 0.0, "startTime = NaN"),
        (
            0,
            0.0,
            1.0,
            1,
            0.5,
            "stopTime = 0.5 must be finite and not before startTime = 1",
        ),
    ];
    for (tol_defined, tol, start, stop_defined, stop, fragment) in cases {
        let inst = Inst::new("setup");
        // SAFETY: valid component.
        let status = unsafe {
            (api().setup_experiment)(inst.c, tol_defined, tol, start, stop_defined, stop)
        };
        assert_eq!(status, ERROR, "{fragment}");
        assert_error(&inst, &["fmi2SetupExperiment", fragment]);
    }
}

#[test]
fn unsupported_functions_say_why() {
    let cases = [
        "providesDirectionalDerivative is false",
        "canInterpolateInputs is false",
        "maxOutputDerivativeOrder is 0",
    ];
    for (i, fragment) in cases.iter().enumerate() {
        let inst = Inst::new("unsupported");
        inst.initialize();
        let vrs = [vr("q1")];
        let order = [1];
        let mut out = [0.0];
        // SAFETY: arrays of one element.
        let status = unsafe {
            match i {
                0 => (api().get_directional_derivative)(
                    inst.c,
                    vrs.as_ptr(),
                    1,
                    vrs.as_ptr(),
                    1,
                    [1.0].as_ptr(),
                    out.as_mut_ptr(),
                ),
                1 => (api().set_real_input_derivatives)(
                    inst.c,
                    vrs.as_ptr(),
                    1,
                    order.as_ptr(),
                    [1.0].as_ptr(),
                ),
                _ => (api().get_real_output_derivatives)(
                    inst.c,
                    vrs.as_ptr(),
                    1,
                    order.as_ptr(),
                    out.as_mut_ptr(),
                ),
            }
        };
        assert_eq!(status, ERROR);
        assert_error(&inst, &["not supported", fragment]);
    }
}

#[test]
fn status_queries() {
    let inst = Inst::new("status");
    inst.initialize();
    let h = 1e-3;
    for k in 0..3 {
        assert_eq!(inst.do_step(f64::from(k) * h, h), OK);
    }
    let mut time = 0.0;
    let mut flag = -1;
    let mut status = OK;
    // SAFETY: pointers to locals.
    unsafe {
        let a = api();
        assert_eq!(
            (a.get_real_status)(inst.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut time),
            OK
        );
        assert_eq!(
            (a.get_boolean_status)(inst.c, fmi2StatusKind_fmi2Terminated, &mut flag),
            OK
        );
        assert_eq!(
            (a.get_status)(inst.c, fmi2StatusKind_fmi2DoStepStatus, &mut status),
            fmi2Status_fmi2Discard
        );
        assert_eq!((a.get_real_status)(inst.c, 77, &mut time), ERROR);
    }
    // The instance time is the last communication point plus the step.
    assert_eq!(time, 2.0 * h + h);
    assert_eq!(flag, 0);
    let log = inst.sink.take();
    assert!(
        log.iter().any(|e| e.status == fmi2Status_fmi2Discard
            && e.message.contains("never returns fmi2Pending")),
        "{log:?}"
    );
    assert!(
        log.iter()
            .any(|e| e.status == ERROR && e.message.contains("77 is not an fmi2StatusKind")),
        "{log:?}"
    );
}

#[test]
fn fmu_state_arguments_are_checked() {
    let inst = Inst::new("state args");
    // SAFETY: NULL out-pointer.
    let status = unsafe { (api().get_fmu_state)(inst.c, ptr::null_mut()) };
    assert_eq!(status, ERROR);
    assert_error(&inst, &["fmi2GetFMUstate: FMUstate is NULL"]);

    let inst = Inst::new("made-up state");
    assert_eq!(inst.set_state(0x4242usize as fmi2FMUstate), ERROR);
    assert_error(&inst, &["not created by this instance"]);

    // A state of another instance is not this instance's (move states with serialization).
    let owner = Inst::new("owner");
    let (_, foreign) = owner.get_state();
    let inst = Inst::new("borrower");
    assert_eq!(inst.set_state(foreign), ERROR);
    assert_error(&inst, &["not created by this instance"]);

    // Freeing NULL is ignored; freeing twice is refused.
    let inst = Inst::new("double free");
    let mut null: fmi2FMUstate = ptr::null_mut();
    assert_eq!(inst.free_state(&mut null), OK);
    let (_, mut state) = inst.get_state();
    let copy = state;
    assert_eq!(inst.free_state(&mut state), OK);
    assert!(state.is_null(), "fmi2FreeFMUstate sets the handle to NULL");
    let mut again = copy;
    assert_eq!(inst.free_state(&mut again), ERROR);
    assert_error(&inst, &["already freed"]);

    // A buffer smaller than fmi2SerializedFMUstateSize.
    let inst = Inst::new("small buffer");
    let (_, state) = inst.get_state();
    let mut buffer = [0u8; 8];
    // SAFETY: buffer of 8 bytes.
    let status = unsafe {
        (api().serialize_fmu_state)(inst.c, state, buffer.as_mut_ptr().cast(), buffer.len())
    };
    assert_eq!(status, ERROR);
    assert_error(&inst, &["size = 8 is smaller than the serialized state"]);
}

#[test]
fn user_text_never_becomes_a_format_string() {
    // If the FMU passed text as the printf format, "%s%s%s%n" would read and write through
    // garbage varargs; passed as "%s" data it arrives verbatim.
    let inst = Inst::new("format %s%n%d");
    let categories = [c"%s%s%s%n".as_ptr()];
    // SAFETY: one valid category string.
    let status = unsafe { (api().set_debug_logging)(inst.c, 1, 1, categories.as_ptr()) };
    assert_eq!(status, ERROR);
    let log = inst.sink.take();
    assert_eq!(log.len(), 1, "{log:?}");
    assert_eq!(log[0].instance, "format %s%n%d");
    assert!(
        log[0].message.contains("'%s%s%s%n' is not a log category"),
        "{log:?}"
    );
}

#[test]
fn debug_logging_follows_the_categories() {
    let name = c"logging";
    let inst = try_instantiate(Some(name), fmi2Type_fmi2CoSimulation, Some(&guid()), true)
        .inst
        .unwrap();
    // loggingOn: every call is logged under logCalls.
    inst.initialize();
    let calls: Vec<_> = inst
        .sink
        .take()
        .into_iter()
        .filter(|e| e.category == "logCalls")
        .collect();
    let names: Vec<&str> = calls
        .iter()
        .map(|e| e.message.split('(').next().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "fmi2Instantiate",
            "fmi2SetupExperiment",
            "fmi2EnterInitializationMode",
            "fmi2ExitInitializationMode"
        ]
    );
    assert!(calls.iter().all(|e| e.status == OK));

    // Only errors: calls are no longer logged, errors are.
    let only_errors = [c"logStatusError".as_ptr()];
    // SAFETY: one valid category string.
    let status = unsafe { (api().set_debug_logging)(inst.c, 1, 1, only_errors.as_ptr()) };
    assert_eq!(status, OK);
    inst.sink.take();
    assert_eq!(inst.do_step(0.0, 1e-3), OK);
    assert!(inst.sink.take().is_empty());
    assert_eq!(inst.do_step(0.0, 1e-3), ERROR); // wrong time: now 1e-3
    let log = inst.sink.take();
    assert_eq!(log.len(), 1);
    assert_eq!(log[0].category, "logStatusError");

    // Only calls: no other debug message, but the reason of an error still comes.
    let only_calls = [c"logCalls".as_ptr()];
    // SAFETY: one valid category string.
    let status = unsafe { (api().set_debug_logging)(inst.c, 1, 1, only_calls.as_ptr()) };
    assert_eq!(status, OK);
    inst.sink.take();
    assert_eq!(inst.do_step(0.0, 1e-3), ERROR); // the instance is in the error state
    let categories: Vec<_> = inst.sink.take().into_iter().map(|e| e.category).collect();
    assert_eq!(categories, ["logCalls", "logStatusError"]);

    // Logging off: no debug message at all, errors still (they are not debug logging).
    let inst = Inst::new("quiet");
    // SAFETY: no categories.
    let status = unsafe { (api().set_debug_logging)(inst.c, 0, 0, ptr::null()) };
    assert_eq!(status, OK);
    inst.initialize();
    assert!(inst.sink.take().is_empty());
    assert_eq!(inst.do_step(0.5, 1e-3), ERROR); // wrong time: now 0
    let log = inst.sink.take();
    assert_eq!(log.len(), 1, "{log:?}");
    assert_eq!(log[0].category, "logStatusError");

    // A NULL category entry is refused.
    let inst = Inst::new("null category");
    let categories = [ptr::null()];
    // SAFETY: one (NULL) entry.
    let status = unsafe { (api().set_debug_logging)(inst.c, 1, 1, categories.as_ptr()) };
    assert_eq!(status, ERROR);
    assert_error(&inst, &["categories[0] is NULL"]);
}
