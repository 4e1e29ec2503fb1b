//! [`MixedRefs`]: named variables of the numeric FMI base types (Real, Integer/Enumeration,
//! Boolean) read and written as one `f64` slice, as a [`super::Slave`] takes them. An
//! Integer is held exactly (every `i32` is an `f64`), a Boolean as 0 or 1.

use fmi_import::{Fmu, ImportError, Instance, ValueType, VariableRefs};

/// One base type's references and the slots of the `f64` slice they fill.
struct Group<T> {
    refs: VariableRefs,
    slots: Vec<usize>,
    names: Vec<String>,
    buffer: Vec<T>,
}

impl<T: Default + Clone> Group<T> {
    fn new(
        fmu: &Fmu,
        value_type: ValueType,
        members: Vec<(usize, &str)>,
    ) -> Result<Self, ImportError> {
        let names: Vec<&str> = members.iter().map(|&(_, name)| name).collect();
        Ok(Self {
            refs: fmu.refs(value_type, &names)?,
            slots: members.iter().map(|&(slot, _)| slot).collect(),
            names: names.into_iter().map(str::to_owned).collect(),
            buffer: vec![T::default(); members.len()],
        })
    }
}

/// Variables of mixed numeric base types, resolved once, read into and written from `f64`s
/// in the order they were named. Only the Real ones when all are Real (no copies then).
pub struct MixedRefs {
    len: usize,
    real: Group<f64>,
    integer: Group<i32>,
    boolean: Group<bool>,
    /// All variables are Real and in order: `real` reads and writes the slice directly.
    all_real: bool,
}

/// The FMI base type of each of `names` (Enumeration counts as Integer); an error names an
/// unknown variable or a String, which has no number to record or set.
pub fn value_types(fmu: &Fmu, names: &[String]) -> Result<Vec<ValueType>, ImportError> {
    names
        .iter()
        .map(|name| {
            let variable = fmu.variable(name)?;
            match ValueType::of(variable.kind()) {
                ValueType::String => Err(ImportError::TypeMismatch {
                    variable: name.clone(),
                    actual: variable.kind(),
                    requested: model_description::VariableKind::Real,
                }),
                numeric => Ok(numeric),
            }
        })
        .collect()
}

impl MixedRefs {
    /// Resolves `names` (Real, Integer, Enumeration or Boolean variables of `fmu`).
    pub fn new(fmu: &Fmu, names: &[String]) -> Result<Self, ImportError> {
        let types = value_types(fmu, names)?;
        let members = |wanted: ValueType| -> Vec<(usize, &str)> {
            types
                .iter()
                .zip(names)
                .enumerate()
                .filter(|(_, (t, _))| **t == wanted)
                .map(|(slot, (_, name))| (slot, name.as_str()))
                .collect()
        };
        let real = Group::new(fmu, ValueType::Real, members(ValueType::Real))?;
        Ok(Self {
            len: names.len(),
            all_real: real.slots.len() == names.len(),
            real,
            integer: Group::new(fmu, ValueType::Integer, members(ValueType::Integer))?,
            boolean: Group::new(fmu, ValueType::Boolean, members(ValueType::Boolean))?,
        })
    }

    /// The number of variables.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True if there are none.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Reads every variable into `values` (length [`Self::len`]). A Real the FMU does not
    /// write (it returns fmi2OK from fmi2GetReal all the same) reads as NaN, not as what
    /// `values` held before, whichever process and buffer the read is for.
    pub fn get(&mut self, instance: &mut Instance, values: &mut [f64]) -> Result<(), ImportError> {
        if self.all_real {
            values.fill(f64::NAN);
            return instance.get_reals(&self.real.refs, values);
        }
        if !self.real.slots.is_empty() {
            self.real.buffer.fill(f64::NAN);
            instance.get_reals(&self.real.refs, &mut self.real.buffer)?;
            for (&slot, &v) in self.real.slots.iter().zip(&self.real.buffer) {
                values[slot] = v;
            }
        }
        if !self.integer.slots.is_empty() {
            instance.get_integers(&self.integer.refs, &mut self.integer.buffer)?;
            for (&slot, &v) in self.integer.slots.iter().zip(&self.integer.buffer) {
                values[slot] = f64::from(v);
            }
        }
        if !self.boolean.slots.is_empty() {
            instance.get_booleans(&self.boolean.refs, &mut self.boolean.buffer)?;
            for (&slot, &v) in self.boolean.slots.iter().zip(&self.boolean.buffer) {
                values[slot] = if v { 1.0 } else { 0.0 };
            }
        }
        Ok(())
    }

    /// Sets every variable from `values` (length [`Self::len`]): an Integer must be a whole
    /// number within the 32-bit range and a Boolean 0 or 1, else the error names the variable
    /// and the value, and nothing is set.
    pub fn set(&mut self, instance: &mut Instance, values: &[f64]) -> Result<(), ImportError> {
        if self.all_real {
            return instance.set_reals(&self.real.refs, values);
        }
        let invalid = |name: &str, value: f64, reason: &str| ImportError::InvalidValue {
            variable: name.to_owned(),
            value: value.to_string(),
            reason: reason.to_owned(),
        };
        for ((&slot, name), out) in self
            .integer
            .slots
            .iter()
            .zip(&self.integer.names)
            .zip(&mut self.integer.buffer)
        {
            let v = values[slot];
            if v.fract() != 0.0 || !(f64::from(i32::MIN)..=f64::from(i32::MAX)).contains(&v) {
                return Err(invalid(
                    name,
                    v,
                    "an Integer takes a whole number of 32 bits",
                ));
            }
            *out = v as i32;
        }
        for ((&slot, name), out) in self
            .boolean
            .slots
            .iter()
            .zip(&self.boolean.names)
            .zip(&mut self.boolean.buffer)
        {
            let v = values[slot];
            if v != 0.0 && v != 1.0 {
                return Err(invalid(name, v, "a Boolean takes 0 (false) or 1 (true)"));
            }
            *out = v == 1.0;
        }
        for (&slot, out) in self.real.slots.iter().zip(&mut self.real.buffer) {
            *out = values[slot];
        }
        if !self.real.slots.is_empty() {
            instance.set_reals(&self.real.refs, &self.real.buffer)?;
        }
        if !self.integer.slots.is_empty() {
            instance.set_integers(&self.integer.refs, &self.integer.buffer)?;
        }
        if !self.boolean.slots.is_empty() {
            instance.set_booleans(&self.boolean.refs, &self.boolean.buffer)?;
        }
        Ok(())
    }
}
