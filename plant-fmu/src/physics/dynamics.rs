//! Rigid-body dynamics of the planar two-link arm with point masses at the link tips.
//!
//! Joint angles are measured from the horizontal (q1 absolute, q2 relative to link 1), gravity
//! acts in the plane. With c2 = cos q2, s2 = sin q2 the equations of motion are
//!
//! ```text
//! M(q) q̈ + C(q, q̇) q̇ + G(q) + τ_f = τ
//! M11 = (m1 + m2) l1² + m2 l2² + 2 m2 l1 l2 c2,   M12 = M21 = m2 l2² + m2 l1 l2 c2,   M22 = m2 l2²
//! (C q̇)1 = -m2 l1 l2 s2 (2 q̇1 q̇2 + q̇2²),        (C q̇)2 = m2 l1 l2 s2 q̇1²
//! G1 = (m1 + m2) l1 g cos q1 + m2 l2 g cos(q1 + q2), G2 = m2 l2 g cos(q1 + q2)
//! ```
//!
//! which follow from the Lagrangian L = ½ q̇ᵀ M(q) q̇ - V(q) with potential energy
//! V = (m1 + m2) g l1 sin q1 + m2 g l2 sin(q1 + q2). The reference paper's printed equations
//! (its Section IV) garble the velocity terms: joint 1 carries only -m2 l1 l2 s2 θ̇2² (the
//! Coriolis term -2 m2 l1 l2 s2 θ̇1 θ̇2 is dropped) and joint 2 carries m2 l1 l2 s2 θ̇2, which is
//! not even a torque (the centrifugal term is m2 l1 l2 s2 θ̇1²). The energy-consistent form above
//! is used instead,
//! so that a frictionless, torque-free arm conserves energy.

use nalgebra::{Matrix2, Vector2};

use super::config::ArmParams;

impl ArmParams {
    /// The inertia matrix M(q) \[kg·m²\] (symmetric positive definite).
    pub fn mass_matrix(&self, q: [f64; 2]) -> Matrix2<f64> {
        let c2 = q[1].cos();
        self.mass_matrix_c2(c2)
    }

    /// M(q) from cos q2.
    fn mass_matrix_c2(&self, c2: f64) -> Matrix2<f64> {
        let Self { m1, m2, l1, l2, .. } = *self;
        let m22 = m2 * l2 * l2;
        let m12 = m22 + m2 * l1 * l2 * c2;
        let m11 = (m1 + m2) * l1 * l1 + m22 + 2.0 * m2 * l1 * l2 * c2;
        Matrix2::new(m11, m12, m12, m22)
    }

    /// The Coriolis and centrifugal torques C(q, q̇) q̇ \[N·m\].
    pub fn coriolis(&self, q: [f64; 2], dq: [f64; 2]) -> Vector2<f64> {
        self.coriolis_s2(q[1].sin(), dq)
    }

    /// C(q, q̇) q̇ from sin q2.
    fn coriolis_s2(&self, s2: f64, dq: [f64; 2]) -> Vector2<f64> {
        let k = self.m2 * self.l1 * self.l2 * s2;
        Vector2::new(
            -k * (2.0 * dq[0] * dq[1] + dq[1] * dq[1]),
            k * dq[0] * dq[0],
        )
    }

    /// The gravity torques G(q) \[N·m\] (the torques that hold the arm still without friction).
    pub fn gravity(&self, q: [f64; 2]) -> Vector2<f64> {
        self.gravity_c(q[0].cos(), (q[0] + q[1]).cos())
    }

    /// G(q) from cos q1 and cos(q1 + q2).
    fn gravity_c(&self, c1: f64, c12: f64) -> Vector2<f64> {
        let Self { m1, m2, l1, l2, g } = *self;
        let g2 = m2 * l2 * g * c12;
        Vector2::new((m1 + m2) * l1 * g * c1 + g2, g2)
    }

    /// Everything in the equations of motion except the inertia and friction terms, for one
    /// state: M(q), and the bias torques C(q, q̇) q̇ + G(q).
    /// Two `sin_cos` calls give every trigonometric value needed, cos(q1 + q2) by the addition
    /// theorem (this is the right-hand side's hot path).
    pub(crate) fn terms(&self, q: [f64; 2], dq: [f64; 2]) -> (Matrix2<f64>, Vector2<f64>) {
        let (s1, c1) = q[0].sin_cos();
        let (s2, c2) = q[1].sin_cos();
        let m = self.mass_matrix_c2(c2);
        let bias = self.coriolis_s2(s2, dq) + self.gravity_c(c1, c1 * c2 - s1 * s2);
        (m, bias)
    }

    /// The torques τ that produce acceleration `ddq` at state (`q`, `dq`) without friction:
    /// M(q) q̈ + C(q, q̇) q̇ + G(q).
    pub fn inverse_dynamics(&self, q: [f64; 2], dq: [f64; 2], ddq: [f64; 2]) -> [f64; 2] {
        let (m, bias) = self.terms(q, dq);
        let tau = m * Vector2::from(ddq) + bias;
        [tau[0], tau[1]]
    }

    /// Kinetic energy ½ q̇ᵀ M(q) q̇ \[J\].
    pub fn kinetic_energy(&self, q: [f64; 2], dq: [f64; 2]) -> f64 {
        let v = Vector2::from(dq);
        0.5 * v.dot(&(self.mass_matrix(q) * v))
    }

    /// Potential energy (m1 + m2) g l1 sin q1 + m2 g l2 sin(q1 + q2) \[J\].
    pub fn potential_energy(&self, q: [f64; 2]) -> f64 {
        let Self { m1, m2, l1, l2, g } = *self;
        (m1 + m2) * g * l1 * q[0].sin() + m2 * g * l2 * (q[0] + q[1]).sin()
    }
}
