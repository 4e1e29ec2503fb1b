//! `cosim::sweep` on the plant FMU: the results of a Monte Carlo sweep are bitwise the same
//! on 1 and 2 workers, each set equals the same ILC experiment set up by hand (so the
//! parameters, plant and controller alike, really reach the experiment), and a set the plant
//! rejects becomes a failed row while the others run. A law registered in [`Laws`] runs
//! with its `--law-param`s, and unknown laws or parameters are refused by name. Needs
//! TwoLinkArm.fmu (`ILCOSIM_FMU` or
//! `target/fmu/TwoLinkArm.fmu`); each test is skipped with a printed reason without it.

use controller::{IlcSettings, LearningLaw, PaperTrajectory, Trajectory, TrialMemory, TrialRecord};
use cosim::master::{arm_experiment, ArmIlcConfig, Friction, LawError, Laws, Restart};
use cosim::sweep::{run_sweep, SweepPlan, SweepRun};
use fmi_import::Fmu;
use param_sweep::{Design, ParamSpec, SetOutcome, Shard, SweepRow};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// TwoLinkArm.fmu, or `None` with the reason printed.
fn fmu(test: &str) -> Option<Fmu> {
    let path = test_support::artifacts::two_link_arm(test)?;
    Some(Fmu::open(&path).unwrap())
}

fn run(trials: u64) -> SweepRun {
    SweepRun {
        friction: "stribeck".parse::<Friction>().unwrap(),
        law: "pd".into(),
        law_params: Default::default(),
        trials,
        step: 1e-3,
        converged_ratio: 0.002,
    }
}

fn specs(texts: &[&str]) -> Vec<ParamSpec> {
    texts.iter().map(|t| t.parse().unwrap()).collect()
}

/// Plant friction and controller gains, all varied at once.
const PARAMS: [&str; 4] = [
    "joint1.alpha0=±30%",
    "joint2.beta1=1.05..1.95",
    "ilc.learning_gain=4..8",
    "ilc.kp1=120..200",
];

fn bits(outcomes: &[SetOutcome]) -> Vec<(u64, Vec<u64>, Vec<u64>)> {
    outcomes
        .iter()
        .map(|o| {
            assert!(o.failure.is_none(), "set {}: {:?}", o.index, o.failure);
            (
                o.index,
                o.values.iter().map(|v| v.to_bits()).collect(),
                o.error_l1.iter().map(|v| v.to_bits()).collect(),
            )
        })
        .collect()
}

#[test]
fn results_are_bitwise_the_same_on_one_and_two_workers() {
    let Some(fmu) = fmu("results_are_bitwise_the_same_on_one_and_two_workers") else {
        return;
    };
    let design = Design::MonteCarlo {
        samples: 4,
        seed: 11,
    };
    let plan = SweepPlan::new(
        fmu.described(),
        &run(3),
        &specs(&PARAMS),
        design,
        &Laws::builtin(),
    )
    .unwrap();
    let one = run_sweep(&fmu, &plan, &Laws::builtin(), Shard::ALL, 1, &|_| ()).unwrap();
    let two = run_sweep(&fmu, &plan, &Laws::builtin(), Shard::ALL, 2, &|_| ()).unwrap();
    assert_eq!(one.len(), 4);
    assert_eq!(bits(&one), bits(&two));
    // The sets differ (otherwise the comparison would prove little): the learned
    // feedforward, and with it trial 2, depends on the learning gain.
    let mut second: Vec<u64> = one.iter().map(|o| o.error_l1[1].to_bits()).collect();
    second.sort_unstable();
    second.dedup();
    assert_eq!(second.len(), 4, "{one:?}");
}

