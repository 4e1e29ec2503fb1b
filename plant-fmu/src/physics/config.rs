//! Plain-data configuration of the plant: arm geometry, friction and solver settings.
//!
//! Defaults are the reference paper's values (m1 = 6, m2 = 4, l1 = l2 = 0.4, g = 9.8,
//! Stribeck friction α0 = 2.5, α1 = α2 = 2, β1 = β2 = 1.5, Coulomb + viscous fc = 2, fv = 1).
//!
//! The LuGre defaults are those of Canudas de Wit, Olsson, Åström and Lischinsky, "A new model
//! for control of systems with friction", IEEE TAC 40(3), 1995 (σ0 = 1e5 N/m, σ1 = √σ0 N·s/m,
//! σ2 = 0.4 N·s/m, Fc = 1 N, Fs = 1.5 N, vs = 1e-3 m/s for a 1 kg mass), rescaled to the joints
//! of this arm: Fc = fc = 2 N·m (the paper's Coulomb level), Fs = 1.5 Fc = 3 N·m (the same
//! static-to-Coulomb ratio), σ2 = fv = 1 N·m·s/rad (the paper's viscous term), vs = 0.1 rad/s,
//! σ0 = 1e4 N·m/rad (pre-sliding deflection Fs/σ0 = 0.3 mrad) and σ1 = √(σ0 · 1 kg·m²) = 100
//! N·m·s/rad (the same damping ratio 0.5 of the bristle mode as in the paper for a unit inertia;
//! the joint inertias of this arm are 0.64 to 3.2 kg·m²).

/// Geometry and masses of the arm (point masses at the link tips).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmParams {
    /// Mass at the tip of link 1 \[kg\].
    pub m1: f64,
    /// Mass at the tip of link 2 \[kg\].
    pub m2: f64,
    /// Length of link 1 \[m\].
    pub l1: f64,
    /// Length of link 2 \[m\].
    pub l2: f64,
    /// Gravitational acceleration, acting in the plane of motion \[m/s²\].
    pub g: f64,
}

/// Which friction model acts on the joints (the same kind on both joints, each with its own
/// parameters).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrictionModel {
    /// No friction.
    None,
    /// F = fv v + fc sgn v (the paper's case 1).
    CoulombViscous,
    /// The paper's five-parameter map, eq. (1) (the paper's case 2).
    Stribeck,
    /// The LuGre dynamic model, one bristle state per joint.
    LuGre,
}

/// How friction at zero velocity is treated (static models only; LuGre has its own dynamics).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stiction {
    /// A joint at rest sticks while the holding torque stays within its breakaway torque.
    StickSlip,
    /// The paper's plain static map with sgn(0) = 0, for comparison: a joint whose velocity
    /// reaches zero gets zero friction (sgn 0 = 0) until the end of the next internal step,
    /// and the map's sign is then taken from the velocity again. This is what a fixed-step
    /// simulation of the map does, and like one it lets the arm creep under torques that
    /// stick-slip would hold.
    Map,
}

/// The explicit Runge-Kutta pair that integrates the static friction models (LuGre always uses
/// the Rosenbrock method). Both control the local error to the same tolerances, so the choice
/// changes the cost, not the accuracy asked for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolverMethod {
    /// Dormand and Prince's 5(4) pair: six evaluations per step. The cheaper one while the
    /// communication interval, not the tolerance, bounds the step: at the default tolerance
    /// its natural step on the paper's motion is longer than 1 ms, so a 1 ms interval costs
    /// one step.
    Dopri5,
    /// Dormand and Prince's 8(5,3) pair: eleven evaluations per step, longer steps. The cheaper
    /// one for long communication intervals at tight tolerances.
    Dop853,
}

/// Friction parameters of one joint. Which fields are used depends on [`FrictionModel`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointFriction {
    /// Coulomb level \[N·m\] (Coulomb + viscous; also LuGre's Coulomb level).
    pub fc: f64,
    /// Viscous coefficient \[N·m·s/rad\] (Coulomb + viscous; also LuGre's σ2).
    pub fv: f64,
    /// Stribeck α0 \[N·m\].
    pub alpha0: f64,
    /// Stribeck α1 \[N·m\].
    pub alpha1: f64,
    /// Stribeck α2 \[N·m\].
    pub alpha2: f64,
    /// Stribeck β1 \[s/rad\].
    pub beta1: f64,
    /// Stribeck β2 \[s/rad\].
    pub beta2: f64,
    /// When true, the `*_neg` α values apply for negative velocity.
    pub asymmetric: bool,
    /// Stribeck α0 for negative velocity \[N·m\].
    pub alpha0_neg: f64,
    /// Stribeck α1 for negative velocity \[N·m\].
    pub alpha1_neg: f64,
    /// Stribeck α2 for negative velocity \[N·m\].
    pub alpha2_neg: f64,
    /// LuGre bristle stiffness σ0 \[N·m/rad\].
    pub sigma0: f64,
    /// LuGre bristle damping σ1 \[N·m·s/rad\].
    pub sigma1: f64,
    /// LuGre static (breakaway) level Fs \[N·m\].
    pub fs: f64,
    /// LuGre Stribeck velocity vs \[rad/s\].
    pub vs: f64,
}

