//! Joint friction torques. Sign convention: the friction torque τ_f enters the equations of
//! motion as M q̈ + C q̇ + G + τ_f = τ, so it is positive for positive velocity (it acts against
//! the motion).
//!
//! The static models (Coulomb + viscous, Stribeck) are written as two smooth *branches*, one per
//! direction of motion s = ±1; the static map is the branch selected by sgn v, with sgn 0 = 0.
//! The stick-slip integrator keeps a joint on one branch for a whole internal step and locates
//! the velocity zero crossing instead of jumping across the discontinuity.

use super::config::{FrictionModel, JointFriction};

/// The largest exponent of the Stribeck terms' continuation past v = 0 (e^40 ≈ 2.4e17).
const CONTINUATION_EXPONENT: f64 = 40.0;

/// Direction of motion of a joint: +1, -1, or 0 (at rest, the `sgn 0 = 0` of the static map).
pub(crate) type Sign = f64;

/// sgn v with sgn 0 = 0.
pub(crate) fn sgn(v: f64) -> Sign {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

impl JointFriction {
    /// The static friction map τ_f(v) of `model` with sgn 0 = 0 (the paper's map; for LuGre the
    /// steady-state sliding friction g(v) sgn v + σ2 v, the map the bristles settle to at
    /// constant velocity).
    pub fn map_torque(&self, model: FrictionModel, v: f64) -> f64 {
        match model {
            FrictionModel::LuGre => sgn(v) * self.lugre_g(v) + self.fv * v,
            _ => self.branch(model, v, sgn(v)),
        }
    }

    /// The breakaway torque of a static model for motion in direction `s` (±1): the largest
    /// friction torque a joint at rest can hold against a push in that direction.
    pub fn breakaway(&self, model: FrictionModel, s: Sign) -> f64 {
        match model {
            FrictionModel::None | FrictionModel::LuGre => 0.0,
            FrictionModel::CoulombViscous => self.fc,
            FrictionModel::Stribeck => {
                let (a0, a1, _) = self.alphas(s);
                a0 + a1
            }
        }
    }

    /// The Stribeck α0, α1, α2 that apply for direction `s`.
    fn alphas(&self, s: Sign) -> (f64, f64, f64) {
        if self.asymmetric && s < 0.0 {
            (self.alpha0_neg, self.alpha1_neg, self.alpha2_neg)
        } else {
            (self.alpha0, self.alpha1, self.alpha2)
        }
    }

    /// The smooth friction branch for direction `s` evaluated at velocity `v`: the static map
    /// continued analytically through v = 0 (so that s v may become slightly negative inside a
    /// step that ends at a located zero crossing). `s = 0` gives the map's value of a joint held
    /// at sgn 0 = 0 (the viscous part only). Not used for LuGre.
    pub(crate) fn branch(&self, model: FrictionModel, v: f64, s: Sign) -> f64 {
        match model {
            FrictionModel::None | FrictionModel::LuGre => 0.0,
            FrictionModel::CoulombViscous => self.fv * v + self.fc * s,
            FrictionModel::Stribeck => {
                if s == 0.0 {
                    return 0.0;
                }
                let (a0, a1, a2) = self.alphas(s);
                let w = s * v;
                // Past the zero crossing (w < 0) the continuation grows as e^(β|w|); capped,
                // it stays finite for any β (a β of 1e16 overflowed at the first reversal).
                // Inside a step that ends at the crossing, β|w| never comes near the cap.
                let e1 = (-self.beta1 * w).min(CONTINUATION_EXPONENT).exp();
                // The paper's case has β1 = β2: one exponential serves both terms.
                let e2 = if self.beta2 == self.beta1 {
                    e1
                } else {
                    (-self.beta2 * w).min(CONTINUATION_EXPONENT).exp()
                };
                s * (a0 + a1 * e1 + a2 * (1.0 - e2))
            }
        }
    }

    /// LuGre's Stribeck curve g(v) = Fc + (Fs - Fc) e^{-(v/vs)²}.
    pub fn lugre_g(&self, v: f64) -> f64 {
        let r = v / self.vs;
        self.fc + (self.fs - self.fc) * (-r * r).exp()
    }

    /// LuGre bristle dynamics ż = v - σ0 |v| z / g(v) (g > 0 is checked by
    /// [`super::PlantConfig::validate`]).
    pub fn lugre_zdot(&self, v: f64, z: f64) -> f64 {
        v - self.sigma0 * v.abs() * z / self.lugre_g(v)
    }

    /// LuGre friction torque σ0 z + σ1 ż + σ2 v with σ2 = fv.
    pub fn lugre_torque(&self, v: f64, z: f64) -> f64 {
        self.sigma0 * z + self.sigma1 * self.lugre_zdot(v, z) + self.fv * v
    }
}