#[test]
fn every_set_equals_the_experiment_set_up_by_hand() {
    let Some(fmu) = fmu("every_set_equals_the_experiment_set_up_by_hand") else {
        return;
    };
    let trials = 3;
    let design = Design::MonteCarlo {
        samples: 3,
        seed: 5,
    };
    let plan = SweepPlan::new(
        fmu.described(),
        &run(trials),
        &specs(&PARAMS),
        design,
        &Laws::builtin(),
    )
    .unwrap();
    // Relative ranges are taken around the FMU's start value (the paper's α0 = 2.5).
    let alpha0 = 2.5;
    for outcome in run_sweep(&fmu, &plan, &Laws::builtin(), Shard::ALL, 2, &|_| ()).unwrap() {
        let v = &outcome.values;
        assert!((0.7 * alpha0..1.3 * alpha0).contains(&v[0]), "{v:?}");
        assert!(
            (1.05..1.95).contains(&v[1]) && (4.0..8.0).contains(&v[2]),
            "{v:?}"
        );
        let mut settings = IlcSettings::paper();
        settings.learning_gain = vec![v[2], v[2]];
        settings.kp[0] = v[3];
        let config = ArmIlcConfig {
            friction: "stribeck".parse::<Friction>().unwrap(),
            parameters: vec![
                format!("joint1.alpha0={}", v[0]),
                format!("joint2.beta1={}", v[1]),
            ],
            settings,
            step: 1e-3,
            restart: Restart::ResetAndInitialize,
        };
        let mut experiment = arm_experiment(
            &fmu,
            "by-hand",
            Arc::new(PaperTrajectory::new()),
            &config,
            None,
        )
        .unwrap();
        let mut expected = Vec::new();
        experiment
            .run(trials, &AtomicBool::new(false), |o| {
                expected.push(o.metrics.error_l1);
                Ok::<(), std::convert::Infallible>(())
            })
            .unwrap();
        assert_eq!(outcome.error_l1, expected, "set {}", outcome.index);
    }
}

#[test]
fn a_set_the_plant_rejects_is_a_failed_row_and_the_others_run() {
    let Some(fmu) = fmu("a_set_the_plant_rejects_is_a_failed_row_and_the_others_run") else {
        return;
    };
    let plan = SweepPlan::new(
        fmu.described(),
        &run(2),
        &specs(&["m1=-1,6"]),
        Design::Grid,
        &Laws::builtin(),
    )
    .unwrap();
    let outcomes = run_sweep(&fmu, &plan, &Laws::builtin(), Shard::ALL, 2, &|_| ()).unwrap();
    let rows: Vec<SweepRow> = outcomes.iter().map(|o| SweepRow::new(o, 0.002)).collect();
    let failure = &rows[0].failure;
    assert!(
        failure.contains("m1") && failure.contains("-1"),
        "{failure}"
    );
    assert_eq!((rows[0].error_l1_first, rows[0].reduction), (None, None));
    assert!(rows[1].failure.is_empty(), "{}", rows[1].failure);
    // The paper's arm: error_l1 of the first trial ≈ 0.26 (issue 4, from an independent RK4
    // computation of the same experiment), reduced by the second trial.
    let first = rows[1].error_l1_first.unwrap();
    assert!((0.24..0.28).contains(&first), "{first}");
    assert!(rows[1].reduction.unwrap() < 1.0);
}

/// The paper's PD law with its learning gain scaled by the parameter `scale`, under its own
/// name: what a user registers.
struct Scaled(Box<dyn LearningLaw>);

impl LearningLaw for Scaled {
    fn name(&self) -> &str {
        "scaled"
    }
    fn update(
        &self,
        memory: &mut TrialMemory,
        record: &TrialRecord,
        trajectory: &dyn Trajectory,
    ) -> controller::Result<()> {
        self.0.update(memory, record, trajectory)
    }
}

fn scaled_laws() -> Laws {
    Laws::builtin().register("scaled", |spec| {
        spec.accept_only(&["scale"])?;
        let scale = spec.param("scale")?;
        let mut settings = spec.settings.clone();
        settings.learning_gain.iter_mut().for_each(|l| *l *= scale);
        let law = settings.arimoto_law(spec.step).map_err(LawError::from)?;
        Ok(Box::new(Scaled(Box::new(law))))
    })
}

