//! Reading an SSD (and the SSV files it references) into [`super::model`]: the structure
//! pass, deserialization, and the conversion that parses values and resolves sources, each
//! problem an error naming the element.

use std::collections::HashSet;
use std::path::Path;

use model_description::{parse_double, BaseUnit, Position};
use serde::de::DeserializeOwned;

use super::error::{Result, SspError};
use super::model::{
    BindingSource, Component, Connection, Connector, ConnectorKind, ConnectorRef, ConnectorType,
    Enumeration, Parameter, ParameterBinding, ParameterSet, ParameterValue, System,
    SystemStructure, Unit,
};
use super::package::Base;
use super::scan::{scan, Document, ILCOSIM_ANNOTATION};
use super::xml;

/// MIME type of FMU components (the default of `Component/@type`).
const FMU_TYPE: &str = "application/x-fmu-sharedlibrary";
/// MIME type of SSV parameter sets (the default of `ParameterBinding/@type`).
const SSV_TYPE: &str = "application/x-ssp-parameter-set";

/// Reads the `.ssd` at `file`, resolving sources against `base`; warnings are appended.
pub(crate) fn read_ssd(
    file: &Path,
    base: &Base,
    warnings: &mut Vec<String>,
) -> Result<SystemStructure> {
    let text = read_text(file)?;
    warnings.extend(scan(&text, file, Document::Ssd)?);
    let ssd: xml::Ssd = deserialize(&text, file)?;
    let reader = Reader {
        file,
        base,
        warnings,
    };
    reader.structure(ssd)
}

/// The file's content as UTF-8 text, checked to be well-formed XML 1.0
/// ([`model_description::check_well_formed`]).
fn read_text(file: &Path) -> Result<String> {
    let bytes =
        atomic_write::read_capped(file, atomic_write::MAX_INPUT_FILE_BYTES).map_err(|source| {
            SspError::Io {
                path: file.to_owned(),
                source,
            }
        })?;
    let text = String::from_utf8(bytes).map_err(|e| {
        let valid = e.utf8_error().valid_up_to();
        let text = String::from_utf8_lossy(&e.as_bytes()[..valid]).into_owned();
        SspError::Syntax {
            file: file.to_owned(),
            position: Position::of_offset(&text, valid),
            reason: "the file is not valid UTF-8".to_owned(),
        }
    })?;
    let body = text.strip_prefix('\u{feff}').unwrap_or(&text);
    model_description::check_well_formed(body).map_err(|e| SspError::Syntax {
        file: file.to_owned(),
        position: e.position,
        reason: e.message,
    })?;
    Ok(text)
}

fn deserialize<T: DeserializeOwned>(text: &str, file: &Path) -> Result<T> {
    quick_xml::de::from_str(text).map_err(|e| SspError::Invalid {
        file: file.to_owned(),
        message: format!("cannot read the document: {e}"),
    })
}

/// The conversion of one SSD.
struct Reader<'a> {
    file: &'a Path,
    base: &'a Base,
    warnings: &'a mut Vec<String>,
}

