//! Typed `fmi2Get*`/`fmi2Set*` of pre-resolved [`VariableRefs`], without allocation.

use super::*;

impl Instance {
    pub(super) fn check_refs(
        &self,
        function: &'static str,
        refs: &VariableRefs,
        requested: ValueType,
        values: usize,
    ) -> Result<()> {
        if let (true, Some(&position)) = (refs.value_type != requested, refs.positions.first()) {
            let variable = &self.shared.described.description.model_variables[position];
            return Err(ImportError::TypeMismatch {
                variable: variable.name.clone(),
                actual: variable.kind(),
                requested: requested.kind(),
            });
        }
        if refs.len() != values {
            return Err(ImportError::LengthMismatch {
                function,
                references: refs.len(),
                values,
            });
        }
        Ok(())
    }

    fn set_phase(&self, function: &'static str) -> Result<SetPhase> {
        match self.state {
            InstanceState::Instantiated => Ok(SetPhase::Instantiated),
            InstanceState::InitializationMode => Ok(SetPhase::Initialization),
            InstanceState::StepComplete => Ok(SetPhase::Stepping),
            _ => Err(ImportError::WrongState {
                function,
                instance: self.name.clone(),
                state: self.state.name(),
            }),
        }
    }

    #[inline]
    pub(super) fn check_set(
        &self,
        function: &'static str,
        refs: &VariableRefs,
        requested: ValueType,
        values: usize,
    ) -> Result<()> {
        self.check_refs(function, refs, requested, values)?;
        let phase = self.set_phase(function)?;
        match refs.first_unsettable(phase) {
            Some(position) => Err(not_settable(
                &self.shared.described.description,
                position,
                phase,
            )),
            None => Ok(()),
        }
    }

    /// `fmi2GetReal` of `refs` into `values` (same length).
    pub fn get_reals(&mut self, refs: &VariableRefs, values: &mut [f64]) -> Result<()> {
        self.require("fmi2GetReal", READABLE)?;
        self.check_refs("fmi2GetReal", refs, ValueType::Real, values.len())?;
        let vr = refs.value_references();
        self.call("fmi2GetReal", |f, c| unsafe {
            (f.get_real)(c, vr.as_ptr(), vr.len(), values.as_mut_ptr())
        })
    }

    /// `fmi2SetReal` of `refs` to `values` (same length); every variable must be settable in
    /// the current state.
    pub fn set_reals(&mut self, refs: &VariableRefs, values: &[f64]) -> Result<()> {
        self.check_set("fmi2SetReal", refs, ValueType::Real, values.len())?;
        let vr = refs.value_references();
        self.call("fmi2SetReal", |f, c| unsafe {
            (f.set_real)(c, vr.as_ptr(), vr.len(), values.as_ptr())
        })
    }

    /// `fmi2GetInteger` of `refs` (Integer and Enumeration variables) into `values`.
    pub fn get_integers(&mut self, refs: &VariableRefs, values: &mut [i32]) -> Result<()> {
        self.require("fmi2GetInteger", READABLE)?;
        self.check_refs("fmi2GetInteger", refs, ValueType::Integer, values.len())?;
        let vr = refs.value_references();
        self.call("fmi2GetInteger", |f, c| unsafe {
            (f.get_integer)(c, vr.as_ptr(), vr.len(), values.as_mut_ptr())
        })
    }

    /// `fmi2SetInteger` of `refs` (Integer and Enumeration variables) to `values`.
    pub fn set_integers(&mut self, refs: &VariableRefs, values: &[i32]) -> Result<()> {
        self.check_set("fmi2SetInteger", refs, ValueType::Integer, values.len())?;
        let vr = refs.value_references();
        self.call("fmi2SetInteger", |f, c| unsafe {
            (f.set_integer)(c, vr.as_ptr(), vr.len(), values.as_ptr())
        })
    }

    /// `fmi2GetBoolean` of `refs` into `values`.
    pub fn get_booleans(&mut self, refs: &VariableRefs, values: &mut [bool]) -> Result<()> {
        self.require("fmi2GetBoolean", READABLE)?;
        self.check_refs("fmi2GetBoolean", refs, ValueType::Boolean, values.len())?;
        let mut raw = [0 as fmi2::fmi2Boolean; BOOLEAN_CHUNK];
        for (vr, out) in refs
            .value_references()
            .chunks(BOOLEAN_CHUNK)
            .zip(values.chunks_mut(BOOLEAN_CHUNK))
        {
            let raw = &mut raw[..vr.len()];
            self.call("fmi2GetBoolean", |f, c| unsafe {
                (f.get_boolean)(c, vr.as_ptr(), vr.len(), raw.as_mut_ptr())
            })?;
            for (out, raw) in out.iter_mut().zip(raw.iter()) {
                *out = *raw != 0;
            }
        }
        Ok(())
    }

    /// `fmi2SetBoolean` of `refs` to `values`.
    pub fn set_booleans(&mut self, refs: &VariableRefs, values: &[bool]) -> Result<()> {
        self.check_set("fmi2SetBoolean", refs, ValueType::Boolean, values.len())?;
        let mut raw = [0 as fmi2::fmi2Boolean; BOOLEAN_CHUNK];
        for (vr, chunk) in refs
            .value_references()
            .chunks(BOOLEAN_CHUNK)
            .zip(values.chunks(BOOLEAN_CHUNK))
        {
            let raw = &mut raw[..vr.len()];
            for (raw, value) in raw.iter_mut().zip(chunk) {
                *raw = fmi2::fmi2Boolean::from(*value);
            }
            self.call("fmi2SetBoolean", |f, c| unsafe {
                (f.set_boolean)(c, vr.as_ptr(), vr.len(), raw.as_ptr())
            })?;
        }
        Ok(())
    }

    /// `fmi2GetString` of `refs` (the strings are copied).
    pub fn get_strings(&mut self, refs: &VariableRefs) -> Result<Vec<String>> {
        self.require("fmi2GetString", READABLE)?;
        self.check_refs("fmi2GetString", refs, ValueType::String, refs.len())?;
        let vr = refs.value_references();
        let mut raw: Vec<fmi2::fmi2String> = vec![std::ptr::null(); vr.len()];
        self.call("fmi2GetString", |f, c| unsafe {
            (f.get_string)(c, vr.as_ptr(), vr.len(), raw.as_mut_ptr())
        })?;
        raw.into_iter()
            .map(|text| self.copy_string("fmi2GetString", text))
            .collect()
    }

    /// `fmi2SetString` of `refs` to `values`; strings must not contain NUL bytes.
    pub fn set_strings(&mut self, refs: &VariableRefs, values: &[&str]) -> Result<()> {
        self.check_set("fmi2SetString", refs, ValueType::String, values.len())?;
        let owned = values
            .iter()
            .zip(&refs.positions)
            .map(|(value, &position)| {
                CString::new(*value).map_err(|_| ImportError::InvalidValue {
                    variable: self.shared.described.description.model_variables[position]
                        .name
                        .clone(),
                    value: (*value).to_owned(),
                    reason: "a String value cannot contain a NUL byte".to_owned(),
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let pointers: Vec<fmi2::fmi2String> = owned.iter().map(|s| s.as_ptr()).collect();
        let vr = refs.value_references();
        self.call("fmi2SetString", |f, c| unsafe {
            (f.set_string)(c, vr.as_ptr(), vr.len(), pointers.as_ptr())
        })
    }
}

/// How many booleans are converted at a time on the stack.
const BOOLEAN_CHUNK: usize = 64;
