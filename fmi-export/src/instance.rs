//! One FMU instance: parameters, inputs, time, the model and saved FMU states, with the
//! operations behind the FMI functions. Everything here is safe Rust working on slices; the
//! C boundary (pointers, statuses, locking, logging) is in `ffi` and `registry`.

use super::failure::{CallResult, Failure};
use super::logging::{Category, Record};
use super::machine::State;
use super::snapshot::Snapshot;
use super::variables::{self, Access, BaseType, Value, VariableSpec};
use super::Model;
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Relative tolerance for matching `currentCommunicationPoint` to the instance time: the two
/// match when they differ by at most `TIME_TOLERANCE * max(1, |t|)`.
pub const TIME_TOLERANCE: f64 = 1e-9;

/// The FMI status kinds of `fmi2GetXXXStatus` (`fmi2StatusKind`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StatusKind {
    /// `fmi2DoStepStatus`.
    DoStepStatus,
    /// `fmi2PendingStatus`.
    PendingStatus,
    /// `fmi2LastSuccessfulTime`.
    LastSuccessfulTime,
    /// `fmi2Terminated`.
    Terminated,
}

/// Handles of FMU states are unique across all instances of the process and never reused,
/// so a stale or foreign handle is recognised instead of aliasing another state.
static NEXT_STATE_HANDLE: AtomicUsize = AtomicUsize::new(1);

/// An FMU instance of model `M`.
pub struct Instance<M: Model> {
    state: State,
    config: M::Params,
    inputs: Vec<f64>,
    time: f64,
    stop_time: Option<f64>,
    /// The model: initialized at `fmi2ExitInitializationMode`; before that it answers output
    /// queries from the current parameters and is told when a parameter changes.
    model: M,
    fmu_states: BTreeMap<usize, Snapshot<M>>,
    /// Messages for the logger, collected during a call.
    pub records: Vec<Record>,
}

impl<M: Model> Instance<M> {
    /// A freshly instantiated instance of `model`: parameters at their start values,
    /// inputs 0, time 0.
    pub fn new(model: M) -> Self {
        Self {
            state: State::Instantiated,
            config: model.default_params(),
            inputs: vec![0.0; variables::input_count(M::variables())],
            time: 0.0,
            stop_time: None,
            model,
            fmu_states: BTreeMap::new(),
            records: Vec::new(),
        }
    }

    /// The FMI state.
    pub fn state(&self) -> State {
        self.state
    }

    /// Moves to `state` (used by the call wrapper after failures).
    pub fn set_state(&mut self, state: State) {
        self.state = state;
    }

    /// Logs `message` in the `logCalls` category.
    pub fn log_call(&mut self, message: String) {
        self.records.push(Record::info(Category::CALLS, message));
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> CallResult {
        if !start_time.is_finite() {
            return Err(Failure::error(format!(
                "startTime = {start_time} is not finite"
            )));
        }
        if let Some(stop) = stop_time {
            if !stop.is_finite() || stop < start_time {
                return Err(Failure::error(format!(
                    "stopTime = {stop} must be finite and not before startTime = {start_time}"
                )));
            }
        }
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return Err(Failure::error(format!(
                    "tolerance = {tol} must be positive and finite"
                )));
            }
            M::set_tolerance(&mut self.config, tol);
            self.model.parameters_changed();
        }
        self.time = start_time;
        self.stop_time = stop_time;
        Ok(())
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> CallResult {
        self.state = State::InitializationMode;
        Ok(())
    }

