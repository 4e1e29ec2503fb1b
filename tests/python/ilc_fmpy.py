"""The paper's ILC experiment written independently over FMPy's FMU2Slave.

Runs TRIALS trials of the PD-type learning law with current-trial PD feedback on
TwoLinkArm.fmu and prints one line "trial error_l1" per trial, so that a test can compare
them with `cosim ilc` (tests/tests/cross/ilc_fmpy.rs).

The loop is the documented one of cosim's ILC master, re-implemented here from the
definitions (not from cosim's code):
  grid t_k = k h, k = 0..N, N h = 1 s; each trial starts from the FMU state saved right after
  initialization (q(0) = q_d(0), qdot(0) = qdot_d(0));
  for k < N: read y_k, tau_k = v(t_k) + qdd_d(t_k) + Kp e_k + Kv edot_k, set tau_k,
  doStep(t_k, h); at k = N: read y_N and record it;
  error_l1 = sum_j sum_k |e_j(t_k)| h; then v(t_k) += L (edot(t_k) + Lambda e(t_k)), v_1 = 0.
Arithmetic is written in the same order as the Rust code so that both give the same bits
up to the FMU, which is deterministic.

usage: ilc_fmpy.py FMU FRICTION_ITEM TRIALS
"""

import math
import shutil
import sys

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

H = 1e-3
STEPS = 1000
KP = [160.0, 80.0]
KV = [80.0, 40.0]
L = [6.0, 6.0]
LAMBDA = [7.0 / 3.0, 7.0 / 3.0]


def reference(t):
    """q_d, qdot_d, qddot_d of the paper's trajectory [-cos 2 pi t, cos 2 pi t]."""
    w = 2.0 * math.pi
    s, c = math.sin(w * t), math.cos(w * t)
    return [-c, c], [w * s, -w * s], [w * w * c, -w * w * c]


def main(fmu_path, friction, trials):
    md = read_model_description(fmu_path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    items = {
        item.name: int(item.value)
        for t in md.typeDefinitions
        if t.name == "FrictionModel"
        for item in t.items
    }
    unzipdir = extract(fmu_path)
    fmu = FMU2Slave(
        guid=md.guid,
        unzipDirectory=unzipdir,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="plant",
    )
    try:
        fmu.instantiate()
        q0, dq0, _ = reference(0.0)
        fmu.setInteger([vr["friction_model"]], [items[friction]])
        fmu.setReal(
            [vr["q1_0"], vr["dq1_0"], vr["q2_0"], vr["dq2_0"]],
            [q0[0], dq0[0], q0[1], dq0[1]],
        )
        fmu.setupExperiment(startTime=0.0, stopTime=1.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        initial = fmu.getFMUstate()
        outputs = [vr["q1"], vr["q2"], vr["dq1"], vr["dq2"]]
        inputs = [vr["tau1"], vr["tau2"]]
        v = [[0.0] * (STEPS + 1) for _ in range(2)]
        for trial in range(1, trials + 1):
            fmu.setFMUstate(initial)
            e = [[], []]
            de = [[], []]
            for k in range(STEPS + 1):
                t = k * H
                y = fmu.getReal(outputs)
                qd, dqd, ddqd = reference(t)
                tau = [0.0, 0.0]
                for j in range(2):
                    ej = qd[j] - y[j]
                    dej = dqd[j] - y[2 + j]
                    tau[j] = v[j][k] + ddqd[j] + KP[j] * ej + KV[j] * dej
                    e[j].append(ej)
                    de[j].append(dej)
                if k < STEPS:
                    fmu.setReal(inputs, tau)
                    fmu.doStep(
                        currentCommunicationPoint=t,
                        communicationStepSize=H,
                        noSetFMUStatePriorToCurrentPoint=False,
                    )
            error_l1 = 0.0
            for j in range(2):
                for x in e[j]:
                    error_l1 += abs(x) * H
            print(trial, repr(error_l1), flush=True)
            for j in range(2):
                for k in range(STEPS + 1):
                    v[j][k] = v[j][k] + L[j] * (de[j][k] + LAMBDA[j] * e[j][k])
        fmu.freeFMUstate(initial)
        fmu.terminate()
    finally:
        fmu.freeInstance()
        shutil.rmtree(unzipdir, ignore_errors=True)


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]))
