//! Unit compatibility of connected Reals and of parameter values, and the linear conversion
//! between units of the same quantity (FMI 2.0 and SSP 1.0: value in base units =
//! factor · value + offset).

use crate::{BaseUnit, ModelDescription, ScalarVariable, SimpleTypeKind, VariableType};

/// `target = scale · source + shift`, from one unit to another of the same quantity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conversion {
    /// The ratio of the two units' factors.
    pub scale: f64,
    /// The offset difference in target units.
    pub shift: f64,
}

impl Conversion {
    /// The converted value.
    pub fn apply(self, value: f64) -> f64 {
        self.scale * value + self.shift
    }
}

/// A unit as one side knows it: its name and, if available, its definition.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitRef {
    /// The unit's name.
    pub name: String,
    /// Its definition in base units, where the side knows one.
    pub base: Option<BaseUnit>,
}

impl UnitRef {
    /// The name, with the quantity the definition gives it.
    pub fn describe(&self) -> String {
        match &self.base {
            Some(base) => format!("'{}' ({})", self.name, dimension(base)),
            None => format!("'{}'", self.name),
        }
    }
}

/// The conversion from `from` to `to`: `None` when values pass unchanged (same name, or the
/// same definition), an error naming both units when they measure different quantities or
/// cannot be compared.
pub fn conversion(from: &UnitRef, to: &UnitRef) -> Result<Option<Conversion>, String> {
    if from.name == to.name {
        return Ok(None);
    }
    let (Some(a), Some(b)) = (&from.base, &to.base) else {
        let missing = if from.base.is_none() {
            &from.name
        } else {
            &to.name
        };
        return Err(format!(
            "{} and {} cannot be compared: unit '{missing}' has no definition",
            from.describe(),
            to.describe()
        ));
    };
    if exponents(a) != exponents(b) {
        return Err(format!(
            "{} and {} measure different quantities",
            from.describe(),
            to.describe()
        ));
    }
    if a.factor == b.factor && a.offset == b.offset {
        return Ok(None);
    }
    Ok(Some(Conversion {
        scale: a.factor / b.factor,
        shift: (a.offset - b.offset) / b.factor,
    }))
}

fn exponents(b: &BaseUnit) -> [i32; 8] {
    [b.kg, b.m, b.s, b.a, b.k, b.mol, b.cd, b.rad]
}

/// The base-unit product, e.g. `kg·m^2·s^-2`, with factor and offset when not 1 and 0.
fn dimension(b: &BaseUnit) -> String {
    let names = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];
    let mut parts: Vec<String> = names
        .iter()
        .zip(exponents(b))
        .filter(|(_, e)| *e != 0)
        .map(|(n, e)| {
            if e == 1 {
                (*n).to_owned()
            } else {
                format!("{n}^{e}")
            }
        })
        .collect();
    if parts.is_empty() {
        parts.push("1".to_owned());
    }
    let mut text = parts.join("·");
    if b.factor != 1.0 {
        text = format!("{} {text}", b.factor);
    }
    if b.offset != 0.0 {
        text.push_str(&format!(" + {}", b.offset));
    }
    text
}

/// The unit of an FMU Real variable (its own, else its declared type's) with the FMU's
/// definition of it, or `None` for variables without a unit and non-Reals.
pub fn variable_unit(md: &ModelDescription, variable: &ScalarVariable) -> Option<UnitRef> {
    let VariableType::Real(real) = &variable.ty else {
        return None;
    };
    let name = real.unit.clone().or_else(|| {
        let declared = md.simple_type(real.declared_type.as_deref()?)?;
        match &declared.ty {
            SimpleTypeKind::Real(t) => t.unit.clone(),
            _ => None,
        }
    })?;
    Some(UnitRef {
        base: md.unit(&name).and_then(|u| u.base_unit.clone()),
        name,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit(name: &str, m: i32, s: i32, factor: f64, offset: f64) -> UnitRef {
        UnitRef {
            name: name.to_owned(),
            base: Some(BaseUnit {
                m,
                s,
                factor,
                offset,
                ..BaseUnit::default()
            }),
        }
    }

    #[test]
    fn same_quantity_converts_linearly_and_identity_is_exact() {
        let mm = unit("mm", 1, 0, 1e-3, 0.0);
        let m = unit("m", 1, 0, 1.0, 0.0);
        let c = conversion(&mm, &m).unwrap().unwrap();
        assert_eq!(c.apply(1500.0), 1.5);
        assert_eq!(
            conversion(&m, &unit("metre", 1, 0, 1.0, 0.0)).unwrap(),
            None
        );
        assert_eq!(conversion(&m, &m).unwrap(), None);
        // degC -> K: K = degC + 273.15; degF -> K: K = 5/9 degF + 459.67 · 5/9.
        let k = UnitRef {
            name: "K".into(),
            base: Some(BaseUnit {
                k: 1,
                ..BaseUnit::default()
            }),
        };
        let degc = UnitRef {
            name: "degC".into(),
            base: Some(BaseUnit {
                k: 1,
                offset: 273.15,
                ..BaseUnit::default()
            }),
        };
        let degf = UnitRef {
            name: "degF".into(),
            base: Some(BaseUnit {
                k: 1,
                factor: 5.0 / 9.0,
                offset: 459.67 * 5.0 / 9.0,
                ..BaseUnit::default()
            }),
        };
        assert_eq!(conversion(&degc, &k).unwrap().unwrap().apply(100.0), 373.15);
        let f_to_c = conversion(&degf, &degc).unwrap().unwrap();
        assert!((f_to_c.apply(212.0) - 100.0).abs() < 1e-12);
        assert!((f_to_c.apply(32.0)).abs() < 1e-12);
    }

    #[test]
    fn different_quantities_and_missing_definitions_are_named() {
        let err =
            conversion(&unit("m/s", 1, -1, 1.0, 0.0), &unit("m", 1, 0, 1.0, 0.0)).unwrap_err();
        assert!(
            err.contains("'m/s' (m·s^-1) and 'm' (m) measure different quantities"),
            "{err}"
        );
        let bare = UnitRef {
            name: "furlong".into(),
            base: None,
        };
        let err = conversion(&bare, &unit("m", 1, 0, 1.0, 0.0)).unwrap_err();
        assert!(err.contains("unit 'furlong' has no definition"), "{err}");
    }
}
