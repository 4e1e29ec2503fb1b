//! The system tests' planning helpers: an SSD read and planned against "Box"
//! (`test_support::ssd`).
#![allow(dead_code)]

pub use test_support::ssd::*;
pub use test_support::{assert_mentions, two_link_arm};

use cosim::system::{Algorithm, PlanOptions, SystemError, SystemPlan};

/// Reads the SSD `text` (with a placeholder `box.fmu` next to it) and plans it with Box
/// for every component, a 1 ms step and the system input connectors `external_inputs`.
pub fn plan_full(
    text: &str,
    algorithm: Algorithm,
    component_steps: &[(&str, f64)],
    external_inputs: &[&str],
) -> Result<SystemPlan, SystemError> {
    let dir = SystemDir::new(text, &[("box.fmu", b"placeholder")]);
    let ssp = ssp::read(dir.ssd())?;
    let descriptions = vec![box_md(); ssp.structure.system.components.len()];
    let owned = |names: &[&str]| names.iter().map(|n| (*n).to_owned()).collect();
    let plan = SystemPlan::new(
        &ssp.structure,
        &descriptions,
        &PlanOptions {
            algorithm,
            step: 1e-3,
            component_steps: component_steps
                .iter()
                .map(|(n, h)| ((*n).to_owned(), *h))
                .collect(),
            external_inputs: owned(external_inputs),
        },
    )?;
    Ok(plan)
}

/// [`plan_full`] without external inputs.
pub fn plan_with(
    text: &str,
    algorithm: Algorithm,
    component_steps: &[(&str, f64)],
) -> Result<SystemPlan, SystemError> {
    plan_full(text, algorithm, component_steps, &[])
}

/// [`plan_with`] with Gauss-Seidel and no component steps.
pub fn plan(text: &str) -> Result<SystemPlan, SystemError> {
    plan_with(text, Algorithm::GaussSeidel, &[])
}

/// [`plan`] with the system input connectors `inputs` as external inputs.
pub fn plan_inputs(text: &str, inputs: &[&str]) -> Result<SystemPlan, SystemError> {
    plan_full(text, Algorithm::GaussSeidel, &[], inputs)
}