#[test]
fn a_registered_law_runs_with_its_parameters() {
    let Some(fmu) = fmu("a_registered_law_runs_with_its_parameters") else {
        return;
    };
    let laws = scaled_laws();
    let scaled = SweepRun {
        law: "scaled".into(),
        law_params: [("scale".to_owned(), 0.5)].into(),
        ..run(3)
    };
    let friction = specs(&["joint1.alpha0=2,3"]);
    let plan = SweepPlan::new(fmu.described(), &scaled, &friction, Design::Grid, &laws).unwrap();
    assert_eq!(plan.spec().law, "scaled");
    assert_eq!(plan.spec().law_params.get("scale"), Some(&0.5));
    let with_law = run_sweep(&fmu, &plan, &laws, Shard::ALL, 2, &|_| ()).unwrap();
    // The same sets with the built-in pd law and the learning gain halved by hand.
    let halved = specs(&["joint1.alpha0=2,3", "ilc.learning_gain=3"]);
    let plan = SweepPlan::new(fmu.described(), &run(3), &halved, Design::Grid, &laws).unwrap();
    let by_hand = run_sweep(&fmu, &plan, &laws, Shard::ALL, 1, &|_| ()).unwrap();
    let errors = |o: &[SetOutcome]| bits(o).into_iter().map(|(_, _, e)| e).collect::<Vec<_>>();
    assert_eq!(errors(&with_law), errors(&by_hand));
    // ... and they differ from the paper's gain, so the parameter did reach the law.
    let plan = SweepPlan::new(fmu.described(), &run(3), &friction, Design::Grid, &laws).unwrap();
    let paper = run_sweep(&fmu, &plan, &laws, Shard::ALL, 2, &|_| ()).unwrap();
    assert_ne!(errors(&with_law)[0][1], errors(&paper)[0][1]);

    // The law's parameter swept as `law.scale`, the second value around --law-param's 0.5:
    // scale 0.5 is the halved gain again and scale 1 (= 0.5 + 100 %) the paper's.
    let swept = SweepRun {
        law: "scaled".into(),
        law_params: [("scale".to_owned(), 0.5)].into(),
        ..run(3)
    };
    let params = specs(&["joint1.alpha0=2", "law.scale=±100%:3"]);
    let plan = SweepPlan::new(fmu.described(), &swept, &params, Design::Grid, &laws).unwrap();
    let mut outcomes = run_sweep(&fmu, &plan, &laws, Shard::ALL, 2, &|_| ()).unwrap();
    let scales: Vec<f64> = outcomes.iter().map(|o| o.values[1]).collect();
    assert_eq!(scales, [0.0, 0.5, 1.0]);
    // Scale 0 makes the learning gain 0, which the controller refuses: that set fails,
    // the others run.
    let zero = outcomes.remove(0);
    let failure = zero.failure.unwrap_or_default();
    assert!(failure.contains("learning_gain"), "{failure}");
    assert_eq!(errors(&outcomes)[0], errors(&by_hand)[0]);
    assert_eq!(errors(&outcomes)[1], errors(&paper)[0]);
}

#[test]
fn unknown_laws_and_law_parameters_are_refused_by_name() {
    let Some(fmu) = fmu("unknown_laws_and_law_parameters_are_refused_by_name") else {
        return;
    };
    let laws = scaled_laws();
    let refusal = |law: &str, params: &[(&str, f64)]| {
        let run = SweepRun {
            law: law.into(),
            law_params: params.iter().map(|&(n, v)| (n.to_owned(), v)).collect(),
            ..run(1)
        };
        match SweepPlan::new(
            fmu.described(),
            &run,
            &specs(&["m1=6"]),
            Design::Grid,
            &laws,
        ) {
            Ok(_) => panic!("{law} {params:?} was accepted"),
            Err(e) => e.to_string(),
        }
    };
    let e = refusal("pid", &[]);
    assert!(
        e.contains("--law pid")
            && e.contains("known: pd, p, d, current-iteration, norm-optimal, scaled"),
        "{e}"
    );
    let e = refusal("scaled", &[("gamma", 1.0)]);
    assert!(e.contains("no parameter `gamma` (it takes: scale)"), "{e}");
    let e = refusal("scaled", &[]);
    assert!(e.contains("needs --law-param scale=VALUE"), "{e}");
    let e = refusal("pd", &[("scale", 1.0)]);
    assert!(e.contains("`pd` has no parameter `scale`"), "{e}");
    // A swept law parameter is checked by the law's factory as well.
    let run = SweepRun {
        law: "scaled".into(),
        ..run(1)
    };
    let swept = specs(&["law.scale=1", "law.gamma=1,2"]);
    let e = match SweepPlan::new(fmu.described(), &run, &swept, Design::Grid, &laws) {
        Ok(_) => panic!("law.gamma was accepted"),
        Err(e) => e.to_string(),
    };
    assert!(e.contains("no parameter `gamma` (it takes: scale)"), "{e}");
    let e = match SweepPlan::new(
        fmu.described(),
        &run,
        &specs(&["law.scale=±10%:3"]),
        Design::Grid,
        &laws,
    ) {
        Ok(_) => panic!("a relative range without a default was accepted"),
        Err(e) => e.to_string(),
    };
    assert!(e.contains("give --law-param scale=VALUE"), "{e}");
}