impl Reader<'_> {
    fn invalid(&self, message: String) -> SspError {
        SspError::Invalid {
            file: self.file.to_owned(),
            message,
        }
    }

    fn structure(mut self, ssd: xml::Ssd) -> Result<SystemStructure> {
        check_version(&ssd.version, "SystemStructureDescription", self.file)?;
        let system = ssd
            .system
            .ok_or_else(|| self.invalid("the SystemStructureDescription has no System".into()))?;
        let experiment = ssd.default_experiment;
        let time = |value: Option<String>, attribute: &str| -> Result<Option<f64>> {
            value
                .map(|v| {
                    parse_double(&v).ok_or_else(|| {
                        self.invalid(format!(
                            "DefaultExperiment {attribute} '{v}' is not a number"
                        ))
                    })
                })
                .transpose()
        };
        let (start_time, stop_time) = match experiment {
            Some(e) => (
                time(e.start_time, "startTime")?,
                time(e.stop_time, "stopTime")?,
            ),
            None => (None, None),
        };
        Ok(SystemStructure {
            file: self.file.to_owned(),
            name: ssd.name,
            version: ssd.version,
            units: units(ssd.units, self.file)?,
            enumerations: enumerations(ssd.enumerations, self.file)?,
            start_time,
            stop_time,
            system: self.system(system)?,
        })
    }

    fn system(&mut self, system: xml::System) -> Result<System> {
        let context = format!("System '{}'", system.name);
        let connectors = self.connectors(system.connectors, &context)?;
        let mut components = Vec::new();
        let mut names = HashSet::new();
        for component in system.elements.map(|e| e.components).unwrap_or_default() {
            if !names.insert(component.name.clone()) {
                return Err(self.invalid(format!(
                    "{context} has two elements named '{}'",
                    component.name
                )));
            }
            components.push(self.component(component)?);
        }
        let connections = system
            .connections
            .map(|c| c.list)
            .unwrap_or_default()
            .into_iter()
            .map(|c| self.connection(c, &context))
            .collect::<Result<Vec<_>>>()?;
        Ok(System {
            bindings: self.bindings(system.bindings, &context)?,
            name: system.name,
            connectors,
            components,
            connections,
        })
    }

    fn component(&mut self, component: xml::Component) -> Result<Component> {
        let context = format!("Component '{}'", component.name);
        match component.mime_type.as_deref() {
            None | Some(FMU_TYPE) => {}
            Some(t @ ("application/x-ssp-definition" | "application/x-ssp-package")) => {
                return Err(self.invalid(format!(
                    "{context} has type '{t}': components that are SSDs or SSPs (nested \
                     systems) are not supported, only FMUs ({FMU_TYPE})"
                )))
            }
            Some(other) => {
                return Err(self.invalid(format!(
                    "{context} has unknown type '{other}' (expected {FMU_TYPE})"
                )))
            }
        }
        match component.implementation.as_deref() {
            None | Some("any" | "CoSimulation") => {}
            Some("ModelExchange") => {
                return Err(self.invalid(format!(
                    "{context} asks for implementation 'ModelExchange': only Co-Simulation \
                     FMUs are supported"
                )))
            }
            Some(other) => {
                return Err(self.invalid(format!(
                    "{context} has implementation '{other}' (expected any, CoSimulation or \
                     ModelExchange)"
                )))
            }
        }
        let path = self.base.resolve(&component.source).map_err(|reason| {
            self.invalid(format!("{context}: source '{}' {reason}", component.source))
        })?;
        let mut step_size = None;
        for annotation in component.annotations.map(|a| a.list).unwrap_or_default() {
            if annotation.ty != ILCOSIM_ANNOTATION {
                continue;
            }
            if let Some(step) = annotation.component_step {
                let value = parse_double(&step.step_size)
                    .filter(|h| h.is_finite() && *h > 0.0)
                    .ok_or_else(|| {
                        self.invalid(format!(
                            "{context}: ComponentStep stepSize '{}' is not a positive number",
                            step.step_size
                        ))
                    })?;
                step_size = Some(value);
            }
        }
        Ok(Component {
            connectors: self.connectors(component.connectors, &context)?,
            bindings: self.bindings(component.bindings, &context)?,
            name: component.name,
            source: component.source,
            path,
            step_size,
        })
    }

    fn connectors(
        &self,
        connectors: Option<xml::Connectors>,
        context: &str,
    ) -> Result<Vec<Connector>> {
        let mut names = HashSet::new();
        let mut out = Vec::new();
        for c in connectors.map(|c| c.list).unwrap_or_default() {
            let here = format!("Connector '{}' of {context}", c.name);
            if !names.insert(c.name.clone()) {
                return Err(
                    self.invalid(format!("{context} has two connectors named '{}'", c.name))
                );
            }
            let kind = match c.kind.as_str() {
                "input" => ConnectorKind::Input,
                "output" => ConnectorKind::Output,
                "parameter" => ConnectorKind::Parameter,
                "calculatedParameter" => ConnectorKind::CalculatedParameter,
                "inout" => {
                    return Err(self.invalid(format!(
                        "{here} has kind 'inout', which SSP 1.0 allows only on \
                         SignalDictionaryReferences (not supported)"
                    )))
                }
                other => {
                    return Err(self.invalid(format!(
                        "{here} has kind '{other}' (expected input, output, parameter or \
                         calculatedParameter)"
                    )))
                }
            };
            let mut types = Vec::new();
            if let Some(real) = c.real {
                types.push(ConnectorType::Real { unit: real.unit });
            }
            if c.integer.is_some() {
                types.push(ConnectorType::Integer);
            }
            if c.boolean.is_some() {
                types.push(ConnectorType::Boolean);
            }
            if c.string.is_some() {
                types.push(ConnectorType::String);
            }
            if let Some(e) = c.enumeration {
                types.push(ConnectorType::Enumeration { name: e.name });
            }
            if types.len() > 1 {
                let names: Vec<&str> = types.iter().map(ConnectorType::name).collect();
                return Err(self.invalid(format!(
                    "{here} has more than one type ({})",
                    names.join(", ")
                )));
            }
            out.push(Connector {
                name: c.name,
                kind,
                ty: types.pop(),
            });
        }
        Ok(out)
    }

    fn connection(&self, c: xml::Connection, context: &str) -> Result<Connection> {
        let start = ConnectorRef {
            element: c.start_element.filter(|e| !e.is_empty()),
            connector: c.start_connector,
        };
        let end = ConnectorRef {
            element: c.end_element.filter(|e| !e.is_empty()),
            connector: c.end_connector,
        };
        let suppress_unit_conversion = match c.suppress_unit_conversion.as_deref() {
            None => false,
            Some(text) => parse_boolean(text).ok_or_else(|| {
                self.invalid(format!(
                    "Connection {start} -> {end} in {context}: suppressUnitConversion \
                     '{text}' is not a boolean"
                ))
            })?,
        };
        Ok(Connection {
            start,
            end,
            suppress_unit_conversion,
        })
    }

    fn bindings(
        &mut self,
        bindings: Option<xml::ParameterBindings>,
        context: &str,
    ) -> Result<Vec<ParameterBinding>> {
        let mut out = Vec::new();
        for (i, b) in bindings
            .map(|b| b.list)
            .unwrap_or_default()
            .into_iter()
            .enumerate()
        {
            let here = format!("ParameterBinding {} of {context}", i + 1);
            if let Some(t) = b.mime_type.as_deref().filter(|t| *t != SSV_TYPE) {
                return Err(self.invalid(format!(
                    "{here} has type '{t}': only SSV parameter sets ({SSV_TYPE}) are supported"
                )));
            }
            match b.source_base.as_deref() {
                None | Some("SSD") => {}
                Some("component") => {
                    return Err(self.invalid(format!(
                        "{here} has sourceBase 'component': sources inside the component's \
                         FMU are not supported"
                    )))
                }
                Some(other) => {
                    return Err(self.invalid(format!(
                        "{here} has sourceBase '{other}' (expected SSD or component)"
                    )))
                }
            }
            let inline = b.values.and_then(|v| v.set);
            let (source, set) = match (b.source, inline) {
                (Some(_), Some(_)) => {
                    return Err(self.invalid(format!(
                        "{here} has both a source and inline ParameterValues (the standard \
                         allows one)"
                    )))
                }
                (None, None) => {
                    return Err(self.invalid(format!(
                        "{here} has neither a source nor an inline ssv:ParameterSet"
                    )))
                }
                (None, Some(set)) => (BindingSource::Inline, parameter_set(set, self.file, &here)?),
                (Some(source), None) => {
                    let path = self.base.resolve(&source).map_err(|reason| {
                        self.invalid(format!("{here}: source '{source}' {reason}"))
                    })?;
                    let set = read_ssv(&path, self.warnings)?;
                    (BindingSource::File(path), set)
                }
            };
            out.push(ParameterBinding {
                prefix: b.prefix.unwrap_or_default(),
                source,
                set,
            });
        }
        Ok(out)
    }
}

