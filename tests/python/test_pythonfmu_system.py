"""The system test of issue 5 for an FMU built by another tool: the PythonFMU PD controller
(pythonfmu/pd_controller.py, built at test time, see test_pythonfmu.py) closes the loop around
TwoLinkArm.fmu in `cosim run`, and the result equals the same system with IlcController.fmu
(no memory: PD + q''_d with the same gains). The .ssd is written into a tmp dir.

ILCOSIM_FMU and ILCOSIM_COSIM are set by `cargo xtask test`; without them the tests skip.
"""

import pathlib
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description

from artifacts import artifact
from test_pythonfmu import (  # noqa: F401 (pytest fixtures)
    H,
    INPUTS,
    OMEGA,
    OUTPUTS,
    STOP,
    cosim,
    host_env,
    pd_fmu,
    raw_pd_fmu,
    read_result_csv,
)

SSD_NAMESPACES = (
    'xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
    'xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"'
)


def write_loop_ssd(directory, controller_fmu, arm_fmu):
    """directory/SystemStructure.ssd: the arm's q, dq feed the controller's inputs, the
    controller's tau drive the arm; FMU sources relative to the SSD (copied next to it)."""
    directory.mkdir(parents=True, exist_ok=True)
    (directory / "arm.fmu").write_bytes(pathlib.Path(arm_fmu).read_bytes())
    (directory / "controller.fmu").write_bytes(pathlib.Path(controller_fmu).read_bytes())

    def connectors(kinds):
        return "".join(f'<ssd:Connector name="{n}" kind="{k}"><ssc:Real/></ssd:Connector>'
                       for n, k in kinds)

    measured = [(n, "output") for n in INPUTS]
    torques = [(n, "input") for n in OUTPUTS]
    links = [("arm", n, "controller", n) for n in INPUTS] + [("controller", n, "arm", n) for n in OUTPUTS]
    ssd = f"""<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="loop" {SSD_NAMESPACES}>
  <ssd:System name="loop">
    <ssd:Elements>
      <ssd:Component name="arm" source="arm.fmu" type="application/x-fmu-sharedlibrary">
        <ssd:Connectors>{connectors(torques + measured)}</ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="controller" source="controller.fmu" type="application/x-fmu-sharedlibrary">
        <ssd:Connectors>{connectors([(n, "input") for n in INPUTS] + [(n, "output") for n in OUTPUTS])}</ssd:Connectors>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>{"".join(
        f'<ssd:Connection startElement="{a}" startConnector="{x}" endElement="{b}" endConnector="{y}"/>'
        for a, x, b, y in links)}</ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="{STOP}"/>
</ssd:SystemStructureDescription>
"""
    path = directory / "SystemStructure.ssd"
    path.write_text(ssd)
    return path


@pytest.fixture(scope="module")
def arm_and_ilc_controller():
    """TwoLinkArm.fmu (ILCOSIM_FMU) and IlcController.fmu (ILCOSIM_CONTROLLER_FMU)."""
    arm, controller = artifact("ILCOSIM_FMU"), artifact("ILCOSIM_CONTROLLER_FMU")
    with zipfile.ZipFile(controller) as archive:
        if "resources/memory.json" in archive.namelist():
            pytest.fail(f"{controller} carries a learned memory; this test needs the plain "
                        "PD + q''_d controller (build without ILCOSIM_CONTROLLER_MEMORY)")
    return arm, controller


def cosim_run(cosim, ssd, out_csv, algorithm):
    """`cosim run` with step H and every bit printed; the result columns."""
    run = subprocess.run(
        [cosim, "run", str(ssd), "--stop", str(STOP), "--step", str(H), "--algorithm", algorithm,
         "--digits", "17", "--out", str(out_csv)],
        capture_output=True, text=True, env=host_env(),
    )
    assert run.returncode == 0, f"cosim run {ssd} failed:\n{run.stderr}"
    return read_result_csv(out_csv)


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
def test_python_controller_system_equals_the_rust_controller_system(
        pd_fmu, arm_and_ilc_controller, cosim, tmp_path, algorithm):
    """The same closed loop with PdController.fmu (PythonFMU) and IlcController.fmu without
    memory (tau = q''_d + Kp e + Kv de at the communication point, the same gains): the two
    controllers compute the same tau up to the last bits (libm cos/sin of Python and Rust, t_k
    as k h or as t_{k-1} + h), which the arm's adaptive integrator (solver.rtol) may turn into
    differences of the order of its tolerance. States are of order 1, so the runs must agree
    to 100 rtol (they agree to the bit here). One gain off by 1 (kp1 = 161) moves q by ~1e-3;
    the tracking error of this PD loop (the paper's first trial) is ~0.23 rad."""
    arm, ilc = arm_and_ilc_controller
    rtol = float(next(v.start for v in read_model_description(str(arm)).modelVariables
                      if v.name == "solver.rtol"))
    python = cosim_run(cosim, write_loop_ssd(tmp_path / "python", pd_fmu, arm),
                       tmp_path / "python.csv", algorithm)
    rust = cosim_run(cosim, write_loop_ssd(tmp_path / "rust", ilc, arm),
                     tmp_path / "rust.csv", algorithm)
    assert list(python) == list(rust)
    assert np.array_equal(python["time"], rust["time"])
    assert len(python["time"]) == int(round(STOP / H)) + 1
    states = [f"arm.{n}" for n in INPUTS]
    torques = [f"controller.{n}" for n in OUTPUTS]
    for name in states:
        np.testing.assert_allclose(python[name], rust[name], rtol=0, atol=100 * rtol, err_msg=name)
    for name in torques:
        # |d tau / d x| <= max(kp, kv) = 160 per unit of state difference.
        np.testing.assert_allclose(python[name], rust[name], rtol=0, atol=160 * 100 * rtol,
                                   err_msg=name)
    # The loop is closed and tracks q_d, with the error of PD alone (~0.23 rad at most).
    t = python["time"]
    error = np.abs(python["arm.q1"] + np.cos(OMEGA * t))
    assert 1e-4 < np.max(error) < 0.5
