"""IlcController.fmu with FMPy: the validator reports nothing, the declared structure is the
contract (inputs q/dq, outputs tau with direct feedthrough), and a simulation with constant
inputs and no memory gives tau = q''_d + Kp e + Kv de computed here independently.

The FMU is ILCOSIM_CONTROLLER_FMU, else target/fmu/IlcController.fmu (`cargo xtask fmu`)."""
import math

import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from artifacts import artifact

@pytest.fixture(scope="module")
def controller_fmu():
    return str(artifact("ILCOSIM_CONTROLLER_FMU"))


def test_fmpy_validation_reports_no_problem(controller_fmu):
    assert validate_fmu(controller_fmu) == []


def test_interface_and_direct_feedthrough(controller_fmu):
    md = read_model_description(controller_fmu)
    by_name = {v.name: v for v in md.modelVariables}
    assert [v.name for v in md.modelVariables if v.causality == "input"] == ["q1", "q2", "dq1", "dq2"]
    assert [v.name for v in md.modelVariables if v.causality == "output"] == ["tau1", "tau2"]
    inputs = {by_name[n] for n in ["q1", "q2", "dq1", "dq2"]}
    for output in md.outputs:
        assert set(output.dependencies) == inputs
    assert by_name["tau1"].unit == "N.m"
    assert float(by_name["kp1"].start) == 160.0 and float(by_name["kv2"].start) == 40.0


def test_pd_plus_reference_acceleration_without_memory(controller_fmu):
    q, dq = [0.1, -0.2], [0.5, 0.25]
    kp, kv = [100.0, 80.0], [80.0, 10.0]
    result = simulate_fmu(
        controller_fmu,
        stop_time=0.02,
        output_interval=1e-3,
        start_values={"q1": q[0], "q2": q[1], "dq1": dq[0], "dq2": dq[1], "kp1": kp[0], "kv2": kv[1]},
    )
    w = 2 * math.pi
    for row in result:
        t = row["time"]
        s, c = math.sin(w * t), math.cos(w * t)
        qd, dqd, ddqd = [-c, c], [w * s, -w * s], [w * w * c, -w * w * c]
        for j in range(2):
            expected = ddqd[j] + kp[j] * (qd[j] - q[j]) + kv[j] * (dqd[j] - dq[j])
            assert row[f"tau{j + 1}"] == pytest.approx(expected, rel=1e-12, abs=1e-12), t