/// Settings of the internal integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverSettings {
    /// Relative tolerance of the adaptive internal step.
    pub rtol: f64,
    /// Absolute tolerance of the adaptive internal step.
    pub atol: f64,
    /// Largest internal step \[s\].
    pub max_step: f64,
    /// The Runge-Kutta pair of the static friction models.
    pub method: SolverMethod,
}

/// Everything that defines a plant instance before it runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantConfig {
    /// Geometry and masses.
    pub arm: ArmParams,
    /// Friction model kind.
    pub friction: FrictionModel,
    /// Zero-velocity treatment.
    pub stiction: Stiction,
    /// Friction parameters of joint 1 and joint 2.
    pub joints: [JointFriction; 2],
    /// Integrator settings.
    pub solver: SolverSettings,
    /// Initial joint angles \[rad\].
    pub q0: [f64; 2],
    /// Initial joint velocities \[rad/s\].
    pub dq0: [f64; 2],
}

/// A parameter value that the plant rejects, naming the parameter and the value.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("invalid parameter {name} = {value}: {reason}")]
pub struct ParamError {
    /// Parameter name as in the FMU's variable table (e.g. `m1`, `joint2.beta1`).
    pub name: String,
    /// The rejected value.
    pub value: f64,
    /// Why it is rejected.
    pub reason: &'static str,
}

impl Default for ArmParams {
    /// The reference paper's arm: m1 = 6 kg, m2 = 4 kg, l1 = l2 = 0.4 m, g = 9.8 m/s².
    fn default() -> Self {
        Self {
            m1: 6.0,
            m2: 4.0,
            l1: 0.4,
            l2: 0.4,
            g: 9.8,
        }
    }
}

impl Default for JointFriction {
    /// The paper's friction parameters (Coulomb + viscous case 1, Stribeck case 2, symmetric)
    /// and the rescaled LuGre parameters described in the module documentation.
    fn default() -> Self {
        Self {
            fc: 2.0,
            fv: 1.0,
            alpha0: 2.5,
            alpha1: 2.0,
            alpha2: 2.0,
            beta1: 1.5,
            beta2: 1.5,
            asymmetric: false,
            alpha0_neg: 2.5,
            alpha1_neg: 2.0,
            alpha2_neg: 2.0,
            sigma0: 1.0e4,
            sigma1: 100.0,
            fs: 3.0,
            vs: 0.1,
        }
    }
}

impl Default for SolverSettings {
    /// rtol = 1e-10, atol = 1e-12, max_step = 0.1 s, DOPRI5: about 1e-10 accuracy in q for
    /// the paper's motions, at one internal step per 1 ms communication step.
    fn default() -> Self {
        Self {
            rtol: 1.0e-10,
            atol: 1.0e-12,
            max_step: 0.1,
            method: SolverMethod::Dopri5,
        }
    }
}

impl Default for PlantConfig {
    /// Paper's arm with Stribeck friction and stick-slip, at rest at q = (-1, 1).
    fn default() -> Self {
        Self {
            arm: ArmParams::default(),
            friction: FrictionModel::Stribeck,
            stiction: Stiction::StickSlip,
            joints: [JointFriction::default(); 2],
            solver: SolverSettings::default(),
            q0: [-1.0, 1.0],
            dq0: [0.0, 0.0],
        }
    }
}

/// What a parameter must satisfy.
#[derive(Clone, Copy)]
enum Rule {
    /// Finite and > 0.
    Positive,
    /// Finite and ≥ 0.
    NonNegative,
    /// Finite.
    Finite,
}

impl Rule {
    fn check(self, name: String, value: f64) -> Result<(), ParamError> {
        let reason = match self {
            _ if !value.is_finite() => "must be a finite number",
            Rule::Positive if value <= 0.0 => "must be positive",
            Rule::NonNegative if value < 0.0 => "must not be negative",
            _ => return Ok(()),
        };
        Err(ParamError {
            name,
            value,
            reason,
        })
    }
}