    /// `fmi2ExitInitializationMode`: builds and validates the model from the parameters.
    pub fn exit_initialization_mode(&mut self) -> CallResult {
        self.model
            .initialize(&self.config)
            .map_err(Failure::error)?;
        self.state = State::StepComplete;
        Ok(())
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> CallResult {
        self.state = State::Terminated;
        Ok(())
    }

    /// `fmi2Reset`: back to the state after instantiation (saved FMU states are kept).
    pub fn reset(&mut self) -> CallResult {
        self.model.reset();
        self.state = State::Instantiated;
        self.config = self.model.default_params();
        self.inputs.iter_mut().for_each(|u| *u = 0.0);
        self.time = 0.0;
        self.stop_time = None;
        Ok(())
    }

    /// The variable `vr`, which must be of base type `want` (`None`: String, which no
    /// variable is).
    #[inline]
    fn lookup(
        vr: u32,
        want: Option<BaseType>,
    ) -> CallResult<&'static VariableSpec<M::Params, M::Outputs>> {
        match variables::by_vr(M::variables(), vr) {
            Some(spec) if Some(spec.base_type()) == want => Ok(spec),
            found => Err(Self::lookup_failure(vr, want, found)),
        }
    }

    #[cold]
    #[inline(never)]
    fn lookup_failure(
        vr: u32,
        want: Option<BaseType>,
        found: Option<&VariableSpec<M::Params, M::Outputs>>,
    ) -> Failure {
        let Some(spec) = found else {
            return Failure::error(format!(
                "unknown value reference {vr} (the model has 0..{})",
                M::variables().len() - 1
            ));
        };
        Failure::error(format!(
            "value reference {vr} ({}) is a {} variable, not {}",
            spec.name,
            spec.base_type().name(),
            want.map_or("String", BaseType::name)
        ))
    }

    /// Reads the variables `vrs`, which must all be of base type `want`, calling `put` with
    /// each position and value. Every reference is checked before any value is read, and the
    /// model's outputs are evaluated at most once: with the direct-feedthrough ones only if
    /// one of those is asked for.
    fn get_values(
        &mut self,
        want: BaseType,
        vrs: &[u32],
        mut put: impl FnMut(usize, Value),
    ) -> CallResult {
        let mut outputs_wanted: Option<bool> = None;
        for &vr in vrs {
            if let Access::Output { feedthrough, .. } = Self::lookup(vr, Some(want))?.access {
                outputs_wanted = Some(outputs_wanted == Some(true) || feedthrough);
            }
        }
        let outputs = outputs_wanted
            .map(|feedthrough| {
                let (config, time, inputs) = (&self.config, self.time, &self.inputs);
                self.model.outputs(config, time, inputs, feedthrough)
            })
            .transpose()?;
        let table = M::variables();
        for (i, &vr) in vrs.iter().enumerate() {
            // Checked above: a variable of the table.
            let spec = &table[vr as usize];
            let value = match (&spec.access, &outputs) {
                (Access::Input(j), _) => Value::Real(self.inputs[*j]),
                (Access::Output { get, .. }, Some(o)) => Value::Real(get(o)),
                _ => spec
                    .param_value(&self.config)
                    .ok_or_else(|| Failure::fatal(format!("{} has no value", spec.name)))?,
            };
            put(i, value);
        }
        Ok(())
    }

    /// Writes the variables `vrs` (of base type `want`) with `value(i)`; either all values
    /// are taken or, on a failure, none.
    #[inline]
    fn set_values(
        &mut self,
        want: BaseType,
        vrs: &[u32],
        value: impl Fn(usize) -> Value,
    ) -> CallResult {
        // Everything is checked before anything is written (a failed call changes nothing);
        // parameters go to a copy of the configuration, made only if one is set.
        let mut config = None;
        for (i, &vr) in vrs.iter().enumerate() {
            let spec = Self::lookup(vr, Some(want))?;
            let v = value(i);
            match (&spec.access, v) {
                (Access::Input(_), Value::Real(x)) => {
                    if !x.is_finite() {
                        return Err(Failure::error(format!(
                            "input {} = {x} is not a finite number",
                            spec.name
                        )));
                    }
                }
                (Access::Output { .. }, _) => {
                    return Err(Failure::error(format!(
                        "{} is an output and cannot be set",
                        spec.name
                    )))
                }
                _ if self.state == State::StepComplete => {
                    return Err(Failure::error(format!(
                        "{} is a fixed parameter and cannot be set after initialization",
                        spec.name
                    )))
                }
                _ => {
                    let config = config.get_or_insert_with(|| self.config.clone());
                    spec.set_param_value(config, v).map_err(Failure::error)?;
                }
            }
        }
        let table = M::variables();
        for (i, &vr) in vrs.iter().enumerate() {
            // Checked above: a variable of the table.
            if let (Access::Input(j), Value::Real(x)) = (&table[vr as usize].access, value(i)) {
                self.inputs[*j] = x;
            }
        }
        if let Some(config) = config {
            self.config = config;
            self.model.parameters_changed();
        }
        Ok(())
    }

