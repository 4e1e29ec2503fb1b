//! Stepping, cancelling and the status queries; the derivative functions, which
//! Co-Simulation models of this framework do not support.
#![allow(non_snake_case)] // the C names of FMI functions

use super::*;

// ---------------------------------------------------------------------------------------
// Unsupported: derivatives

/// `fmi2GetDirectionalDerivative`: not provided (`providesDirectionalDerivative` is false).
///
/// # Safety
/// Always safe to call; marked unsafe for the FMI function type.
pub unsafe fn fmi2GetDirectionalDerivative<M: Model>(
    c: fmi2Component,
    _vUnknown_ref: *const fmi2ValueReference,
    _nUnknown: usize,
    _vKnown_ref: *const fmi2ValueReference,
    _nKnown: usize,
    _dvKnown: *const fmi2Real,
    _dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    call::<M>(
        c,
        Function::GetDirectionalDerivative,
        String::new,
        |_, _| Err(Failure::error(M::NO_DIRECTIONAL_DERIVATIVE)),
    )
}

/// `fmi2SetRealInputDerivatives`: not supported (`canInterpolateInputs` is false).
///
/// # Safety
/// Always safe to call; marked unsafe for the FMI function type.
pub unsafe fn fmi2SetRealInputDerivatives<M: Model>(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    call::<M>(c, Function::SetRealInputDerivatives, String::new, |_, _| {
        Err(Failure::error(M::NO_INPUT_DERIVATIVES))
    })
}

/// `fmi2GetRealOutputDerivatives`: not supported (`maxOutputDerivativeOrder` is 0).
///
/// # Safety
/// Always safe to call; marked unsafe for the FMI function type.
pub unsafe fn fmi2GetRealOutputDerivatives<M: Model>(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    call::<M>(
        c,
        Function::GetRealOutputDerivatives,
        String::new,
        |_, _| {
            Err(Failure::error(
                "not supported: maxOutputDerivativeOrder is 0",
            ))
        },
    )
}

// ---------------------------------------------------------------------------------------
// Stepping and status

/// `fmi2DoStep`: advances the model from `currentCommunicationPoint` (which must equal the
/// instance time within `TIME_TOLERANCE * max(1, |t|)`) by `communicationStepSize > 0` with
/// the inputs held constant.
///
/// # Safety
/// Always safe to call; marked unsafe for the FMI function type.
pub unsafe fn fmi2DoStep<M: Model>(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    call::<M>(
        c,
        Function::DoStep,
        || {
            format!(
                "currentCommunicationPoint = {currentCommunicationPoint}, communicationStepSize \
                 = {communicationStepSize}, noSetFMUStatePriorToCurrentPoint = \
                 {noSetFMUStatePriorToCurrentPoint}"
            )
        },
        |instance, _| instance.do_step(currentCommunicationPoint, communicationStepSize),
    )
}

/// `fmi2CancelStep`: never allowed, since no step is ever in progress.
///
/// # Safety
/// Always safe to call; marked unsafe for the FMI function type.
pub unsafe fn fmi2CancelStep<M: Model>(c: fmi2Component) -> fmi2Status {
    call::<M>(c, Function::CancelStep, String::new, |_, _| Ok(()))
}

/// `fmi2GetStatus`: fmi2Discard for every kind (no asynchronous steps).
///
/// # Safety
/// `value` must be NULL or point to an `fmi2Status`.
pub unsafe fn fmi2GetStatus<M: Model>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    call::<M>(
        c,
        Function::GetStatus,
        || format!("s = {s}"),
        |instance, _| {
            // SAFETY: the caller passes a pointer to an fmi2Status.
            unsafe { out_ref(value, "value") }?;
            instance.get_status(status_kind(s)?)
        },
    )
}

/// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` is the instance time.
///
/// # Safety
/// `value` must be NULL or point to an `fmi2Real`.
pub unsafe fn fmi2GetRealStatus<M: Model>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    call::<M>(
        c,
        Function::GetRealStatus,
        || format!("s = {s}"),
        |instance, _| {
            // SAFETY: the caller passes a pointer to an fmi2Real.
            let value = unsafe { out_ref(value, "value") }?;
            *value = instance.get_real_status(status_kind(s)?)?;
            Ok(())
        },
    )
}

/// `fmi2GetIntegerStatus`: fmi2Discard for every kind.
///
/// # Safety
/// `value` must be NULL or point to an `fmi2Integer`.
pub unsafe fn fmi2GetIntegerStatus<M: Model>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    call::<M>(
        c,
        Function::GetIntegerStatus,
        || format!("s = {s}"),
        |instance, _| {
            // SAFETY: the caller passes a pointer to an fmi2Integer.
            unsafe { out_ref(value, "value") }?;
            instance.unavailable_status(status_kind(s)?, "fmi2GetIntegerStatus")
        },
    )
}

/// `fmi2GetBooleanStatus`: `fmi2Terminated` is false.
///
/// # Safety
/// `value` must be NULL or point to an `fmi2Boolean`.
pub unsafe fn fmi2GetBooleanStatus<M: Model>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    call::<M>(
        c,
        Function::GetBooleanStatus,
        || format!("s = {s}"),
        |instance, _| {
            // SAFETY: the caller passes a pointer to an fmi2Boolean.
            let value = unsafe { out_ref(value, "value") }?;
            *value = fmi2Boolean::from(instance.get_boolean_status(status_kind(s)?)?);
            Ok(())
        },
    )
}

/// `fmi2GetStringStatus`: fmi2Discard for every kind.
///
/// # Safety
/// `value` must be NULL or point to an `fmi2String`.
pub unsafe fn fmi2GetStringStatus<M: Model>(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    call::<M>(
        c,
        Function::GetStringStatus,
        || format!("s = {s}"),
        |instance, _| {
            // SAFETY: the caller passes a pointer to an fmi2String.
            unsafe { out_ref(value, "value") }?;
            instance.unavailable_status(status_kind(s)?, "fmi2GetStringStatus")
        },
    )
}
