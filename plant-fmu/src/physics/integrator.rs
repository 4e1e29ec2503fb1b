//! Integration of the plant over one communication interval with the input torque held
//! constant.
//!
//! Static friction models (none, Coulomb + viscous, Stribeck) use an explicit Runge-Kutta pair
//! ([`PairStep`]: [`super::dopri5`] or [`super::dop853`], by `solver.method`) on the state
//! (q1, q2, q̇1, q̇2). The interval is cut into *segments* in which every joint keeps one mode
//! ([`JointMode`]), so the right-hand side is smooth inside each segment and the method keeps
//! its order. One evaluation of the dynamics at a segment's start ([`Point`]) serves both the
//! choice of modes and the first stage. A segment ends where an event function changes sign:
//!
//! - a sliding joint's velocity reaches zero (event function s q̇ᵢ);
//! - a stuck joint's holding torque leaves its breakaway limits (event function: distance of λ
//!   to the nearer limit).
//!
//! The crossing is located on the dense output to [`events::TIME_TOLERANCE`], the state there is
//! taken from the dense output (a joint whose velocity crossed gets exactly q̇ᵢ = 0), and the
//! modes are chosen anew: in stick-slip mode from the coupled dynamics ([`StaticModel::select`]:
//! stick, reverse, or break away), in map mode by the static map's sgn 0 = 0, held for one
//! internal step. Stuck joints have a zero derivative, so their angles stay bit-for-bit constant;
//! with both joints stuck nothing needs integrating at all.
//!
//! LuGre friction is smooth but stiff and uses the Rosenbrock method RODAS4 of [`super::rosenbrock`]
//! on (q, q̇, z) without events.
//!
//! Every step-size decision depends only on the plant state (including its `h_next`), the input
//! torque and the interval length, so equal inputs give bit-identical results.

use super::config::{FrictionModel, PlantConfig, SolverMethod, Stiction};
use super::events;
use super::friction::sgn;
use super::lugre::LuGreModel;
use super::modes::{JointMode, Point, StaticModel};
use super::rk::{initial_step, DenseOutput, PairStep, Tolerance};
use super::state::{PlantState, StepError, StepStats};
use super::{dop853, dopri5, rosenbrock};

/// Most events located in one communication interval before the plant gives up (a Zeno-like
/// cascade of switches would otherwise never finish).
const MAX_EVENTS: u64 = 10_000;

/// Smallest internal step \[s\] before the integrator reports failure.
const MIN_STEP: f64 = 1e-14;

/// Most internal steps (accepted and rejected) in one communication interval before the plant
/// gives up: a tiny `solver.max_step`, or a restored state that forces tiny steps, would
/// otherwise keep one `fmi2DoStep` busy for hours (found by the `fmu_state` fuzz target).
const MAX_STEPS: u64 = 100_000;

/// Advances `state` by `h` seconds under torque `tau`. `h` and `tau` are already checked.
pub(crate) fn advance(
    config: &PlantConfig,
    state: &PlantState,
    tau: [f64; 2],
    h: f64,
) -> Result<(PlantState, StepStats), StepError> {
    match config.friction {
        FrictionModel::LuGre => advance_lugre(config, state, tau, h),
        _ => advance_static(config, state, tau, h),
    }
}

/// Whether the friction model has a discontinuity at zero velocity (and so needs events).
pub(crate) fn has_events(config: &PlantConfig) -> bool {
    matches!(
        config.friction,
        FrictionModel::CoulombViscous | FrictionModel::Stribeck
    )
}

/// The modes at `p` (state `y`) for a static model: chosen from the coupled dynamics in
/// stick-slip mode, the sign of each velocity (sgn 0 = 0) in map mode.
pub(crate) fn modes_at(model: &StaticModel, config: &PlantConfig, p: &Point) -> [JointMode; 2] {
    if !has_events(config) {
        // No discontinuity: one smooth right-hand side everywhere.
        return [JointMode::Slide(0.0); 2];
    }
    match config.stiction {
        Stiction::StickSlip => model.select(p),
        Stiction::Map => {
            let [v1, v2] = p.velocities();
            [JointMode::Slide(sgn(v1)), JointMode::Slide(sgn(v2))]
        }
    }
}