    /// `fmi2GetReal`.
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> CallResult {
        self.get_values(BaseType::Real, vrs, |i, v| {
            if let Value::Real(x) = v {
                out[i] = x;
            }
        })
    }

    /// `fmi2GetInteger` (enumerations).
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> CallResult {
        self.get_values(BaseType::Integer, vrs, |i, v| {
            if let Value::Integer(x) = v {
                out[i] = x;
            }
        })
    }

    /// `fmi2GetBoolean`, writing fmi2True (1) or fmi2False (0).
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> CallResult {
        self.get_values(BaseType::Boolean, vrs, |i, v| {
            if let Value::Boolean(x) = v {
                out[i] = i32::from(x);
            }
        })
    }

    /// `fmi2SetReal`.
    #[inline]
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> CallResult {
        self.set_values(BaseType::Real, vrs, |i| Value::Real(values[i]))
    }

    /// `fmi2SetInteger` (enumerations).
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> CallResult {
        self.set_values(BaseType::Integer, vrs, |i| Value::Integer(values[i]))
    }

    /// `fmi2SetBoolean`; any non-zero value is true, as in C.
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> CallResult {
        self.set_values(BaseType::Boolean, vrs, |i| Value::Boolean(values[i] != 0))
    }

    /// `fmi2GetString`/`fmi2SetString`: the model has no String variables, so any value
    /// reference is an error.
    pub fn string_access(&mut self, vrs: &[u32]) -> CallResult {
        match vrs.first() {
            None => Ok(()),
            Some(&vr) => Self::lookup(vr, None).map(|_| ()),
        }
    }

