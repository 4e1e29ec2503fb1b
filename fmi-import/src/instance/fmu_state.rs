//! FMU states: get, set, update, free, serialize and deserialize (`canGetAndSetFMUstate`,
//! `canSerializeFMUstate`).

use super::*;

/// The largest serialized FMU state [`Instance::serialize_fmu_state`] accepts: 1 GiB. A size
/// above it from `fmi2SerializedFMUstateSize` is an error, not an allocation.
pub const MAX_SERIALIZED_STATE_BYTES: usize = 1 << 30;

impl Instance {
    pub(super) fn require_capability(
        &self,
        declared: bool,
        capability: &'static str,
    ) -> Result<()> {
        if declared {
            Ok(())
        } else {
            Err(ImportError::NotSupported {
                model: self.shared.described.description.model_name.clone(),
                capability,
            })
        }
    }

    /// Frees the FMU states that were dropped since the last FMU-state call.
    pub(super) fn free_dropped_states(&mut self) {
        for mut handle in self.states.take_dropped() {
            self.free_handle(&mut handle);
        }
    }

    /// `fmi2FreeFMUstate` of one handle; a failure is logged, not returned (it happens on drop).
    pub(super) fn free_handle(&mut self, handle: &mut fmi2::fmi2FMUstate) {
        let mark = self.log.mark();
        let status = Status::from_raw(unsafe {
            (self.functions().free_fmu_state)(self.component.as_ptr(), handle)
        });
        if status.is_failure() {
            log::warn!(
                "fmi2FreeFMUstate failed with {status} on instance '{}': {}",
                self.name,
                self.logged_since(mark)
            );
        }
    }

    fn check_owner(&self, state: &FmuState) -> Result<()> {
        if Arc::ptr_eq(&state.book, &self.states) {
            Ok(())
        } else {
            Err(ImportError::ForeignState {
                owner: state.owner.clone(),
                instance: self.name.clone(),
            })
        }
    }

    fn new_state(&self, handle: fmi2::fmi2FMUstate, machine: Option<InstanceState>) -> FmuState {
        self.states.add(handle);
        FmuState {
            handle,
            book: Arc::clone(&self.states),
            owner: self.name.clone(),
            machine,
        }
    }

    /// `fmi2GetFMUstate`: a copy of the instance's complete state (needs `canGetAndSetFMUstate`).
    pub fn get_fmu_state(&mut self) -> Result<FmuState> {
        self.require_capability(
            self.shared.co_simulation.can_get_and_set_fmu_state,
            "canGetAndSetFMUstate",
        )?;
        self.require("fmi2GetFMUstate", NOT_FATAL)?;
        self.free_dropped_states();
        let mut handle: fmi2::fmi2FMUstate = std::ptr::null_mut();
        self.call("fmi2GetFMUstate", |f, c| unsafe {
            (f.get_fmu_state)(c, &mut handle)
        })?;
        if handle.is_null() {
            return Err(ImportError::NullFromFmu {
                function: "fmi2GetFMUstate",
                instance: self.name.clone(),
                what: "FMU state",
            });
        }
        Ok(self.new_state(handle, Some(self.state)))
    }

    /// `fmi2GetFMUstate` into an existing state of this instance (overwriting it in place).
    pub fn update_fmu_state(&mut self, state: &mut FmuState) -> Result<()> {
        self.check_owner(state)?;
        self.require("fmi2GetFMUstate", NOT_FATAL)?;
        self.free_dropped_states();
        let before = state.handle;
        let mut handle = state.handle;
        self.call("fmi2GetFMUstate", |f, c| unsafe {
            (f.get_fmu_state)(c, &mut handle)
        })?;
        if handle != before {
            self.states.remove(before);
            self.states.add(handle);
            state.handle = handle;
        }
        state.machine = Some(self.state);
        Ok(())
    }

    /// `fmi2SetFMUstate`: restores a state of this instance. The tracked state-machine state
    /// becomes the one at [`Instance::get_fmu_state`]; for a deserialized state it becomes
    /// `stepComplete` (states are normally saved in step mode).
    pub fn set_fmu_state(&mut self, state: &FmuState) -> Result<()> {
        self.check_owner(state)?;
        self.require("fmi2SetFMUstate", NOT_FATAL)?;
        self.free_dropped_states();
        let handle = state.handle;
        self.call("fmi2SetFMUstate", |f, c| unsafe {
            (f.set_fmu_state)(c, handle)
        })?;
        self.state = state.machine.unwrap_or(InstanceState::StepComplete);
        Ok(())
    }

    /// `fmi2FreeFMUstate` now (dropping the state frees it at the next FMU-state call instead).
    pub fn free_fmu_state(&mut self, mut state: FmuState) -> Result<()> {
        self.check_owner(&state)?;
        self.require("fmi2FreeFMUstate", NOT_FATAL)?;
        self.states.remove(state.handle);
        let mut handle = std::mem::replace(&mut state.handle, std::ptr::null_mut());
        self.call("fmi2FreeFMUstate", |f, c| unsafe {
            (f.free_fmu_state)(c, &mut handle)
        })
    }

    /// `fmi2SerializedFMUstateSize` and `fmi2SerializeFMUstate`: the state as bytes (needs
    /// `canSerializeFMUstate`).
    pub fn serialize_fmu_state(&mut self, state: &FmuState) -> Result<Vec<u8>> {
        self.require_capability(
            self.shared.co_simulation.can_serialize_fmu_state,
            "canSerializeFMUstate",
        )?;
        self.check_owner(state)?;
        self.require("fmi2SerializeFMUstate", NOT_FATAL)?;
        self.free_dropped_states();
        let handle = state.handle;
        let mut size = 0usize;
        self.call("fmi2SerializedFMUstateSize", |f, c| unsafe {
            (f.serialized_fmu_state_size)(c, handle, &mut size)
        })?;
        // The size is the FMU's word: checked before anything is allocated for it.
        if size > MAX_SERIALIZED_STATE_BYTES {
            return Err(ImportError::StateTooLarge {
                instance: self.name.clone(),
                size,
                limit: MAX_SERIALIZED_STATE_BYTES,
            });
        }
        let mut bytes = vec![0u8; size];
        self.call("fmi2SerializeFMUstate", |f, c| unsafe {
            (f.serialize_fmu_state)(c, handle, bytes.as_mut_ptr().cast(), size)
        })?;
        Ok(bytes)
    }

    /// `fmi2DeSerializeFMUstate`: a new state of this instance from bytes written by
    /// [`Instance::serialize_fmu_state`] (of this or another instance of the same FMU).
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> Result<FmuState> {
        self.require_capability(
            self.shared.co_simulation.can_serialize_fmu_state,
            "canSerializeFMUstate",
        )?;
        self.require("fmi2DeSerializeFMUstate", NOT_FATAL)?;
        self.free_dropped_states();
        let mut handle: fmi2::fmi2FMUstate = std::ptr::null_mut();
        self.call("fmi2DeSerializeFMUstate", |f, c| unsafe {
            (f.deserialize_fmu_state)(c, bytes.as_ptr().cast(), bytes.len(), &mut handle)
        })?;
        if handle.is_null() {
            return Err(ImportError::NullFromFmu {
                function: "fmi2DeSerializeFMUstate",
                instance: self.name.clone(),
                what: "FMU state",
            });
        }
        Ok(self.new_state(handle, None))
    }
}