/// Event-function values at `y` in `modes` (None for joints without an event), and the
/// dynamics evaluations spent; `p`, if given, is the point of `y`.
fn event_values(
    model: &StaticModel,
    modes: [JointMode; 2],
    y: &[f64; 4],
    p: Option<&Point>,
) -> ([Option<f64>; 2], u64) {
    let stuck = modes.contains(&JointMode::Stuck);
    let solved = stuck.then(|| match p {
        Some(p) => model.solve_at(p, modes),
        None => model.solve(y, modes),
    });
    let values = [0, 1].map(|i| match modes[i] {
        JointMode::Slide(s) if s != 0.0 => Some(s * y[2 + i]),
        JointMode::Slide(_) => None,
        JointMode::Stuck => solved.map(|s| model.holding_margin(i, s.tau_f[i])),
    });
    (values, u64::from(stuck && p.is_none()))
}

/// Whether event value `g` at the end of a step means the event happened in the step: a
/// velocity reaching zero counts, a holding torque only once it exceeds its limit.
fn triggered(mode: JointMode, g: f64) -> bool {
    match mode {
        JointMode::Stuck => g < 0.0,
        JointMode::Slide(_) => g <= 0.0,
    }
}

/// Step size after an accepted step of size `h` (tried as `h_try`) with error `err`.
fn next_step(h: f64, h_try: f64, err: f64, after_reject: bool, fac_of: fn(f64) -> f64) -> f64 {
    let mut fac = fac_of(err);
    if after_reject {
        fac = fac.min(1.0);
    }
    let h_new = h * fac;
    // A step cut short by the end of the interval says little about the natural step size.
    if h < h_try {
        h_new.max(h_try)
    } else {
        h_new
    }
}

/// Whether a step of `h_try` finishes the `remaining` part of the interval. A step that falls
/// short of the end by rounding only (as the sum of n steps of T/n may) is stretched to it,
/// rather than leaving a sliver of a step.
fn reaches_end(h_try: f64, remaining: f64) -> bool {
    h_try * (1.0 + 1e-9) >= remaining
}

/// An error once the steps of this communication interval exceed [`MAX_STEPS`], or when
/// the step about to be tried, `h_try`, is below [`MIN_STEP`] (a first step estimated from
/// derivatives too large for the tolerance: it would be accepted without progress).
fn check_work(stats: &StepStats, t: f64, h_try: f64) -> Result<(), StepError> {
    if h_try.is_nan() || h_try < MIN_STEP {
        return Err(underflow(h_try, t));
    }
    if stats.steps + stats.rejected < MAX_STEPS {
        return Ok(());
    }
    Err(StepError::Solver(format!(
        "more than {MAX_STEPS} internal steps, {t:e} s into the communication interval"
    )))
}

fn underflow(h: f64, t: f64) -> StepError {
    StepError::Solver(format!(
        "step size underflow ({h:e} s) {t} s into the communication interval"
    ))
}

/// Reduced step size after a rejected step, or an error once it underflows.
fn reject(h: f64, fac: f64, t: f64) -> Result<f64, StepError> {
    let h_new = h * fac;
    if h_new < MIN_STEP {
        return Err(underflow(h_new, t));
    }
    Ok(h_new)
}

fn tolerance(config: &PlantConfig) -> Tolerance {
    Tolerance {
        rtol: config.solver.rtol,
        atol: config.solver.atol,
    }
}

fn advance_static(
    config: &PlantConfig,
    state: &PlantState,
    tau: [f64; 2],
    h_comm: f64,
) -> Result<(PlantState, StepStats), StepError> {
    match config.solver.method {
        SolverMethod::Dopri5 => advance_with::<dopri5::Step<4>>(config, state, tau, h_comm),
        SolverMethod::Dop853 => advance_with::<dop853::Step<4>>(config, state, tau, h_comm),
    }
}

/// f(y1) of the accepted step `st` in its segment's modes: the step's own last stage (first
/// same as last) or one evaluation.
fn end_derivative<P: PairStep<4>>(
    st: &P,
    rhs: &mut impl FnMut(&[f64; 4]) -> [f64; 4],
    stats: &mut StepStats,
) -> [f64; 4] {
    st.f1().unwrap_or_else(|| {
        stats.rhs_evals += 1;
        rhs(st.y1())
    })
}