    /// `fmi2DoStep`.
    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64) -> CallResult {
        if !t.is_finite() {
            return Err(Failure::error(format!(
                "currentCommunicationPoint = {t} is not finite"
            )));
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(Failure::error(format!(
                "communicationStepSize = {h} must be positive and finite"
            )));
        }
        let tol = TIME_TOLERANCE * self.time.abs().max(1.0);
        if (t - self.time).abs() > tol {
            return Err(Failure::error(format!(
                "currentCommunicationPoint = {t} does not match the instance time {} \
                 (tolerance {tol:e})",
                self.time
            )));
        }
        let end = t + h;
        if let Some(stop) = self.stop_time {
            if end > stop + TIME_TOLERANCE * stop.abs().max(1.0) {
                return Err(Failure::error(format!(
                    "step to t = {end} goes past stopTime = {stop} of fmi2SetupExperiment"
                )));
            }
        }
        self.model
            .do_step(t, h, &self.inputs, &mut self.records)
            .map_err(|f| Failure {
                message: format!("step from t = {t} over h = {h} failed: {}", f.message),
                ..f
            })?;
        self.time = end;
        Ok(())
    }

    /// `fmi2GetStatus`: only `fmi2DoStepStatus` is meaningful, after fmi2Pending, which this
    /// FMU never returns.
    pub fn get_status(&self, kind: StatusKind) -> CallResult<()> {
        Err(Self::status_unavailable(kind, "fmi2GetStatus"))
    }

    /// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` is the instance time.
    pub fn get_real_status(&self, kind: StatusKind) -> CallResult<f64> {
        match kind {
            StatusKind::LastSuccessfulTime => Ok(self.time),
            _ => Err(Self::status_unavailable(kind, "fmi2GetRealStatus")),
        }
    }

    /// `fmi2GetBooleanStatus`: `fmi2Terminated` is always false (the models never ask to
    /// end the simulation).
    pub fn get_boolean_status(&self, kind: StatusKind) -> CallResult<bool> {
        match kind {
            StatusKind::Terminated => Ok(false),
            _ => Err(Self::status_unavailable(kind, "fmi2GetBooleanStatus")),
        }
    }

    /// `fmi2GetIntegerStatus`/`fmi2GetStringStatus`: no status kind is provided.
    pub fn unavailable_status(&self, kind: StatusKind, function: &str) -> CallResult<()> {
        Err(Self::status_unavailable(kind, function))
    }

    fn status_unavailable(kind: StatusKind, function: &str) -> Failure {
        Failure::discard(format!(
            "{function}: status {kind:?} is not provided (fmi2DoStep runs synchronously and never \
             returns fmi2Pending; fmi2GetRealStatus gives fmi2LastSuccessfulTime, \
             fmi2GetBooleanStatus gives fmi2Terminated)"
        ))
    }

    fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            state: self.state,
            time: self.time,
            stop_time: self.stop_time,
            params: self.config.clone(),
            inputs: self.inputs.clone(),
            dynamic: self.model.save(),
        }
    }

    fn known_state(&self, handle: usize) -> CallResult<&Snapshot<M>> {
        self.fmu_states.get(&handle).ok_or_else(|| {
            Failure::error(format!(
                "FMU state {handle:#x} was not created by this instance or was already freed"
            ))
        })
    }

    fn store(&mut self, existing: Option<usize>, snapshot: Snapshot<M>) -> CallResult<usize> {
        let handle = match existing {
            Some(handle) => {
                self.known_state(handle)?;
                handle
            }
            None => NEXT_STATE_HANDLE.fetch_add(1, Ordering::Relaxed),
        };
        self.fmu_states.insert(handle, snapshot);
        Ok(handle)
    }

    /// `fmi2GetFMUstate`: saves the current state into `existing` (a handle previously
    /// returned by this instance) or a new handle.
    pub fn get_fmu_state(&mut self, existing: Option<usize>) -> CallResult<usize> {
        let snapshot = self.snapshot();
        self.store(existing, snapshot)
    }

    /// `fmi2SetFMUstate`.
    pub fn set_fmu_state(&mut self, handle: usize) -> CallResult {
        let snapshot = self.known_state(handle)?.clone();
        self.model
            .restore(&snapshot.params, snapshot.dynamic.as_ref())
            .map_err(Failure::error)?;
        self.state = snapshot.state;
        self.time = snapshot.time;
        self.stop_time = snapshot.stop_time;
        self.config = snapshot.params;
        self.inputs = snapshot.inputs;
        Ok(())
    }

    /// `fmi2FreeFMUstate`; `None` (a NULL state) is ignored as the standard says.
    pub fn free_fmu_state(&mut self, handle: Option<usize>) -> CallResult {
        if let Some(handle) = handle {
            self.known_state(handle)?;
            self.fmu_states.remove(&handle);
        }
        Ok(())
    }

    /// `fmi2SerializeFMUstate` content for `handle` (`fmi2SerializedFMUstateSize` is its
    /// length).
    pub fn serialize_fmu_state(&self, handle: usize, guid: &str) -> CallResult<Vec<u8>> {
        Ok(self.known_state(handle)?.serialize(guid))
    }

    /// `fmi2DeSerializeFMUstate`: stores the state in `bytes` into `existing` (if it is a
    /// handle of this instance) or a new handle.
    pub fn deserialize_fmu_state(
        &mut self,
        bytes: &[u8],
        guid: &str,
        existing: Option<usize>,
    ) -> CallResult<usize> {
        let snapshot = Snapshot::deserialize(bytes, guid, &self.model).map_err(Failure::error)?;
        let existing = existing.filter(|h| self.fmu_states.contains_key(h));
        self.store(existing, snapshot)
    }
}
