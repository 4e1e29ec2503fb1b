//! documentation/index.html of the FMU: the model, its variables with units and start
//! values (generated from the variable table), the friction models and the stick-slip
//! handling.

use super::description::{
    self, DEFAULT_START_TIME, DEFAULT_STEP_SIZE, DEFAULT_STOP_TIME, MODEL_IDENTIFIER,
};
use super::model::TwoLinkArm;
use super::variables::{Access, Value, VariableSpec, VARIABLES};
use crate::physics::PlantConfig;
use fmi_export::{Category, Model, TIME_TOLERANCE};
use model_description::format_double;
use std::fmt::Write;

/// Escapes `text` for HTML element content and attribute values.
fn escape(text: &str) -> String {
    text.chars()
        .fold(String::with_capacity(text.len()), |mut out, c| {
            match c {
                '&' => out.push_str("&amp;"),
                '<' => out.push_str("&lt;"),
                '>' => out.push_str("&gt;"),
                '"' => out.push_str("&quot;"),
                _ => out.push(c),
            }
            out
        })
}

fn unit_cell(spec: &VariableSpec) -> String {
    spec.unit.map_or_else(|| "–".to_owned(), |u| escape(u.name))
}

fn start_cell(spec: &VariableSpec, defaults: &PlantConfig) -> String {
    match (spec.access, spec.param_value(defaults)) {
        (Access::Enumeration { ty, .. }, Some(Value::Integer(v))) => ty
            .item(v)
            .map_or_else(|| v.to_string(), |item| format!("{v} ({})", item.name)),
        (_, Some(Value::Real(v))) => format_double(v),
        (_, Some(Value::Boolean(v))) => v.to_string(),
        (_, Some(Value::Integer(v))) => v.to_string(),
        (Access::Input(_), None) => "0".to_owned(),
        _ => "–".to_owned(),
    }
}

fn variable_rows(filter: impl Fn(&VariableSpec) -> bool, defaults: &PlantConfig) -> String {
    let mut rows = String::new();
    for (spec, vr) in VARIABLES.iter().zip(0u32..) {
        if !filter(spec) {
            continue;
        }
        let _ = writeln!(
            rows,
            "<tr><td><code>{}</code></td><td>{vr}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(spec.name),
            spec.base_type().name(),
            unit_cell(spec),
            start_cell(spec, defaults),
            escape(spec.description),
        );
    }
    rows
}

fn enumeration_lists() -> String {
    let mut out = String::new();
    for ty in description::enum_types() {
        let _ = writeln!(
            out,
            "<p><code>{}</code>: {}</p>\n<ul>",
            escape(ty.name),
            escape(ty.description)
        );
        for item in ty.items {
            let _ = writeln!(
                out,
                "<li>{} <code>{}</code>: {}</li>",
                item.value,
                escape(item.name),
                escape(item.description)
            );
        }
        out.push_str("</ul>\n");
    }
    out
}

const TABLE_HEAD: &str = "<tr><th>Name</th><th>Value reference</th><th>Type</th><th>Unit</th>\
                          <th>Start</th><th>Description</th></tr>";

