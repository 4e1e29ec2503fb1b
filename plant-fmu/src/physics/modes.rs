//! Stick/slip modes of the joints under a static friction model, the constrained dynamics in
//! each mode, and the choice of mode for joints at rest.
//!
//! A joint is either *stuck* (its velocity is exactly 0 and stays 0; its friction torque is the
//! constraint torque λ that keeps its acceleration at 0, computed from the coupled equations of
//! motion) or *sliding* on the friction branch of one direction s (see [`super::friction`]).
//!
//! For joints at rest the mode follows from the coupled dynamics M q̈ + τ_f = r with
//! r = τ - C q̇ - G: a stuck joint needs -Fb⁻ ≤ λ ≤ Fb⁺ (its breakaway torques), a joint that
//! breaks away in direction s has τ_f = s Fb and must accelerate that way, s q̈ > 0. These are
//! the optimality conditions of the strictly convex problem
//! min ½ q̈ᵀ M q̈ - rᵀ q̈ + Σ (Fb⁺ max(q̈ᵢ, 0) + Fb⁻ max(-q̈ᵢ, 0)), so exactly one combination of
//! modes is consistent; it is found by trying the (at most 9) combinations.

use nalgebra::{Matrix2, Vector2};

use super::config::{ArmParams, FrictionModel, JointFriction, PlantConfig};
use super::friction::{sgn, Sign};

/// What one joint is doing during an integration segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum JointMode {
    /// At rest and held by friction (stick-slip mode only).
    Stuck,
    /// Moving on the friction branch of direction s = ±1; s = 0 is the static map's
    /// sgn 0 = 0 held over an internal step (map mode only).
    Slide(Sign),
}

/// Accelerations and friction torques of one state in given modes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Solved {
    /// Joint accelerations \[rad/s²\] (exactly 0 for stuck joints).
    pub ddq: [f64; 2],
    /// Friction torques \[N·m\] (the holding torque λ for stuck joints).
    pub tau_f: [f64; 2],
}

/// The mode-independent part of the equations of motion at one state (see
/// [`StaticModel::point`]).
pub(crate) struct Point {
    /// The inertia matrix M(q).
    m: Matrix2<f64>,
    /// τ − C(q, q̇) q̇ − G(q).
    r: Vector2<f64>,
    /// The joint velocities.
    dq: [f64; 2],
}

impl Point {
    /// The joint velocities q̇ of the state.
    pub(crate) fn velocities(&self) -> [f64; 2] {
        self.dq
    }
}

/// The arm under a static friction model with constant input torque.
pub(crate) struct StaticModel<'a> {
    arm: &'a ArmParams,
    joints: &'a [JointFriction; 2],
    model: FrictionModel,
    tau: Vector2<f64>,
}

impl<'a> StaticModel<'a> {
    /// The model of `config` driven by `tau`.
    pub(crate) fn new(config: &'a PlantConfig, tau: [f64; 2]) -> Self {
        Self {
            arm: &config.arm,
            joints: &config.joints,
            model: config.friction,
            tau: Vector2::from(tau),
        }
    }

    /// The mode-independent terms of the equations of motion at state `y = (q1, q2, q̇1, q̇2)`:
    /// one evaluation of the arm's dynamics, which every choice of modes at `y` shares.
    pub(crate) fn point(&self, y: &[f64; 4]) -> Point {
        let dq = [y[2], y[3]];
        let (m, bias) = self.arm.terms([y[0], y[1]], dq);
        Point {
            m,
            r: self.tau - bias,
            dq,
        }
    }

