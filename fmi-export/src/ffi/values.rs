//! Getting and setting variable values.
#![allow(non_snake_case)] // the C names of FMI functions

use super::*;

// ---------------------------------------------------------------------------------------
// Getting and setting variable values

type Getter<M, T> = fn(&mut Instance<M>, &[u32], &mut [T]) -> CallResult;
type Setter<M, T> = fn(&mut Instance<M>, &[u32], &[T]) -> CallResult;

/// # Safety
/// `vr` and `value` must hold `nvr` elements.
unsafe fn get_values<M: Model, T>(
    c: fmi2Component,
    function: Function,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut T,
    get: Getter<M, T>,
) -> fmi2Status {
    call::<M>(
        c,
        function,
        || format!("nvr = {nvr}"),
        |instance, _| {
            // SAFETY: the caller passes nvr value references and nvr value slots.
            let vrs = unsafe { input(vr, nvr, "vr") }?;
            // SAFETY: as above.
            let values = unsafe { output(value, nvr, "value") }?;
            get(instance, vrs, values)
        },
    )
}

/// # Safety
/// `vr` and `value` must hold `nvr` elements.
unsafe fn set_values<M: Model, T>(
    c: fmi2Component,
    function: Function,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T,
    set: Setter<M, T>,
) -> fmi2Status {
    call::<M>(
        c,
        function,
        || format!("nvr = {nvr}"),
        |instance, _| {
            // SAFETY: the caller passes nvr value references and nvr values.
            let vrs = unsafe { input(vr, nvr, "vr") }?;
            // SAFETY: as above.
            let values = unsafe { input(value, nvr, "value") }?;
            set(instance, vrs, values)
        },
    )
}

/// `fmi2GetReal`: inputs, outputs and Real parameters.
///
/// # Safety
/// `vr` and `value` must hold `nvr` elements.
pub unsafe fn fmi2GetReal<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe {
        get_values::<M, _>(
            c,
            Function::GetReal,
            vr,
            nvr,
            value,
            Instance::<M>::get_real,
        )
    }
}

/// `fmi2GetInteger`: the enumeration parameters.
///
/// # Safety
/// `vr` and `value` must hold `nvr` elements.
pub unsafe fn fmi2GetInteger<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe {
        get_values(
            c,
            Function::GetInteger,
            vr,
            nvr,
            value,
            Instance::<M>::get_integer,
        )
    }
}

/// `fmi2GetBoolean`: the Boolean parameters.
///
/// # Safety
/// `vr` and `value` must hold `nvr` elements.
pub unsafe fn fmi2GetBoolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe {
        get_values(
            c,
            Function::GetBoolean,
            vr,
            nvr,
            value,
            Instance::<M>::get_boolean,
        )
    }
}

/// `fmi2GetString`: the model has no String variables; only `nvr = 0` succeeds.
///
/// # Safety
/// `vr` and `value` must hold `nvr` elements.
pub unsafe fn fmi2GetString<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe {
        get_values::<M, _>(c, Function::GetString, vr, nvr, value, |i, vrs, _| {
            i.string_access(vrs)
        })
    }
}

/// `fmi2SetReal`: inputs (any settable state) and Real parameters (before the end of
/// initialization); non-finite values are refused.
///
/// # Safety
/// `vr` and `value` must hold `nvr` elements.
pub unsafe fn fmi2SetReal<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe {
        set_values::<M, _>(
            c,
            Function::SetReal,
            vr,
            nvr,
            value,
            Instance::<M>::set_real,
        )
    }
}

/// `fmi2SetInteger`: the enumeration parameters (item values only).
///
/// # Safety
/// `vr` and `value` must hold `nvr` elements.
pub unsafe fn fmi2SetInteger<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe {
        set_values(
            c,
            Function::SetInteger,
            vr,
            nvr,
            value,
            Instance::<M>::set_integer,
        )
    }
}

/// `fmi2SetBoolean`: the Boolean parameters.
///
/// # Safety
/// `vr` and `value` must hold `nvr` elements.
pub unsafe fn fmi2SetBoolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe {
        set_values(
            c,
            Function::SetBoolean,
            vr,
            nvr,
            value,
            Instance::<M>::set_boolean,
        )
    }
}

/// `fmi2SetString`: the model has no String variables; only `nvr = 0` succeeds.
///
/// # Safety
/// `vr` and `value` must hold `nvr` elements.
pub unsafe fn fmi2SetString<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    // SAFETY: forwarded from the caller.
    unsafe {
        set_values::<M, _>(c, Function::SetString, vr, nvr, value, |i, vrs, _| {
            i.string_access(vrs)
        })
    }
}