/// Reads a `.ssv` parameter set file; warnings are appended.
fn read_ssv(file: &Path, warnings: &mut Vec<String>) -> Result<ParameterSet> {
    let text = read_text(file)?;
    warnings.extend(scan(&text, file, Document::Ssv)?);
    let set: xml::ParameterSet = deserialize(&text, file)?;
    parameter_set(set, file, "the parameter set file")
}

/// Converts a parameter set found in `file` (`context` says where, for messages).
fn parameter_set(set: xml::ParameterSet, file: &Path, context: &str) -> Result<ParameterSet> {
    check_version(&set.version, &format!("ParameterSet '{}'", set.name), file)?;
    let invalid = |message: String| SspError::Invalid {
        file: file.to_owned(),
        message,
    };
    let mut parameters = Vec::new();
    for p in set.parameters.map(|p| p.list).unwrap_or_default() {
        let here = format!(
            "Parameter '{}' of ParameterSet '{}' ({context})",
            p.name, set.name
        );
        let mut values = Vec::new();
        if let Some(real) = p.real {
            let value = parse_double(&real.value).ok_or_else(|| {
                invalid(format!(
                    "{here}: Real value '{}' is not a number",
                    real.value
                ))
            })?;
            values.push(ParameterValue::Real {
                value,
                unit: real.unit,
            });
        }
        if let Some(v) = p.integer {
            let value = v.value.trim().parse::<i32>().map_err(|_| {
                invalid(format!(
                    "{here}: Integer value '{}' is not a 32-bit integer",
                    v.value
                ))
            })?;
            values.push(ParameterValue::Integer(value));
        }
        if let Some(v) = p.boolean {
            let value = parse_boolean(&v.value).ok_or_else(|| {
                invalid(format!(
                    "{here}: Boolean value '{}' is not true, false, 1 or 0",
                    v.value
                ))
            })?;
            values.push(ParameterValue::Boolean(value));
        }
        if let Some(v) = p.string {
            values.push(ParameterValue::String(v.value));
        }
        if let Some(v) = p.enumeration {
            values.push(ParameterValue::Enumeration(v.value.trim().to_owned()));
        }
        let value = match values.len() {
            1 => values.remove(0),
            0 => return Err(invalid(format!("{here} has no value element"))),
            _ => return Err(invalid(format!("{here} has more than one value element"))),
        };
        parameters.push(Parameter {
            name: p.name,
            value,
        });
    }
    Ok(ParameterSet {
        units: units(set.units, file)?,
        name: set.name,
        parameters,
    })
}

