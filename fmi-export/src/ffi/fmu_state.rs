//! FMU states: get, set, free, serialize and deserialize.
#![allow(non_snake_case)] // the C names of FMI functions

use super::*;

// ---------------------------------------------------------------------------------------
// FMU state

/// `fmi2GetFMUstate`: saves the state into `*FMUstate` (a new state if it is NULL).
///
/// # Safety
/// `FMUstate` must be NULL or point to an `fmi2FMUstate`.
pub unsafe fn fmi2GetFMUstate<M: Model>(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    call::<M>(c, Function::GetFmuState, String::new, |instance, _| {
        // SAFETY: the caller passes a pointer to an fmi2FMUstate.
        let slot = unsafe { out_ref(FMUstate, "FMUstate") }?;
        let handle = instance.get_fmu_state(state_handle(*slot))?;
        *slot = state_pointer(handle);
        Ok(())
    })
}

/// `fmi2SetFMUstate`: restores a state saved or deserialized by this instance.
///
/// # Safety
/// Always safe to call; marked unsafe for the FMI function type.
pub unsafe fn fmi2SetFMUstate<M: Model>(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    call::<M>(c, Function::SetFmuState, String::new, |instance, _| {
        instance.set_fmu_state(required_state(FMUstate)?)
    })
}

/// `fmi2FreeFMUstate`: frees `*FMUstate` and sets it to NULL (a NULL state is ignored).
///
/// # Safety
/// `FMUstate` must be NULL or point to an `fmi2FMUstate`.
pub unsafe fn fmi2FreeFMUstate<M: Model>(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    call::<M>(c, Function::FreeFmuState, String::new, |instance, _| {
        // SAFETY: the caller passes a pointer to an fmi2FMUstate.
        let slot = unsafe { out_ref(FMUstate, "FMUstate") }?;
        instance.free_fmu_state(state_handle(*slot))?;
        *slot = ptr::null_mut();
        Ok(())
    })
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// `size` must be NULL or point to a `size_t`.
pub unsafe fn fmi2SerializedFMUstateSize<M: Model>(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    call::<M>(
        c,
        Function::SerializedFmuStateSize,
        String::new,
        |instance, _| {
            // SAFETY: the caller passes a pointer to a size_t.
            let size = unsafe { out_ref(size, "size") }?;
            let bytes = instance.serialize_fmu_state(required_state(FMUstate)?, M::guid())?;
            *size = bytes.len();
            Ok(())
        },
    )
}

/// `fmi2SerializeFMUstate`: writes the versioned byte format of [`crate::snapshot`].
///
/// # Safety
/// `serializedState` must hold `size` bytes.
pub unsafe fn fmi2SerializeFMUstate<M: Model>(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    call::<M>(
        c,
        Function::SerializeFmuState,
        || format!("size = {size}"),
        |instance, _| {
            let bytes = instance.serialize_fmu_state(required_state(FMUstate)?, M::guid())?;
            if size < bytes.len() {
                return Err(Failure::error(format!(
                    "size = {size} is smaller than the serialized state ({} bytes, see \
                     fmi2SerializedFMUstateSize)",
                    bytes.len()
                )));
            }
            // SAFETY: the caller passes size >= bytes.len() writable bytes.
            let out =
                unsafe { output(serializedState.cast::<u8>(), bytes.len(), "serializedState") }?;
            out.copy_from_slice(&bytes);
            Ok(())
        },
    )
}

/// `fmi2DeSerializeFMUstate`: checks and reads a serialized state into `*FMUstate`.
///
/// # Safety
/// `serializedState` must hold `size` bytes; `FMUstate` must be NULL or point to an
/// `fmi2FMUstate`.
pub unsafe fn fmi2DeSerializeFMUstate<M: Model>(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    call::<M>(
        c,
        Function::DeserializeFmuState,
        || format!("size = {size}"),
        |instance, _| {
            // SAFETY: the caller passes size readable bytes.
            let bytes = unsafe { input(serializedState.cast::<u8>(), size, "serializedState") }?;
            // SAFETY: the caller passes a pointer to an fmi2FMUstate.
            let slot = unsafe { out_ref(FMUstate, "FMUstate") }?;
            let handle = instance.deserialize_fmu_state(bytes, M::guid(), state_handle(*slot))?;
            *slot = state_pointer(handle);
            Ok(())
        },
    )
}
