//! FMU states through the C ABI: save/restore and serialize/deserialize reproduce the
//! simulation bit for bit; damaged serialized states are rejected with a reason; reset;
//! independence of instances (interleaved and in parallel threads).

use crate::fmi_support;

use fmi_support::{api, Inst, ERROR, OK, OUTPUTS};
use plant_fmu::physics::{Plant, PlantConfig};

const H: f64 = 1e-3;

fn torque(k: usize, phase: f64) -> [f64; 2] {
    let t = k as f64 * H;
    [
        10.0 * (9.0 * t + phase).sin(),
        -4.0 * (5.0 * t + 2.0 * phase).cos() + 1.0,
    ]
}

fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

/// Steps `inst` from step index `from` to `to` with `torque(k, phase)`, returning the
/// outputs after each step as bit patterns.
fn run(inst: &Inst, from: usize, to: usize, phase: f64) -> Vec<Vec<u64>> {
    (from..to)
        .map(|k| {
            assert_eq!(inst.set_real(&["tau1", "tau2"], &torque(k, phase)), OK);
            assert_eq!(
                inst.do_step(k as f64 * H, H),
                OK,
                "{:?}",
                inst.sink.entries()
            );
            let (status, out) = inst.get_real(&OUTPUTS);
            assert_eq!(status, OK);
            bits(&out)
        })
        .collect()
}

/// An initialized instance with non-default parameters, stepped to step index 40.
fn configured_instance(name: &str) -> Inst {
    let inst = Inst::new(name);
    assert_eq!(inst.set_integer(&["friction_model"], &[2]), OK);
    assert_eq!(inst.set_real(&["m2", "joint2.fc"], &[2.5, 1.5]), OK);
    inst.initialize();
    run(&inst, 0, 40, 0.0);
    inst
}

#[test]
fn restoring_a_state_repeats_the_trajectory_bit_for_bit() {
    let inst = configured_instance("restore");
    let (status, state) = inst.get_state();
    assert_eq!(status, OK);
    let first = run(&inst, 40, 120, 0.0);
    assert_eq!(inst.set_state(state), OK);
    let second = run(&inst, 40, 120, 0.0);
    assert_eq!(first, second);
    // Different inputs after the restore give a different trajectory (the test can fail).
    assert_eq!(inst.set_state(state), OK);
    assert_ne!(run(&inst, 40, 120, 1.0), first);
}

#[test]
fn get_fmu_state_into_an_existing_state_overwrites_it() {
    let inst = configured_instance("overwrite");
    let (_, mut state) = inst.get_state();
    let original = state;
    run(&inst, 40, 60, 0.0);
    // SAFETY: pointer to a local holding a handle of this instance.
    let status = unsafe { (fmi_support::api().get_fmu_state)(inst.c, &mut state) };
    assert_eq!(status, OK);
    assert_eq!(state, original, "the same handle is reused");
    let expected = run(&inst, 60, 80, 0.0);
    assert_eq!(inst.set_state(state), OK);
    assert_eq!(run(&inst, 60, 80, 0.0), expected);
}

#[test]
fn a_serialized_state_continues_identically_in_another_instance() {
    let source = configured_instance("serialize source");
    let (_, state) = source.get_state();
    let (status, bytes) = source.serialize(state);
    assert_eq!(status, OK);
    let expected = run(&source, 40, 120, 0.0);

    // A fresh instance with default parameters, never initialized.
    let target = Inst::new("serialize target");
    let (status, restored) = target.deserialize(&bytes);
    assert_eq!(status, OK, "{:?}", target.sink.entries());
    assert_eq!(target.set_state(restored), OK);
    // It took over the parameters and the step-complete state of the source.
    assert_eq!(target.get_real(&["m2", "joint2.fc"]), (OK, vec![2.5, 1.5]));
    assert_eq!(target.get_integer(&["friction_model"]), (OK, vec![2]));
    assert_eq!(run(&target, 40, 120, 0.0), expected);

    // Serializing the restored state again gives the same bytes.
    let (_, again) = target.serialize(restored);
    assert_eq!(again, bytes);
}

fn fnv1a128(bytes: &[u8]) -> u128 {
    // Reference FNV-1a, 128 bit (offset basis and prime from the FNV specification).
    let mut hash: u128 = 0x6c62272e07bb014262b821756295c58d;
    for &b in bytes {
        hash ^= u128::from(b);
        hash = hash.wrapping_mul(0x0000000001000000000000000000013B);
    }
    hash
}

