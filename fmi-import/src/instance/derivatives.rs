//! Directional derivatives and the input/output derivatives of Co-Simulation.

use super::*;

impl Instance {
    /// `fmi2GetDirectionalDerivative`: `unknowns` (Real) by `knowns` (Real) seeded with `seed`,
    /// written to `sensitivity` (one value per unknown).
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &VariableRefs,
        knowns: &VariableRefs,
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<()> {
        self.require_capability(
            self.shared.co_simulation.provides_directional_derivative,
            "providesDirectionalDerivative",
        )?;
        self.require("fmi2GetDirectionalDerivative", READABLE)?;
        self.check_refs(
            "fmi2GetDirectionalDerivative",
            unknowns,
            ValueType::Real,
            sensitivity.len(),
        )?;
        self.check_refs(
            "fmi2GetDirectionalDerivative",
            knowns,
            ValueType::Real,
            seed.len(),
        )?;
        let (u, k) = (unknowns.value_references(), knowns.value_references());
        self.call("fmi2GetDirectionalDerivative", |f, c| unsafe {
            (f.get_directional_derivative)(
                c,
                u.as_ptr(),
                u.len(),
                k.as_ptr(),
                k.len(),
                seed.as_ptr(),
                sensitivity.as_mut_ptr(),
            )
        })
    }

    /// `fmi2SetRealInputDerivatives`: the `orders`-th time derivatives of the Real inputs
    /// `refs` (needs `canInterpolateInputs`).
    pub fn set_real_input_derivatives(
        &mut self,
        refs: &VariableRefs,
        orders: &[i32],
        values: &[f64],
    ) -> Result<()> {
        self.require_capability(
            self.shared.co_simulation.can_interpolate_inputs,
            "canInterpolateInputs",
        )?;
        self.check_set(
            "fmi2SetRealInputDerivatives",
            refs,
            ValueType::Real,
            values.len(),
        )?;
        self.check_refs(
            "fmi2SetRealInputDerivatives",
            refs,
            ValueType::Real,
            orders.len(),
        )?;
        let vr = refs.value_references();
        self.call("fmi2SetRealInputDerivatives", |f, c| unsafe {
            (f.set_real_input_derivatives)(
                c,
                vr.as_ptr(),
                vr.len(),
                orders.as_ptr(),
                values.as_ptr(),
            )
        })
    }

    /// `fmi2GetRealOutputDerivatives`: the `orders`-th time derivatives of the Real outputs
    /// `refs` (order at most `maxOutputDerivativeOrder`).
    pub fn get_real_output_derivatives(
        &mut self,
        refs: &VariableRefs,
        orders: &[i32],
        values: &mut [f64],
    ) -> Result<()> {
        self.require_capability(
            self.shared.co_simulation.max_output_derivative_order > 0,
            "maxOutputDerivativeOrder",
        )?;
        self.require("fmi2GetRealOutputDerivatives", AFTER_STEP)?;
        self.check_refs(
            "fmi2GetRealOutputDerivatives",
            refs,
            ValueType::Real,
            values.len(),
        )?;
        self.check_refs(
            "fmi2GetRealOutputDerivatives",
            refs,
            ValueType::Real,
            orders.len(),
        )?;
        let vr = refs.value_references();
        self.call("fmi2GetRealOutputDerivatives", |f, c| unsafe {
            (f.get_real_output_derivatives)(
                c,
                vr.as_ptr(),
                vr.len(),
                orders.as_ptr(),
                values.as_mut_ptr(),
            )
        })
    }
}