/// Checks an SSP `version` attribute: `1.<digits>` with an optional `-suffix`.
fn check_version(version: &str, element: &str, file: &Path) -> Result<()> {
    let rest = version.strip_prefix("1.").unwrap_or("");
    let digits = rest.split('-').next().unwrap_or("");
    if !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()) {
        Ok(())
    } else {
        Err(SspError::Invalid {
            file: file.to_owned(),
            message: format!("{element} has version '{version}'; only SSP 1.x is supported"),
        })
    }
}

/// An `xs:boolean`.
fn parse_boolean(text: &str) -> Option<bool> {
    match text.trim() {
        "true" | "1" => Some(true),
        "false" | "0" => Some(false),
        _ => None,
    }
}

fn units(units: Option<xml::Units>, file: &Path) -> Result<Vec<Unit>> {
    let invalid = |message: String| SspError::Invalid {
        file: file.to_owned(),
        message,
    };
    let mut out = Vec::new();
    for unit in units.map(|u| u.list).unwrap_or_default() {
        let Some(b) = unit.base else {
            return Err(invalid(format!("Unit '{}' has no BaseUnit", unit.name)));
        };
        let exponent = |value: Option<String>, name: &str| -> Result<i32> {
            value.map_or(Ok(0), |v| {
                v.trim().parse().map_err(|_| {
                    invalid(format!(
                        "Unit '{}': BaseUnit {name} '{v}' is not an integer",
                        unit.name
                    ))
                })
            })
        };
        let real = |value: Option<String>, name: &str, default: f64| -> Result<f64> {
            value.map_or(Ok(default), |v| {
                parse_double(&v).filter(|x| x.is_finite()).ok_or_else(|| {
                    invalid(format!(
                        "Unit '{}': BaseUnit {name} '{v}' is not a finite number",
                        unit.name
                    ))
                })
            })
        };
        let base = BaseUnit {
            kg: exponent(b.kg, "kg")?,
            m: exponent(b.m, "m")?,
            s: exponent(b.s, "s")?,
            a: exponent(b.a, "A")?,
            k: exponent(b.k, "K")?,
            mol: exponent(b.mol, "mol")?,
            cd: exponent(b.cd, "cd")?,
            rad: exponent(b.rad, "rad")?,
            factor: real(b.factor, "factor", 1.0)?,
            offset: real(b.offset, "offset", 0.0)?,
        };
        if base.factor == 0.0 {
            return Err(invalid(format!(
                "Unit '{}': BaseUnit factor is 0",
                unit.name
            )));
        }
        out.push(Unit {
            name: unit.name,
            base,
        });
    }
    Ok(out)
}

fn enumerations(enumerations: Option<xml::Enumerations>, file: &Path) -> Result<Vec<Enumeration>> {
    enumerations
        .map(|e| e.list)
        .unwrap_or_default()
        .into_iter()
        .map(|e| {
            let items = e
                .items
                .into_iter()
                .map(|item| {
                    let value =
                        item.value
                            .trim()
                            .parse::<i32>()
                            .map_err(|_| SspError::Invalid {
                                file: file.to_owned(),
                                message: format!(
                                    "Item '{}' of Enumeration '{}': value '{}' is not an integer",
                                    item.name, e.name, item.value
                                ),
                            })?;
                    Ok((item.name, value))
                })
                .collect::<Result<Vec<_>>>()?;
            Ok(Enumeration {
                name: e.name,
                items,
            })
        })
        .collect()
}