/// Replaces the trailing checksum after a deliberate change.
fn reseal(bytes: &mut [u8]) {
    let n = bytes.len() - 16;
    let sum = fnv1a128(&bytes[..n]);
    bytes[n..].copy_from_slice(&sum.to_le_bytes());
}

/// Offset of the body: magic (8), version (2), GUID length (4), GUID, body length (4).
fn body_offset(bytes: &[u8]) -> usize {
    let guid_len = u32::from_le_bytes(bytes[10..14].try_into().unwrap()) as usize;
    14 + guid_len + 4
}

fn rejected(bytes: &[u8], fragment: &str) {
    let inst = Inst::new("deserialize damaged");
    let (status, _) = inst.deserialize(bytes);
    assert_eq!(status, ERROR, "{fragment}: accepted");
    let errors = inst.take_errors();
    assert!(
        errors
            .iter()
            .any(|e| e.contains("fmi2DeSerializeFMUstate") && e.contains(fragment)),
        "expected {fragment:?}, got {errors:?}"
    );
}

#[test]
fn damaged_serialized_states_are_rejected_with_a_reason() {
    let inst = configured_instance("damage source");
    let (_, state) = inst.get_state();
    let (_, good) = inst.serialize(state);

    rejected(&[], "truncated");
    for len in [7, 9, 20, good.len() / 2, good.len() - 1] {
        rejected(&good[..len], "truncated");
    }
    let mut longer = good.clone();
    longer.push(0);
    rejected(&longer, "1 trailing bytes");

    let mut magic = good.clone();
    magic[0] = b'X';
    rejected(&magic, "wrong magic");

    let mut version = good.clone();
    version[8] = 2;
    rejected(&version, "format version 2; this FMU reads version 1");

    let mut guid = good.clone();
    guid[15] ^= 0x01; // first GUID character after '{'
    rejected(&guid, "belongs to model GUID");

    // Flipping any single bit of the body is caught by the checksum.
    let body = body_offset(&good);
    for pos in (body..good.len() - 16).step_by(37) {
        let mut flipped = good.clone();
        flipped[pos] ^= 0x10;
        rejected(&flipped, "checksum mismatch");
    }

    // Structurally invalid content with a valid checksum.
    let mut fatal = good.clone();
    fatal[body] = 6;
    reseal(&mut fatal);
    rejected(&fatal, "invalid FMI state code 6");
    let mut nan_time = good.clone();
    nan_time[body + 1..body + 9].copy_from_slice(&f64::NAN.to_le_bytes());
    reseal(&mut nan_time);
    rejected(&nan_time, "time = NaN is not finite");
}

/// Regression of the `fmu_state` fuzz target (input `07 27 ff 06 09 f7 ff 07 07`, a timeout):
/// that input edited two bytes of a valid state (after 50 steps of 1 ms at zero torque) so
/// that `solver.max_step` became 2.9e-276 s, checksum recomputed. The state is valid, but a
/// 0.1 ms step from it forced internal steps so small that `fmi2DoStep` did not return for
/// minutes. The same edit is made here directly (the fuzz input's byte offsets move with the
/// state's layout). The plant now refuses a step below its smallest internal step at once,
/// and gives up after a bounded number of internal steps above it (max_step = 1e-10 s would
/// need a million for 0.1 ms), with fmi2Error both times; the instance still works after a
/// reset.
#[test]
fn a_restored_state_that_forces_endless_internal_steps_fails_the_step() {
    for (max_step, reason) in [
        (2.9e-276_f64, "step size underflow (2.9e-276 s)"),
        (1e-10, "more than 100000 internal steps"),
    ] {
        let source = Inst::new("fuzz reference");
        source.initialize();
        for k in 0..50 {
            assert_eq!(source.do_step(f64::from(k) * 1e-3, 1e-3), OK);
        }
        let (_, state) = source.get_state();
        let (_, mut bytes) = source.serialize(state);
        // The parameter record: value reference u32, tag 1 (Real), value f64.
        let (vr, _) = plant_fmu::fmi::variables::by_name("solver.max_step").unwrap();
        let mut record = vr.to_le_bytes().to_vec();
        record.push(1);
        record.extend(PlantConfig::default().solver.max_step.to_le_bytes());
        let at = bytes
            .windows(record.len())
            .position(|w| w == record)
            .expect("solver.max_step in the serialized state")
            + 5;
        bytes[at..at + 8].copy_from_slice(&max_step.to_le_bytes());
        reseal(&mut bytes);

        let inst = Inst::new("fuzz timeout");
        let (status, mut restored) = inst.deserialize(&bytes);
        assert_eq!(status, OK, "{:?}", inst.take_errors());
        assert_eq!(inst.set_state(restored), OK);
        assert_eq!(inst.free_state(&mut restored), OK);
        let mut time = f64::NAN;
        // SAFETY: a live instance and a pointer to a local.
        let status = unsafe {
            (api().get_real_status)(
                inst.c,
                fmi_sys::fmi2::fmi2StatusKind_fmi2LastSuccessfulTime,
                &mut time,
            )
        };
        assert_eq!(status, OK);
        let started = std::time::Instant::now();
        assert_eq!(inst.do_step(time, 1e-4), ERROR);
        let errors = inst.take_errors();
        let setting = format!("solver.max_step = {max_step:e} s");
        assert!(
            errors
                .iter()
                .any(|e| e.contains(reason) && e.contains(&setting)),
            "{errors:?}"
        );
        assert!(started.elapsed().as_secs() < 30, "{:?}", started.elapsed());
        assert_eq!(inst.reset(), OK);
        inst.initialize();
        assert_eq!(inst.do_step(0.0, 1e-3), OK);
    }
}

