//! Reading and writing variables by name, and parameter assignments from text.

use super::*;

impl Instance {
    /// A one-variable [`VariableRefs`] for `name`, type-checked against `value_type`.
    fn single(&self, name: &str, value_type: ValueType) -> Result<VariableRefs> {
        self.fmu().refs(value_type, &[name])
    }

    /// The value of the Real variable `name`.
    pub fn get_real(&mut self, name: &str) -> Result<f64> {
        let refs = self.single(name, ValueType::Real)?;
        let mut value = [0.0];
        self.get_reals(&refs, &mut value)?;
        Ok(value[0])
    }

    /// Sets the Real variable `name`.
    pub fn set_real(&mut self, name: &str, value: f64) -> Result<()> {
        let refs = self.single(name, ValueType::Real)?;
        self.set_reals(&refs, &[value])
    }

    /// The value of the Integer or Enumeration variable `name`.
    pub fn get_integer(&mut self, name: &str) -> Result<i32> {
        let refs = self.single(name, ValueType::Integer)?;
        let mut value = [0];
        self.get_integers(&refs, &mut value)?;
        Ok(value[0])
    }

    /// Sets the Integer or Enumeration variable `name`; for an enumeration the value must be
    /// one of its items' values.
    pub fn set_integer(&mut self, name: &str, value: i32) -> Result<()> {
        let refs = self.single(name, ValueType::Integer)?;
        let variable = &self.shared.described.description.model_variables[refs.positions[0]];
        if let VariableType::Enumeration(_) = variable.ty {
            // Reuse the assignment parser's item check (it names the items).
            self.fmu().parse_value(name, &value.to_string())?;
        }
        self.set_integers(&refs, &[value])
    }

    /// The value of the Boolean variable `name`.
    pub fn get_boolean(&mut self, name: &str) -> Result<bool> {
        let refs = self.single(name, ValueType::Boolean)?;
        let mut value = [false];
        self.get_booleans(&refs, &mut value)?;
        Ok(value[0])
    }

    /// Sets the Boolean variable `name`.
    pub fn set_boolean(&mut self, name: &str, value: bool) -> Result<()> {
        let refs = self.single(name, ValueType::Boolean)?;
        self.set_booleans(&refs, &[value])
    }

    /// The value of the String variable `name`.
    pub fn get_string(&mut self, name: &str) -> Result<String> {
        let refs = self.single(name, ValueType::String)?;
        Ok(self.get_strings(&refs)?.remove(0))
    }

    /// Sets the String variable `name`.
    pub fn set_string(&mut self, name: &str, value: &str) -> Result<()> {
        let refs = self.single(name, ValueType::String)?;
        self.set_strings(&refs, &[value])
    }

    /// The value of variable `name`, whatever its type.
    pub fn get(&mut self, name: &str) -> Result<Value> {
        let kind = self.fmu().variable(name)?.kind();
        Ok(match ValueType::of(kind) {
            ValueType::Real => Value::Real(self.get_real(name)?),
            ValueType::Integer => Value::Integer(self.get_integer(name)?),
            ValueType::Boolean => Value::Boolean(self.get_boolean(name)?),
            ValueType::String => Value::String(self.get_string(name)?),
        })
    }

    /// Sets variable `name` to `value`, which must match its type.
    pub fn set(&mut self, name: &str, value: &Value) -> Result<()> {
        match value {
            Value::Real(v) => self.set_real(name, *v),
            Value::Integer(v) => self.set_integer(name, *v),
            Value::Boolean(v) => self.set_boolean(name, *v),
            Value::String(v) => self.set_string(name, v),
        }
    }

    /// Applies a parsed assignment (see [`Fmu::parse_assignment`]).
    pub fn apply(&mut self, assignment: &Assignment) -> Result<()> {
        self.set(&assignment.name, &assignment.value)
    }

    /// Parses and applies `NAME=VALUE` (enumeration items by name or value), e.g.
    /// `"friction=stribeck"`; errors name unknown parameters and items.
    pub fn set_parameter_str(&mut self, text: &str) -> Result<()> {
        let assignment = self.fmu().parse_assignment(text)?;
        self.apply(&assignment)
    }
}