impl JointFriction {
    /// Checks every field (all of them, whichever model is selected, so that switching the
    /// model at run time cannot expose a bad value). `prefix` is e.g. `joint1`.
    fn validate(&self, prefix: &str) -> Result<(), ParamError> {
        use Rule::{NonNegative, Positive};
        let fields = [
            ("fc", self.fc, NonNegative),
            ("fv", self.fv, NonNegative),
            ("alpha0", self.alpha0, NonNegative),
            ("alpha1", self.alpha1, NonNegative),
            ("alpha2", self.alpha2, NonNegative),
            ("beta1", self.beta1, Positive),
            ("beta2", self.beta2, Positive),
            ("alpha0_neg", self.alpha0_neg, NonNegative),
            ("alpha1_neg", self.alpha1_neg, NonNegative),
            ("alpha2_neg", self.alpha2_neg, NonNegative),
            ("sigma0", self.sigma0, NonNegative),
            ("sigma1", self.sigma1, NonNegative),
            ("fs", self.fs, NonNegative),
            ("vs", self.vs, Positive),
        ];
        for (name, value, rule) in fields {
            rule.check(format!("{prefix}.{name}"), value)?;
        }
        Ok(())
    }
}

impl PlantConfig {
    /// Checks every parameter; the error names the first offending one with its FMU variable
    /// name (`m1`, `joint2.beta1`, `solver.rtol`, ...) and its value.
    pub fn validate(&self) -> Result<(), ParamError> {
        use Rule::{Finite, NonNegative, Positive};
        let a = &self.arm;
        let s = &self.solver;
        let fields = [
            ("m1", a.m1, Positive),
            ("m2", a.m2, Positive),
            ("l1", a.l1, Positive),
            ("l2", a.l2, Positive),
            ("g", a.g, NonNegative),
            ("q1_0", self.q0[0], Finite),
            ("q2_0", self.q0[1], Finite),
            ("dq1_0", self.dq0[0], Finite),
            ("dq2_0", self.dq0[1], Finite),
            ("solver.rtol", s.rtol, Positive),
            ("solver.atol", s.atol, Positive),
            ("solver.max_step", s.max_step, Positive),
        ];
        for (name, value, rule) in fields {
            rule.check(name.to_string(), value)?;
        }
        for (i, joint) in self.joints.iter().enumerate() {
            let prefix = format!("joint{}", i + 1);
            joint.validate(&prefix)?;
            if self.friction == FrictionModel::LuGre {
                // g(v) lies between Fc and Fs and divides the bristle dynamics.
                Positive.check(format!("{prefix}.fc"), joint.fc)?;
                Positive.check(format!("{prefix}.fs"), joint.fs)?;
            }
        }
        self.validate_derived()
    }

    /// Checks the quantities the dynamics computes from the parameters (bounds of the
    /// inertia terms over all angles, the gravity torques, the friction levels): finite
    /// parameters such as m1 = 1e308 or l1 = m1 = 1e300 can still overflow them, and the
    /// plant would then output ±inf with fmi2OK.
    fn validate_derived(&self) -> Result<(), ParamError> {
        let ArmParams { m1, m2, l1, l2, g } = self.arm;
        let m11 = (m1 + m2) * l1 * l1 + m2 * l2 * l2 + 2.0 * m2 * l1 * l2;
        let m22 = m2 * l2 * l2;
        let mut derived = vec![
            (
                "(m1 + m2)·l1² + m2·l2² + 2·m2·l1·l2 (largest inertia term M11)".to_owned(),
                m11,
            ),
            (
                "M11·M22 (inertia determinant, M22 = m2·l2²)".to_owned(),
                m11 * m22,
            ),
            (
                "(m1 + m2)·g·(l1 + l2) (largest gravity torque)".to_owned(),
                (m1 + m2) * g * (l1 + l2),
            ),
        ];
        for (i, j) in self.joints.iter().enumerate() {
            let joint = i + 1;
            derived.push((
                format!("joint{joint}.alpha0 + alpha1 + alpha2 (Stribeck friction level)"),
                j.alpha0 + j.alpha1 + j.alpha2,
            ));
            derived.push((
                format!(
                    "joint{joint}.alpha0_neg + alpha1_neg + alpha2_neg (Stribeck friction level)"
                ),
                j.alpha0_neg + j.alpha1_neg + j.alpha2_neg,
            ));
            derived.push((
                format!("joint{joint}.fc + fs (Coulomb and static friction levels)"),
                j.fc + j.fs,
            ));
        }
        for (name, value) in derived {
            if !value.is_finite() {
                return Err(ParamError {
                    name,
                    value,
                    reason:
                        "this quantity derived from the parameters overflows; it must be finite",
                });
            }
        }
        Ok(())
    }
}