/// The static-model driver on the Runge-Kutta pair `P`.
fn advance_with<P: PairStep<4>>(
    config: &PlantConfig,
    state: &PlantState,
    tau: [f64; 2],
    h_comm: f64,
) -> Result<(PlantState, StepStats), StepError> {
    let model = StaticModel::new(config, tau);
    let tol = tolerance(config);
    let h_max = config.solver.max_step;
    let mut stats = StepStats::default();
    let mut y = [state.q[0], state.q[1], state.dq[0], state.dq[1]];
    let mut h_prop = state.h_next;
    let mut t = 0.0;
    // The point of the state a segment starts from: its modes and first stage share it.
    let mut point = model.point(&y);
    stats.rhs_evals += 1;
    let mut modes = modes_at(&model, config, &point);
    'segments: while t < h_comm {
        if modes == [JointMode::Stuck; 2] {
            // Nothing moves and the holding torques stay constant until the input changes.
            break;
        }
        let segment_modes = modes;
        let model_ref = &model;
        let mut rhs = move |y: &[f64; 4]| model_ref.rhs(y, segment_modes);
        let mut k1 = model.rhs_at(&point, modes);
        if !(h_prop > 0.0 && h_prop.is_finite()) {
            h_prop = initial_step(&mut rhs, &y, &k1, h_max.min(h_comm - t), P::ORDER, tol);
            stats.rhs_evals += 1;
        }
        let (mut g0, n) = event_values(&model, modes, &y, Some(&point));
        stats.rhs_evals += n;
        let mut after_reject = false;
        loop {
            let remaining = h_comm - t;
            let h_try = h_prop.min(h_max);
            check_work(&stats, t, h_try)?;
            let last = reaches_end(h_try, remaining);
            let h = if last { remaining } else { h_try };
            let mut st = P::step(&mut rhs, &y, &k1, h, tol);
            stats.rhs_evals += P::STEP_EVALS;
            let (err, y1) = (st.err(), *st.y1());
            let finite = y1.iter().all(|x| x.is_finite());
            if !(err <= 1.0 && finite) {
                stats.rejected += 1;
                let fac = if err.is_finite() && finite {
                    P::factor(err).min(1.0)
                } else {
                    0.2
                };
                h_prop = reject(h, fac, t)?;
                after_reject = true;
                continue;
            }
            let (g1, n) = event_values(&model, modes, &y1, None);
            stats.rhs_evals += n;
            let fired: Vec<usize> = (0..2)
                .filter(|&i| g1[i].is_some_and(|g| triggered(modes[i], g)))
                .collect();
            if fired
                .iter()
                .any(|&i| matches!(modes[i], JointMode::Slide(_)) && g0[i] == Some(0.0))
            {
                // A joint that has just broken away from rest moves in its direction at first;
                // a step that sees it go back is too long to resolve that.
                stats.rejected += 1;
                h_prop = reject(h, 0.25, t)?;
                after_reject = true;
                continue;
            }
            stats.steps += 1;
            h_prop = next_step(h, h_try, err, after_reject, P::factor);
            after_reject = false;
            if !fired.is_empty() {
                let f1 = end_derivative(&st, &mut rhs, &mut stats);
                let dense = st.dense(&mut rhs, &f1);
                stats.rhs_evals += P::DENSE_EVALS;
                // The earliest of the events in this step ends the segment.
                let mut first = (f64::INFINITY, 0);
                for &i in &fired {
                    let g = |theta: f64| {
                        let yi = dense.eval(theta);
                        let (v, n) = event_values(&model, modes, &yi, None);
                        stats.rhs_evals += n;
                        v[i].unwrap_or(0.0)
                    };
                    let theta = events::locate(g, g0[i].unwrap_or(0.0), g1[i].unwrap_or(0.0), h);
                    if theta < first.0 {
                        first = (theta, i);
                    }
                }
                let (theta, joint) = first;
                y = dense.eval(theta);
                if matches!(modes[joint], JointMode::Slide(_)) {
                    y[2 + joint] = 0.0;
                }
                t = if last && theta >= 1.0 {
                    h_comm
                } else {
                    t + theta * h
                };
                stats.events += 1;
                if stats.events > MAX_EVENTS {
                    return Err(StepError::Solver(format!(
                        "more than {MAX_EVENTS} stick/slip events in one communication interval"
                    )));
                }
                point = model.point(&y);
                stats.rhs_evals += 1;
                match config.stiction {
                    Stiction::StickSlip => modes = model.select(&point),
                    // The map's sgn 0 = 0 for the joint that stopped; the other joint keeps its
                    // sign until the end of the next internal step.
                    Stiction::Map => modes[joint] = JointMode::Slide(0.0),
                }
                continue 'segments;
            }
            y = y1;
            g0 = g1;
            if last {
                break 'segments;
            }
            t += h;
            if config.stiction == Stiction::Map && has_events(config) {
                // The map's sign is held for one internal step only.
                let m = [JointMode::Slide(sgn(y[2])), JointMode::Slide(sgn(y[3]))];
                if m != modes {
                    point = model.point(&y);
                    stats.rhs_evals += 1;
                    modes = m;
                    continue 'segments;
                }
            }
            k1 = end_derivative(&st, &mut rhs, &mut stats);
        }
    }
    let stuck = modes.map(|m| m == JointMode::Stuck);
    let next = PlantState {
        q: [y[0], y[1]],
        dq: [y[2], y[3]],
        z: [0.0; 2],
        stuck,
        h_next: h_prop,
    };
    Ok((next, stats))
}