#[test]
fn reset_returns_to_the_start_values() {
    let inst = configured_instance("reset");
    assert_eq!(inst.reset(), OK);
    // Parameters may be set again (instantiated state) ...
    assert_eq!(inst.set_real(&["tau1"], &[0.0]), OK);
    assert_eq!(inst.setup_experiment(0.0), OK);
    assert_eq!(inst.enter_initialization_mode(), OK);
    // ... and are back at their start values, the outputs at the start state.
    let defaults = PlantConfig::default();
    assert_eq!(
        inst.get_real(&["m2", "joint2.fc", "q1", "q2", "dq1", "dq2"]),
        (
            OK,
            vec![
                defaults.arm.m2,
                defaults.joints[1].fc,
                defaults.q0[0],
                defaults.q0[1],
                defaults.dq0[0],
                defaults.dq0[1]
            ]
        )
    );
    assert_eq!(inst.get_integer(&["friction_model"]), (OK, vec![3]));
    // Time starts at 0 again.
    assert_eq!(inst.exit_initialization_mode(), OK);
    assert_eq!(inst.do_step(0.0, H), OK);
}

fn library_trajectory(phase: f64, steps: usize) -> Vec<Vec<u64>> {
    let mut plant = Plant::new(PlantConfig::default()).unwrap();
    (0..steps)
        .map(|k| {
            let tau = torque(k, phase);
            plant.step(tau, H).unwrap();
            let o = plant.outputs(tau);
            bits(&[o.q[0], o.q[1], o.dq[0], o.dq[1], o.tau_f[0], o.tau_f[1]])
        })
        .collect()
}

#[test]
fn interleaved_instances_do_not_interfere() {
    let a = Inst::new("interleaved a");
    let b = Inst::new("interleaved b");
    a.initialize();
    b.initialize();
    let mut got_a = Vec::new();
    let mut got_b = Vec::new();
    for k in 0..80 {
        got_a.extend(run(&a, k, k + 1, 0.0));
        got_b.extend(run(&b, k, k + 1, 2.0));
    }
    assert_eq!(got_a, library_trajectory(0.0, 80));
    assert_eq!(got_b, library_trajectory(2.0, 80));
    assert_ne!(got_a, got_b);
}

#[test]
fn instances_in_parallel_threads_match_sequential_runs() {
    let phases: Vec<f64> = (0..8).map(|i| 0.4 * i as f64).collect();
    let parallel: Vec<Vec<Vec<u64>>> = std::thread::scope(|scope| {
        let handles: Vec<_> = phases
            .iter()
            .map(|&phase| {
                scope.spawn(move || {
                    let inst = Inst::new("parallel");
                    inst.initialize();
                    run(&inst, 0, 60, phase)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (phase, got) in phases.iter().zip(&parallel) {
        assert_eq!(got, &library_trajectory(*phase, 60), "phase {phase}");
    }
}
