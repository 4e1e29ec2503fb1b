//! Several FMUs loaded at once (issue 7): three copies of TwoLinkArm.fmu under different
//! paths and two copies of the C stub FMU are open together, each in its own unpacked
//! directory with its own copy of the shared library. Their handles are dropped in every
//! order while their instances live on and keep stepping (an instance outlives its `Fmu`
//! handle), then the instances are dropped in another order. Each library stays loaded, and
//! its directory exists, exactly until the last instance of that copy is gone; the instances
//! of the other copies keep giving the results of an FMU that was alone in the process.
//!
//! Needs TwoLinkArm.fmu (`ILCOSIM_FMU` or `target/fmu/TwoLinkArm.fmu`); skipped with a printed
//! reason without it.

use fmi_import::{Fmu, Instance};
use std::path::{Path, PathBuf};
use test_support::stub::stub_fmu;
use test_support::two_link_arm;

const H: f64 = 1e-3;
/// Steps run before the handles are dropped, and again after each drop.
const STEPS: usize = 40;

/// One loaded FMU copy and the instance made from it.
struct Loaded {
    kind: Kind,
    fmu: Option<Fmu>,
    instance: Option<Instance>,
    dir: PathBuf,
    /// Communication steps done so far.
    steps: usize,
    /// Outputs after each step.
    trace: Vec<f64>,
}

#[derive(Clone, Copy, PartialEq, Debug)]
enum Kind {
    Arm,
    Stub,
}

impl Loaded {
    fn open(kind: Kind, path: &Path) -> Self {
        let fmu = Fmu::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut instance = fmu.instantiate("copy", false).unwrap();
        match kind {
            Kind::Arm => instance
                .set_parameter_str("friction_model=stribeck")
                .unwrap(),
            Kind::Stub => instance.set_parameter_str("k=2").unwrap(),
        }
        instance.initialize(0.0, None).unwrap();
        Self {
            kind,
            dir: fmu.unpacked_dir().to_owned(),
            fmu: Some(fmu),
            instance: Some(instance),
            steps: 0,
            trace: Vec::new(),
        }
    }

    /// Steps the instance `n` times with the same input sequence every copy gets.
    fn step(&mut self, n: usize) {
        let instance = self.instance.as_mut().expect("instance alive");
        for _ in 0..n {
            let t = self.steps as f64 * H;
            match self.kind {
                Kind::Arm => {
                    instance.set_real("tau1", 4.0 * (7.0 * t).sin()).unwrap();
                    instance.set_real("tau2", -2.0).unwrap();
                    instance.do_step(t, H, true).unwrap();
                    for name in ["q1", "q2", "dq1", "dq2"] {
                        self.trace.push(instance.get_real(name).unwrap());
                    }
                }
                Kind::Stub => {
                    instance.set_real("u", 0.25).unwrap();
                    instance.do_step(t, H, true).unwrap();
                    self.trace.push(instance.get_real("x").unwrap());
                }
            }
            self.steps += 1;
        }
    }
}

/// The arm's trajectory for `steps` steps from an FMU alone in the process.
fn arm_reference(path: &Path, steps: usize) -> Vec<f64> {
    let mut alone = Loaded::open(Kind::Arm, path);
    alone.step(steps);
    alone.trace
}

/// Copies `source` to `dir/name` (creating `dir`).
fn copy_to(source: &Path, dir: &Path, name: &str) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let target = dir.join(name);
    std::fs::copy(source, &target).unwrap();
    target
}

/// All permutations of 0..n (Heap's algorithm).
fn permutations(n: usize) -> Vec<Vec<usize>> {
    fn heap(k: usize, items: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
        if k <= 1 {
            out.push(items.clone());
            return;
        }
        for i in 0..k {
            heap(k - 1, items, out);
            let j = if k.is_multiple_of(2) { i } else { 0 };
            items.swap(j, k - 1);
        }
    }
    let mut out = Vec::new();
    heap(n, &mut (0..n).collect(), &mut out);
    out
}

#[test]
fn fmus_load_together_and_unload_in_any_order_with_instances_outliving_handles() {
    let Some(arm) = two_link_arm("fmus_load_together_and_unload_in_any_order") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    let sources = [
        (Kind::Arm, copy_to(&arm, &root.join("a"), "TwoLinkArm.fmu")),
        (Kind::Arm, copy_to(&arm, &root.join("b b"), "Arm copy.fmu")),
        (Kind::Arm, copy_to(&arm, &root.join("c"), "x.fmu")),
        (Kind::Stub, stub_fmu(&created(root.join("s1")))),
        (Kind::Stub, stub_fmu(&created(root.join("s2")))),
    ];
    let n = sources.len();
    let total_steps = STEPS * (n + 1);
    // Each copy takes up to n - 1 more steps while the others are dropped.
    let reference = arm_reference(&arm, total_steps + n);

    // Handles dropped in six of the 120 orders of the five copies (the arm copies in all 6
    // orders, the stubs interleaved at varying places), the instances in the reverse of a
    // rotation of that order.
    for (round, order) in permutations(3).into_iter().enumerate() {
        let mut drop_order: Vec<usize> = order.clone();
        drop_order.insert(round % 4, 3);
        drop_order.insert((round * 3 + 1) % 5, 4);
        let mut instance_order = drop_order.clone();
        instance_order.rotate_left(round % n);
        instance_order.reverse();

        let mut loaded: Vec<Loaded> = sources
            .iter()
            .map(|(kind, path)| Loaded::open(*kind, path))
            .collect();
        let dirs: std::collections::HashSet<_> = loaded.iter().map(|l| l.dir.clone()).collect();
        assert_eq!(dirs.len(), n, "every copy has its own unpacked directory");
        loaded.iter_mut().for_each(|l| l.step(STEPS));

        for &victim in &drop_order {
            drop(loaded[victim].fmu.take());
            assert!(
                loaded[victim].dir.is_dir(),
                "{}: the directory went with the handle while an instance lives",
                loaded[victim].dir.display()
            );
            loaded.iter_mut().for_each(|l| l.step(STEPS));
        }
        assert!(loaded.iter().all(|l| l.steps == total_steps));

        for (position, &victim) in instance_order.iter().enumerate() {
            let l = &mut loaded[victim];
            check_trace(l, &reference, &format!("round {round}, copy {victim}"));
            drop(l.instance.take());
            assert!(
                !l.dir.exists(),
                "round {round}: {} still exists after its last instance was dropped",
                l.dir.display()
            );
            // The copies still loaded are unaffected by the unloading of a sibling.
            for &other in &instance_order[position + 1..] {
                loaded[other].step(1);
            }
        }
    }
}

/// The arm copies match the arm alone bit for bit; the stub integrates x' = k·u exactly
/// (x = 2 · 0.25 · t after each step, summed in steps of 1 ms).
fn check_trace(l: &Loaded, reference: &[f64], what: &str) {
    match l.kind {
        Kind::Arm => {
            assert_eq!(l.trace.len(), l.steps * 4);
            let same = l
                .trace
                .iter()
                .zip(reference)
                .all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(same, "{what}: the arm copy differs from the arm alone");
        }
        Kind::Stub => {
            assert_eq!(l.trace.len(), l.steps);
            for (k, x) in l.trace.iter().enumerate() {
                let expected = 0.5 * (k + 1) as f64 * H;
                assert!((x - expected).abs() < 1e-12, "{what}: x = {x} at step {k}");
            }
        }
    }
}

/// `dir`, created.
fn created(dir: PathBuf) -> PathBuf {
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
