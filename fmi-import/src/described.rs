//! [`Described`]: a model description with its variables indexed by name and by value
//! reference: the lookups and checks an importer makes before it runs anything, for an opened
//! [`Fmu`](crate::Fmu) and for one only [`inspect`](crate::inspect)ed (whose library is never
//! loaded).

use model_description::{ModelDescription, ScalarVariable};

use super::error::Result;
use super::variables::{
    self, check_type, Assignment, Value, ValueType, VariableIndex, VariableRefs,
};

/// A parsed model description and the index of its variables.
pub struct Described {
    pub(crate) description: ModelDescription,
    pub(crate) index: VariableIndex,
}

impl Described {
    /// Indexes the variables of `description`.
    pub fn new(description: ModelDescription) -> Self {
        Self {
            index: VariableIndex::new(&description),
            description,
        }
    }

    /// The model description.
    pub fn model_description(&self) -> &ModelDescription {
        &self.description
    }

    /// The model description, the index dropped.
    pub fn into_model_description(self) -> ModelDescription {
        self.description
    }

    /// The variable with this name, or an error naming it.
    pub fn variable(&self, name: &str) -> Result<&ScalarVariable> {
        let position = self.index.position(&self.description, name)?;
        Ok(&self.description.model_variables[position])
    }

    /// The variable of base type `value_type` (enumerations are Integer) with this value
    /// reference.
    pub fn variable_by_value_reference(
        &self,
        value_type: ValueType,
        value_reference: u32,
    ) -> Result<&ScalarVariable> {
        let position =
            self.index
                .position_of_reference(&self.description, value_type, value_reference)?;
        Ok(&self.description.model_variables[position])
    }

    /// Resolves variable names of base type `value_type` into [`VariableRefs`] for
    /// allocation-free get/set in the simulation loop. Errors name unknown variables and
    /// variables of another type.
    pub fn refs(&self, value_type: ValueType, names: &[&str]) -> Result<VariableRefs> {
        let positions = names
            .iter()
            .map(|name| {
                let position = self.index.position(&self.description, name)?;
                check_type(&self.description, position, value_type)?;
                Ok(position)
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(self.refs_at(value_type, positions))
    }

    /// Like [`Described::refs`], from value references; errors name references that no
    /// variable of this type has.
    pub fn refs_by_value_reference(
        &self,
        value_type: ValueType,
        value_references: &[u32],
    ) -> Result<VariableRefs> {
        let positions = value_references
            .iter()
            .map(|&vr| {
                self.index
                    .position_of_reference(&self.description, value_type, vr)
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(self.refs_at(value_type, positions))
    }

    /// The [`VariableRefs`] of the variables at `positions`, all of base type `value_type`.
    fn refs_at(&self, value_type: ValueType, positions: Vec<usize>) -> VariableRefs {
        VariableRefs::new(&self.index, &self.description, value_type, positions)
    }

    /// Parses a `NAME=VALUE` assignment of a parameter or input, as given on a command line:
    /// the value is checked against the variable's type and min/max, and enumeration items are
    /// accepted by name or value. Errors name unknown parameters (listing the known ones),
    /// unknown enumeration items (listing the items) and malformed values.
    pub fn parse_assignment(&self, text: &str) -> Result<Assignment> {
        variables::parse_assignment(&self.description, &self.index, text)
    }

    /// Parses `text` as a value of the named variable (see [`Described::parse_assignment`]).
    pub fn parse_value(&self, name: &str, text: &str) -> Result<Value> {
        variables::parse_value(&self.description, self.variable(name)?, text)
    }
}

impl std::fmt::Debug for Described {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Described")
            .field("model", &self.description.model_name)
            .field("variables", &self.description.model_variables.len())
            .finish()
    }
}