    /// Solves the equations of motion at `p` with the joints in `modes`: stuck joints get
    /// zero acceleration and their constraint torque.
    pub(crate) fn solve_at(&self, p: &Point, modes: [JointMode; 2]) -> Solved {
        let (m, r) = (&p.m, p.r);
        let fric = |i: usize, s: Sign| self.joints[i].branch(self.model, p.dq[i], s);
        match modes {
            [JointMode::Slide(s1), JointMode::Slide(s2)] => {
                let b = r - Vector2::new(fric(0, s1), fric(1, s2));
                let ddq = solve2(m, &b);
                Solved {
                    ddq,
                    tau_f: [r[0] - b[0], r[1] - b[1]],
                }
            }
            [JointMode::Stuck, JointMode::Slide(s)] => {
                let f = fric(1, s);
                let a = (r[1] - f) / m[(1, 1)];
                Solved {
                    ddq: [0.0, a],
                    tau_f: [r[0] - m[(0, 1)] * a, f],
                }
            }
            [JointMode::Slide(s), JointMode::Stuck] => {
                let f = fric(0, s);
                let a = (r[0] - f) / m[(0, 0)];
                Solved {
                    ddq: [a, 0.0],
                    tau_f: [f, r[1] - m[(1, 0)] * a],
                }
            }
            [JointMode::Stuck, JointMode::Stuck] => Solved {
                ddq: [0.0, 0.0],
                tau_f: [r[0], r[1]],
            },
        }
    }

    /// [`StaticModel::solve_at`] at state `y`.
    pub(crate) fn solve(&self, y: &[f64; 4], modes: [JointMode; 2]) -> Solved {
        self.solve_at(&self.point(y), modes)
    }

    /// The state derivative (q̇, q̈) at `p` in `modes`.
    pub(crate) fn rhs_at(&self, p: &Point, modes: [JointMode; 2]) -> [f64; 4] {
        let s = self.solve_at(p, modes);
        [p.dq[0], p.dq[1], s.ddq[0], s.ddq[1]]
    }

    /// The state derivative (q̇, q̈) in `modes`.
    pub(crate) fn rhs(&self, y: &[f64; 4], modes: [JointMode; 2]) -> [f64; 4] {
        self.rhs_at(&self.point(y), modes)
    }

    /// How far the holding torque λ of stuck joint `i` is inside its breakaway limits
    /// (negative once it exceeds them).
    pub(crate) fn holding_margin(&self, i: usize, lambda: f64) -> f64 {
        let joint = &self.joints[i];
        let up = joint.breakaway(self.model, 1.0) - lambda;
        let down = lambda + joint.breakaway(self.model, -1.0);
        up.min(down)
    }

    /// The consistent modes at `p` in stick-slip mode: joints with nonzero velocity slide in
    /// their direction of motion, joints at rest stick or break away as the coupled dynamics
    /// decide. Costs no evaluation of the dynamics beyond `p`.
    pub(crate) fn select(&self, p: &Point) -> [JointMode; 2] {
        let options = |v: f64| -> &'static [JointMode] {
            const AT_REST: [JointMode; 3] = [
                JointMode::Stuck,
                JointMode::Slide(1.0),
                JointMode::Slide(-1.0),
            ];
            const UP: [JointMode; 1] = [JointMode::Slide(1.0)];
            const DOWN: [JointMode; 1] = [JointMode::Slide(-1.0)];
            if v > 0.0 {
                &UP
            } else if v < 0.0 {
                &DOWN
            } else {
                &AT_REST
            }
        };
        for &m1 in options(p.dq[0]) {
            for &m2 in options(p.dq[1]) {
                let modes = [m1, m2];
                if self.consistent(p, modes) {
                    return modes;
                }
            }
        }
        // Unreachable in exact arithmetic (the problem has a unique solution); with rounding at
        // a breakaway limit, holding is the choice that keeps the state unchanged.
        let hold = |v: f64| {
            if v == 0.0 {
                JointMode::Stuck
            } else {
                JointMode::Slide(sgn(v))
            }
        };
        [hold(p.dq[0]), hold(p.dq[1])]
    }

    /// Whether `modes` satisfy the stick and breakaway conditions at `p`.
    fn consistent(&self, p: &Point, modes: [JointMode; 2]) -> bool {
        let solved = self.solve_at(p, modes);
        (0..2).all(|i| match modes[i] {
            JointMode::Stuck => self.holding_margin(i, solved.tau_f[i]) >= 0.0,
            JointMode::Slide(s) => p.dq[i] != 0.0 || s * solved.ddq[i] > 0.0,
        })
    }
}

/// Solves the 2×2 symmetric positive-definite system M x = b.
fn solve2(m: &Matrix2<f64>, b: &Vector2<f64>) -> [f64; 2] {
    let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
    [
        (m[(1, 1)] * b[0] - m[(0, 1)] * b[1]) / det,
        (m[(0, 0)] * b[1] - m[(1, 0)] * b[0]) / det,
    ]
}