fn advance_lugre(
    config: &PlantConfig,
    state: &PlantState,
    tau: [f64; 2],
    h_comm: f64,
) -> Result<(PlantState, StepStats), StepError> {
    let model = LuGreModel::new(config, tau);
    let tol = tolerance(config);
    let h_max = config.solver.max_step;
    let mut stats = StepStats::default();
    let mut f = |y: &[f64; 6]| model.rhs(y);
    let mut y = [
        state.q[0],
        state.q[1],
        state.dq[0],
        state.dq[1],
        state.z[0],
        state.z[1],
    ];
    let mut f0 = f(&y);
    let (mut jac, n) = model.jacobian(&y, &f0);
    stats.rhs_evals += 1 + n;
    let mut h_prop = state.h_next;
    if !(h_prop > 0.0 && h_prop.is_finite()) {
        h_prop = initial_step(&mut f, &y, &f0, h_max.min(h_comm), 4, tol);
        stats.rhs_evals += 1;
    }
    let mut t = 0.0;
    let mut after_reject = false;
    loop {
        let remaining = h_comm - t;
        let h_try = h_prop.min(h_max);
        check_work(&stats, t, h_try)?;
        let last = reaches_end(h_try, remaining);
        let h = if last { remaining } else { h_try };
        // A singular iteration matrix (only possible for absurd parameters) counts as a
        // failed step.
        let step = jac
            .iteration_solver(1.0 / (rosenbrock::GAMMA * h))
            .map(|solver| rosenbrock::step(&mut f, &y, &f0, |b| solver.solve(b), h, tol));
        stats.rhs_evals += rosenbrock::STEP_EVALS;
        let accepted = step
            .as_ref()
            .filter(|s| s.err <= 1.0 && s.y1.iter().all(|x| x.is_finite()));
        let Some(st) = accepted else {
            stats.rejected += 1;
            let fac = match &step {
                Some(s) if s.err.is_finite() => rosenbrock::step_factor(s.err).min(1.0),
                _ => 0.2,
            };
            h_prop = reject(h, fac, t)?;
            after_reject = true;
            continue;
        };
        stats.steps += 1;
        h_prop = next_step(h, h_try, st.err, after_reject, rosenbrock::step_factor);
        after_reject = false;
        y = st.y1;
        f0 = st.f1;
        if last {
            break;
        }
        t += h;
        let (j, n) = model.jacobian(&y, &f0);
        jac = j;
        stats.rhs_evals += n;
    }
    let next = PlantState {
        q: [y[0], y[1]],
        dq: [y[2], y[3]],
        z: [y[4], y[5]],
        stuck: [false; 2],
        h_next: h_prop,
    };
    Ok((next, stats))
}
