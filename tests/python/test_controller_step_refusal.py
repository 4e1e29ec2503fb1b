"""IlcController.fmu declares only what it can do and fails an impossible step as FMI 2.0
foresees (issue 18), driven by FMPy's FMU2Slave:

- canHandleVariableCommunicationStepSize is false: every step must end on the grid of the
  learned table (steps of several h are still taken);
- a step that ends off the grid returns fmi2Error (FMPy raises FMICallException with that
  status) and the FMU's log names the time; the instance stays where it was, so the cleanup
  every master runs after a failed step, fmi2Terminate and fmi2FreeInstance, succeeds (it
  raised a second error that hid the first before);
- outputs can still be read at the last good time after the refusal.

The FMU is ILCOSIM_CONTROLLER_FMU, else target/fmu/IlcController.fmu (`cargo xtask fmu`)."""

import shutil
from ctypes import byref

import pytest
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2Error)
from fmpy.logging import addLoggerProxy

from artifacts import artifact

H = 1e-3
# FMPy's logger proxy (fmpy.logging) keeps the last logger it was given in a C global and calls
# it for later instances too: the callbacks made here must outlive the test module, or a later
# test's FMU calls a freed Python function.
KEEP_ALIVE = []


@pytest.fixture
def controller():
    path = str(artifact("ILCOSIM_CONTROLLER_FMU"))
    md = read_model_description(path)
    unzipdir = extract(path)
    messages = []

    def logger(env, instance, status, category, message):
        messages.append(message.decode())

    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="c")
    callbacks = _callbacks(logger)
    KEEP_ALIVE.append((logger, callbacks))
    slave.instantiate(loggingOn=False, callbacks=callbacks)
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    freed = []
    yield md, slave, messages, freed
    if not freed:
        slave.freeInstance()
    shutil.rmtree(unzipdir, ignore_errors=True)


def _callbacks(logger):
    """FMPy's callbacks with `logger` receiving the formatted messages."""
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(byref(callbacks))
    return callbacks


def test_the_fmu_does_not_promise_variable_steps(controller):
    md, _, _, _ = controller
    assert md.coSimulation.canHandleVariableCommunicationStepSize is False


def test_an_off_grid_step_is_an_error_after_which_cleanup_succeeds(controller):
    _, slave, messages, freed = controller
    slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=3 * H)
    good = slave.getReal([slave_vr(controller, "tau1")])
    with pytest.raises(FMICallException) as failure:
        slave.doStep(currentCommunicationPoint=3 * H, communicationStepSize=1.5 * H)
    assert failure.value.status == fmi2Error
    assert any("t = 0.0045" in m and "is not on the grid" in m for m in messages), messages
    # Still at t = 3 h: the outputs read as before, and the usual cleanup succeeds.
    assert slave.getReal([slave_vr(controller, "tau1")]) == good
    slave.terminate()
    slave.freeInstance()
    freed.append(True)


def slave_vr(controller, name):
    md = controller[0]
    return next(v.valueReference for v in md.modelVariables if v.name == name)