/// The complete documentation page.
pub fn index_html() -> String {
    let defaults = PlantConfig::default();
    let io = variable_rows(|s| !s.is_parameter(), &defaults);
    let params = variable_rows(VariableSpec::is_parameter, &defaults);
    let enums = enumeration_lists();
    let categories: String = Category::all(TwoLinkArm::LOG_CATEGORIES)
        .map(|(_, c)| {
            format!(
                "<li><code>{}</code>: {}</li>\n",
                c.name,
                escape(c.description)
            )
        })
        .collect();
    let guid = description::guid();
    let start = format_double(DEFAULT_START_TIME);
    let stop = format_double(DEFAULT_STOP_TIME);
    let step = format_double(DEFAULT_STEP_SIZE);
    let tolerance = format_double(TIME_TOLERANCE);
    format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{MODEL_IDENTIFIER} – two-link arm with joint friction</title>
<style>
body {{ font-family: sans-serif; max-width: 60em; margin: 2em auto; line-height: 1.4; }}
table {{ border-collapse: collapse; }}
td, th {{ border: 1px solid #aaa; padding: 0.2em 0.5em; text-align: left; vertical-align: top; }}
code {{ background: #f3f3f3; }}
</style>
</head>
<body>
<h1>{MODEL_IDENTIFIER}</h1>
<p>FMI 2.0 Co-Simulation FMU (GUID <code>{guid}</code>) of a planar two-link robot arm with
point masses <code>m1</code>, <code>m2</code> at the tips of links of length <code>l1</code>,
<code>l2</code>, gravity <code>g</code> acting in the plane of motion, and friction at both
joints. The inputs are the joint torques, the outputs the joint angles, velocities and friction
torques. The equations of motion are M(q) q̈ + C(q, q̇) q̇ + G(q) + τ_f = τ, where τ_f is the
friction torque (positive for positive velocity: it acts against the motion).</p>

<h2>Simulation</h2>
<p>Default experiment: start {start} s, stop {stop} s, communication step {step} s. The step
size may vary from step to step. Within a communication step the input torques are held
constant (no input interpolation) and the plant is integrated with an adaptive internal
integrator controlled by <code>solver.rtol</code>, <code>solver.atol</code> and
<code>solver.max_step</code>; a tolerance passed to <code>fmi2SetupExperiment</code> sets
<code>solver.rtol</code>. For the static friction models <code>solver.method</code> picks the
Runge-Kutta pair: <code>dopri5</code> (default; six evaluations per step, one step per
communication step of 1 ms at the default tolerance) or <code>dop853</code> (eleven per step,
longer steps: fewer evaluations for long communication steps at tight tolerances); both
control the local error to the same tolerances. LuGre friction always uses a Rosenbrock
method. <code>fmi2DoStep</code> requires <code>currentCommunicationPoint</code>
to equal the instance time within {tolerance} · max(1, |t|) and a positive step size. The FMU
state can be saved, restored and serialized; restoring a state and stepping again reproduces
the outputs bit for bit.</p>

<h2>Inputs and outputs</h2>
<table>
{TABLE_HEAD}
{io}</table>
<p>Outputs <code>q</code> and <code>dq</code> do not depend on the inputs at the same instant;
<code>tau_f</code> does (for a stuck joint it is the holding torque, which balances the applied
torque).</p>

<h2>Parameters</h2>
<p>All parameters are fixed: they can be set after instantiation and during initialization
mode. They are checked when initialization ends; an invalid value is reported by name.</p>
<table>
{TABLE_HEAD}
{params}</table>
{enums}
<h2>Friction models</h2>
<p>The same model (<code>friction_model</code>) acts on both joints, each joint with its own
parameters <code>joint1.*</code>, <code>joint2.*</code>. v is the joint velocity.</p>
<ul>
<li><b>none</b>: τ_f = 0.</li>
<li><b>coulomb_viscous</b>: τ_f = fv v + fc sgn(v) (the paper's case 1).</li>
<li><b>stribeck</b> (default): τ_f = [α0 + α1 e^(−β1 |v|) + α2 (1 − e^(−β2 |v|))] sgn(v), the
five-parameter model of the paper's eq. (1) (its case 2; the defaults are the paper's
values). The breakaway (stiction) torque is α0 + α1, the level for large velocities α0 + α2. With
<code>asymmetric</code> the <code>*_neg</code> alphas apply for negative velocity.</li>
<li><b>lugre</b>: dynamic friction with one bristle deflection z per joint,
ż = v − σ0 |v| z / g(v), g(v) = fc + (fs − fc) e^(−(v/vs)²), τ_f = σ0 z + σ1 ż + fv v.</li>
</ul>

<h2>Stick-slip handling</h2>
<p>For the static models (Coulomb + viscous, Stribeck) <code>stiction</code> selects how zero
velocity is treated:</p>
<ul>
<li><b>stick_slip</b> (default): a joint at rest sticks — its velocity stays exactly 0 — while
the torque needed to hold it stays within its breakaway torque; its friction output is then
that holding torque, computed from the coupled equations of motion of both joints. When the
holding torque would exceed the breakaway torque the joint breaks away in that direction. The
integrator locates velocity zero crossings and stick/slip transitions inside a communication
step instead of stepping across the discontinuity.</li>
<li><b>map</b>: the plain static map with sgn(0) = 0, as written in the paper.</li>
</ul>
<p>LuGre friction needs no switching: sticking is the bristle dynamics' own behaviour.</p>

<h2>Logging</h2>
<p>Log categories (for <code>fmi2SetDebugLogging</code>):</p>
<ul>
{categories}</ul>
<p>After <code>fmi2Instantiate</code> with <code>loggingOn</code> all categories are logged,
without it only <code>logStatusError</code> and <code>logStatusWarning</code>.
<code>fmi2SetDebugLogging(loggingOn = true)</code> with no categories enables all, with
categories exactly those; <code>loggingOn = false</code> disables all. The reason of a call
that returns fmi2Error or fmi2Fatal (<code>logStatusError</code>) is logged in every case.</p>
</body>
</html>
"#
    )
}
