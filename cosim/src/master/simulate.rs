//! Plain simulation of one slave over [start, stop] with a fixed communication step, the
//! way FMPy's `simulate_fmu` runs a Co-Simulation FMU: communication points
//! t_n = start + n h (computed by multiplication, not accumulation), inputs applied at t_n
//! before each step and held over it, outputs recorded at start (after the inputs of t_0)
//! and after every step (before the inputs of the new point: an output with direct
//! feedthrough, such as TwoLinkArm's friction torques, shows the inputs held over the step
//! that ended there, as FMPy records it). When
//! stop − start is not a whole number of steps, the last step is shortened to end at stop if
//! the slave can vary its step size, and the simulation ends at the last full step otherwise.
//! Unlike FMPy, which compares communication points to within 1e-9 of |t| (and so ends a
//! simulation from t = 1e9 to 1e9 + 1 at its first point), points count as equal only within
//! a billionth of the step and the rounding of t.

use super::error::MasterError;
use super::input::InputTable;
use fmi_import::Fmu;
use slave_host::Slave;

/// The most communication steps a simulation may have. Every step is a row of the result,
/// which is kept in memory, so a step far too small is refused before the run instead of
/// running out of memory or time (the controller bounds a trial's grid in the same way).
pub const MAX_STEPS: usize = 10_000_000;

/// The fraction of a step within which two communication points count as equal.
const CLOSE: f64 = 1e-9;

/// Time span and communication step of a simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimulationSpec {
    /// Start time t_0.
    pub start: f64,
    /// Stop time.
    pub stop: f64,
    /// Communication step h.
    pub step: f64,
    /// Whether the slave accepts a shorter final step
    /// (`canHandleVariableCommunicationStepSize`).
    pub variable_step: bool,
}

impl SimulationSpec {
    /// The simulation of `fmu` that `cosim simulate` runs: `start`, `stop` and `step` where
    /// given, else the FMU's DefaultExperiment, else start 0, stop start + 1 and step
    /// (stop − start)/500; a shortened last step if the FMU can vary its step size. Not yet
    /// validated.
    pub fn for_fmu(fmu: &Fmu, start: Option<f64>, stop: Option<f64>, step: Option<f64>) -> Self {
        let de = fmu
            .model_description()
            .default_experiment
            .clone()
            .unwrap_or_default();
        let start = start.or(de.start_time).unwrap_or(0.0);
        let stop = stop.or(de.stop_time).unwrap_or(start + 1.0);
        Self {
            start,
            stop,
            step: step.or(de.step_size).unwrap_or((stop - start) / 500.0),
            variable_step: fmu
                .co_simulation()
                .can_handle_variable_communication_step_size,
        }
    }

    /// Checks the settings: finite, start < stop, 0 < h, at most [`MAX_STEPS`] steps.
    pub fn validate(&self) -> Result<(), MasterError> {
        let bad = |name, value, reason| {
            Err(MasterError::Setting {
                name,
                value,
                reason,
            })
        };
        if !self.start.is_finite() {
            return bad("start", self.start, "must be finite");
        }
        if !self.stop.is_finite() {
            return bad("stop", self.stop, "must be finite");
        }
        if self.stop <= self.start {
            return bad("stop", self.stop, "must be after the start time");
        }
        if !(self.step.is_finite() && self.step > 0.0) {
            return bad("step", self.step, "must be positive and finite");
        }
        if (self.stop - self.start) / self.step > MAX_STEPS as f64 {
            return bad(
                "step",
                self.step,
                "gives more than 10000000 communication steps (the limit of a simulation) \
                 from start to stop",
            );
        }
        if self.stop - self.step == self.stop {
            return bad(
                "step",
                self.step,
                "is below the resolution of the time near the stop time",
            );
        }
        Ok(())
    }
}

