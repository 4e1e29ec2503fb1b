"""Stepping TwoLinkArm.fmu by hand through FMPy's FMU2Slave, the same way in the test process
and in the subprocess that restores a serialized state (so both use identical communication
points, bit for bit)."""

import math

from fmpy.fmi2 import FMU2Slave

from arm import inverse_dynamics_torque

INPUTS = ("tau1", "tau2")
OUTPUTS = ("q1", "q2", "dq1", "dq2", "tau_f1", "tau_f2")


def torque_program(t):
    """A deterministic torque program: the frictionless inverse dynamics of the paper's
    trajectory scaled down by 10 %, so that friction and the shortfall make the arm lag, stop
    and stick near the velocity reversals."""

    return [0.9 * x for x in inverse_dynamics_torque(t)]


class Arm:
    """One instance of the FMU, driven step by step."""

    def __init__(self, model_description, unzipdir, name):
        self.md = model_description
        self.variables = {v.name: v for v in model_description.modelVariables}
        self.fmu = FMU2Slave(
            guid=model_description.guid,
            unzipDirectory=unzipdir,
            modelIdentifier=model_description.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmu.instantiate()
        self.input_vrs = [self.vr(n) for n in INPUTS]
        self.output_vrs = [self.vr(n) for n in OUTPUTS]

    def vr(self, name):
        """Value reference of variable `name` (KeyError naming it when absent)."""
        try:
            return self.variables[name].valueReference
        except KeyError:
            raise KeyError(f"TwoLinkArm.fmu has no variable {name!r}") from None

    def set(self, values):
        """Sets variables by name with the setter their type needs."""
        for name, value in values.items():
            variable = self.variables[name]
            if variable.type == "Real":
                self.fmu.setReal([variable.valueReference], [float(value)])
            elif variable.type in ("Integer", "Enumeration"):
                self.fmu.setInteger([variable.valueReference], [int(value)])
            elif variable.type == "Boolean":
                self.fmu.setBoolean([variable.valueReference], [bool(value)])
            else:
                raise TypeError(f"cannot set {name} of type {variable.type}")

    def initialize(self, parameters, start_time=0.0):
        """setupExperiment, parameters, initialization mode; returns the start time."""
        self.fmu.setupExperiment(startTime=start_time)
        self.set(parameters)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        return start_time

    def outputs(self):
        """The current outputs, in OUTPUTS order."""
        return self.fmu.getReal(self.output_vrs)

    def step(self, t, h, torque):
        """Holds `torque` over [t, t + h]; returns the new time and the outputs there."""
        self.fmu.setReal(self.input_vrs, list(torque))
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        return t + h, self.outputs()

    def run(self, t, h, n, torque_of_t=torque_program):
        """n steps of size h from time t with torque_of_t(t) held over each step; returns the
        final time and the list of outputs after each step."""
        rows = []
        for _ in range(n):
            t, out = self.step(t, h, torque_of_t(t))
            rows.append(out)
        return t, rows

    def save_state(self):
        """The instance's state, serialized to bytes."""
        state = self.fmu.getFMUstate()
        data = self.fmu.serializeFMUstate(state)
        self.fmu.freeFMUstate(state)
        return data

    def restore_state(self, data):
        """Restores a serialized state into this instance."""
        state = self.fmu.deSerializeFMUstate(data)
        self.fmu.setFMUstate(state)
        self.fmu.freeFMUstate(state)

    def close(self):
        """Terminates (when running) and frees the instance."""
        try:
            self.fmu.terminate()
        finally:
            self.fmu.freeInstance()


def hex_rows(rows):
    """Rows of floats as float.hex strings (exact, for bitwise comparison across processes)."""
    return [[float.hex(float(x)) for x in row] for row in rows]


def all_finite(rows):
    """True when every value is finite."""
    return all(math.isfinite(x) for row in rows for x in row)
