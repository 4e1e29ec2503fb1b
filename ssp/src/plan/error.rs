//! The error type of planning a system: every check names the connection, component,
//! connector or parameter at fault.

use crate::ConnectorKind;

/// Everything that can be wrong with a system structure against its FMUs' model descriptions.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// A connection or connector refers to something that does not exist.
    #[error("{what}: {problem}")]
    Dangling {
        /// The connection (`A.y -> B.u`) or connector concerned.
        what: String,
        /// What is missing, listing what exists.
        problem: String,
    },
    /// A connector does not fit the FMU variable it names (kind, type or unit).
    #[error("connector '{connector}' of component '{component}': {problem}")]
    Connector {
        /// The component.
        component: String,
        /// The connector (and variable) name.
        connector: String,
        /// The mismatch.
        problem: String,
    },
    /// The same connection appears twice (possibly with start and end swapped).
    #[error(
        "duplicate connection {connection} (the same connectors are already connected by {first})"
    )]
    Duplicate {
        /// The repeated connection.
        connection: String,
        /// The first one.
        first: String,
    },
    /// The connection's connector kinds do not make a data flow.
    #[error("connection {connection}: {problem}")]
    Direction {
        /// The connection.
        connection: String,
        /// The kinds found and what is allowed.
        problem: String,
    },
    /// The two ends have different types.
    #[error("connection {connection}: type mismatch, {from} is {from_type} but {to} is {to_type}")]
    Type {
        /// The connection.
        connection: String,
        /// Source end.
        from: String,
        /// Source type.
        from_type: String,
        /// Target end.
        to: String,
        /// Target type.
        to_type: String,
    },
    /// The two ends have incompatible units.
    #[error("connection {connection}: unit mismatch, {problem}")]
    Unit {
        /// The connection.
        connection: String,
        /// The units and why they do not fit.
        problem: String,
    },
    /// An input (or parameter) is the target of more than one connection.
    #[error("{input} is driven twice: by {first} and by {second}")]
    DrivenTwice {
        /// The input.
        input: String,
        /// The first connection driving it.
        first: String,
        /// The second.
        second: String,
    },
    /// Under Gauss-Seidel, outputs depend on themselves within a communication point.
    #[error("algebraic loop through direct feedthrough: {} (Gauss-Seidel cannot order it; use --algorithm jacobi, which delays every connection by one step, or break the loop)", cycle.join(" -> "))]
    AlgebraicLoop {
        /// The cycle, `component.variable` each, the first repeated at the end.
        cycle: Vec<String>,
    },
    /// A parameter value cannot be applied.
    #[error("parameter '{parameter}' from {source_name}: {problem}")]
    Parameter {
        /// The parameter's full name.
        parameter: String,
        /// Where it comes from (the .ssv file or inline set, and the element it binds).
        source_name: String,
        /// Why.
        problem: String,
    },
    /// A connector of the system that feeds a component has no value.
    #[error(
        "system connector '{connector}' ({kind}) of system '{system}' feeds {feeds} but has \
         no value: give it one in the system's ParameterBindings{hint}"
    )]
    Unbound {
        /// The connector's name.
        connector: String,
        /// Its kind (`input` or `parameter`).
        kind: ConnectorKind,
        /// The system's name.
        system: String,
        /// The component variable it feeds and by which connection:
        /// `component.variable by connection from -> to`.
        feeds: String,
        /// For an input connector, how to give it values over time instead; else empty.
        hint: &'static str,
    },
    /// A component's own step does not fit the system step.
    #[error("component '{component}': {problem}")]
    ComponentStep {
        /// The component.
        component: String,
        /// Why.
        problem: String,
    },
    /// A system feature this master does not implement.
    #[error("{what} is not supported: {reason}")]
    Unsupported {
        /// The element or connection.
        what: String,
        /// Why, and what to do instead.
        reason: String,
    },
    /// A system connector given as an external input cannot be one.
    #[error("external input '{connector}' of system '{system}': {problem}")]
    ExternalInput {
        /// The connector (a column of the input CSV).
        connector: String,
        /// The system.
        system: String,
        /// Why, and what the system offers.
        problem: String,
    },
    /// A setting of the run is invalid.
    #[error("{0}")]
    Setting(String),
}