/// Whether communication points `a` and `b` count as the same with communication step `step`:
/// within [`CLOSE`] of a step, or within the rounding of t = start + n h (a few units in the
/// last place of t).
fn same_point(a: f64, b: f64, step: f64) -> bool {
    (a - b).abs() <= CLOSE * step + 4.0 * f64::EPSILON * a.abs().max(b.abs())
}

/// Simulates `slave` (already initialized at `spec.start`) and returns the rows
/// `[t, y_1, ..., y_m]` at start and after every step. With `input`, its columns are the
/// slave's inputs in order and are applied at each communication point.
pub fn simulate<S: Slave + ?Sized>(
    slave: &mut S,
    input: Option<&InputTable>,
    spec: &SimulationSpec,
) -> Result<Vec<Vec<f64>>, MasterError> {
    let mut rows = Vec::new();
    simulate_with(slave, input, spec, &mut |row| rows.push(row.to_vec()))?;
    Ok(rows)
}

/// [`simulate`], handing each row to `on_row` as soon as it is recorded (to write it to disk
/// before the next step, so that a crash keeps it) instead of keeping it: the memory a run
/// needs does not grow with its steps. Returns the number of rows.
pub fn simulate_with<S: Slave + ?Sized>(
    slave: &mut S,
    input: Option<&InputTable>,
    spec: &SimulationSpec,
    on_row: &mut dyn FnMut(&[f64]),
) -> Result<usize, MasterError> {
    spec.validate()?;
    let mut u = vec![0.0; slave.n_inputs()];
    let failed = |operation, k: usize, t: f64| {
        move |source| MasterError::Slave {
            trial: None,
            operation,
            k,
            t,
            source,
        }
    };
    let mut rows = 0;
    let mut row = vec![f64::NAN; 1 + slave.n_outputs()];
    let mut record = |slave: &mut S, t: f64, k: usize| -> Result<(), MasterError> {
        // NaN, not the last row's values: an FMU that reports success without writing an
        // output is noticed (see `non_finite`) instead of recording values that look like
        // results.
        row.fill(f64::NAN);
        row[0] = t;
        slave
            .get_outputs(&mut row[1..])
            .map_err(failed("get_outputs", k, t))?;
        on_row(&row);
        rows += 1;
        Ok(())
    };
    let mut t = spec.start;
    let mut apply = |slave: &mut S, t: f64, k: usize| -> Result<(), MasterError> {
        if let Some(table) = input {
            table.values_at(t, &mut u);
            slave.set_inputs(&u).map_err(failed("set_inputs", k, t))?;
        }
        Ok(())
    };
    apply(slave, t, 0)?;
    record(slave, t, 0)?;
    let mut k = 0usize;
    while !(t > spec.stop || same_point(t, spec.stop, spec.step)) {
        let mut next = spec.start + (k + 1) as f64 * spec.step;
        if next > spec.stop && !same_point(next, spec.stop, spec.step) {
            if spec.variable_step {
                next = spec.stop;
            } else {
                break;
            }
        }
        apply(slave, t, k)?;
        slave
            .do_step(t, next - t)
            .map_err(failed("do_step", k, t))?;
        t = next;
        k += 1;
        record(slave, t, k)?;
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use slave_host::SlaveError;

    /// y = ∫u dt exactly for piecewise-constant u, and it logs the steps it was asked for.
    #[derive(Default)]
    struct Integrator {
        x: f64,
        u: f64,
        steps: Vec<(f64, f64)>,
    }

    impl Slave for Integrator {
        fn n_inputs(&self) -> usize {
            1
        }
        fn n_outputs(&self) -> usize {
            1
        }
        fn set_inputs(&mut self, u: &[f64]) -> Result<(), SlaveError> {
            self.u = u[0];
            Ok(())
        }
        fn do_step(&mut self, t: f64, h: f64) -> Result<(), SlaveError> {
            self.steps.push((t, h));
            self.x += self.u * h;
            Ok(())
        }
        fn get_outputs(&mut self, y: &mut [f64]) -> Result<(), SlaveError> {
            y[0] = self.x;
            Ok(())
        }
        fn restart(&mut self) -> Result<(), SlaveError> {
            self.x = 0.0;
            Ok(())
        }
    }

    fn spec(stop: f64, step: f64, variable_step: bool) -> SimulationSpec {
        SimulationSpec {
            start: 0.0,
            stop,
            step,
            variable_step,
        }
    }

    #[test]
    fn records_start_and_every_step_with_held_inputs() {
        let input = InputTable::from_csv_text("time,u\n0,0\n1,1\n", "t.csv".as_ref()).unwrap();
        let mut slave = Integrator::default();
        let rows = simulate(&mut slave, Some(&input), &spec(1.0, 0.25, false)).unwrap();
        let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
        assert_eq!(times, vec![0.0, 0.25, 0.5, 0.75, 1.0]);
        // u(t_n) = t_n held over each step: x(1) = 0.25 (0 + 0.25 + 0.5 + 0.75) = 0.375.
        assert_eq!(rows[4][1], 0.375);
    }

    #[test]
    fn a_partial_last_step_is_shortened_or_dropped() {
        let mut slave = Integrator::default();
        let rows = simulate(&mut slave, None, &spec(1.0, 0.3, true)).unwrap();
        let last = rows.last().unwrap()[0];
        assert_eq!(rows.len(), 5);
        assert_eq!(last, 1.0);
        assert!((slave.steps[3].1 - 0.1).abs() < 1e-15);
        let mut slave = Integrator::default();
        let rows = simulate(&mut slave, None, &spec(1.0, 0.3, false)).unwrap();
        assert_eq!(rows.len(), 4);
        assert!((rows[3][0] - 0.9).abs() < 1e-15);
    }

    #[test]
    fn a_late_start_runs_every_step_to_the_stop_time() {
        // FMPy's closeness (1e-9 of |t|) would end this at its first point: at t = 1e9 it
        // is a whole second.
        for (start, steps) in [(1e9, 1000), (1e7, 1000), (-1e9, 1000), (1e12, 10)] {
            let mut slave = Integrator::default();
            let s = SimulationSpec {
                start,
                stop: start + 1.0,
                step: 1.0 / steps as f64,
                variable_step: false,
            };
            let rows = simulate(&mut slave, None, &s).unwrap();
            assert_eq!(rows.len(), steps + 1, "start {start}");
            let last = rows.last().unwrap()[0];
            // t = start + n h, rounded to the resolution of t.
            assert!(
                (last - (start + 1.0)).abs() <= 4.0 * f64::EPSILON * last.abs(),
                "{last}"
            );
            let covered: f64 = slave.steps.iter().map(|&(_, h)| h).sum();
            assert!(
                (covered - 1.0).abs() < 1e-3,
                "start {start}: {covered} s stepped"
            );
        }
    }

    #[test]
    fn bad_settings_are_named() {
        let mut slave = Integrator::default();
        for (s, want) in [
            (spec(1.0, 0.0, true), "step = 0"),
            (spec(1.0, -1e-3, true), "step = -0.001"),
            (spec(1.0, f64::NAN, true), "step = NaN"),
            (spec(0.0, 0.1, true), "stop = 0"),
            (spec(1.0, 1e-300, true), "step = 1e-300"),
            (
                SimulationSpec {
                    start: 1e17,
                    stop: 1e17 + 1e3,
                    step: 1e-3,
                    variable_step: true,
                },
                "below the resolution of the time",
            ),
        ] {
            let err = simulate(&mut slave, None, &s).unwrap_err().to_string();
            assert!(err.contains(want), "{err}");
        }
        // The limit is allowed, one more step is not; the message states the limit.
        assert!(spec(1.0, 1.0 / MAX_STEPS as f64, true).validate().is_ok());
        let err = spec(1.0, 1.0 / (MAX_STEPS + 1) as f64, true)
            .validate()
            .unwrap_err()
            .to_string();
        assert!(
            err.contains(&format!("more than {MAX_STEPS} communication steps")),
            "{err}"
        );
    }
}
