"""Both FMUs in the FMU Manipulation Toolbox (`fmu-manipulation-toolbox`, pinned in
tests/requirements.txt): its checker (`fmutool -check`: the FMI 2.0 XSD and the semantic
rules of FMI 2.0 §2.2.7/§2.2.8) passes both, and a container of the two FMUs built by
`fmucontainer` (its own C master, `container.so`, shipped in the wheel) run by FMPy gives the
closed loop `cosim run` gives on the same system.

By default the container steps its FMUs from the values the links carried after the previous
step (it says "PARALLEL mode"), as cosim's Jacobi does; with `"sequential": true` it steps them
in list order (the plant, then the controller with the plant's new q), as cosim's Gauss-Seidel
resolves this loop. At t0 it passes the plant's initial q, dq to the controller before the
controller's first output; cosim's Jacobi takes the controller's inputs as initialized, so the
system binds them to the plant's start state (q = (-1, 1), dq = 0, the FMU's defaults), as
examples/ilc_system.ssd does. Then every step has the same inputs, and the two agree to
rounding (measured, both modes: at most 2.2e-16 rad in q, 8.9e-16 rad/s in dq, 8.5e-14 N·m in tau of
up to 110 N·m over 100 steps): the container keeps its own time, so the controller's q_d(t)
sees other last bits of t.
"""

import csv
import pathlib
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from fmpy import simulate_fmu

from artifacts import artifact

BIN = pathlib.Path(sys.executable).parent
H = 1e-3
STOP = 0.1
PLANT_OUT = ("q1", "q2", "dq1", "dq2")
TORQUES = ("tau1", "tau2")


def fmutool_check(fmu):
    """`fmutool -input FMU -check`: (exit status, output)."""
    run = subprocess.run([str(BIN / "fmutool"), "-input", str(fmu), "-check"],
                         capture_output=True, text=True)
    return run.returncode, run.stdout + run.stderr


@pytest.mark.parametrize("name", ["ILCOSIM_FMU", "ILCOSIM_CONTROLLER_FMU"])
def test_the_toolbox_checker_passes_the_fmu(name):
    status, output = fmutool_check(artifact(name))
    assert status == 0, output
    assert "This FMU seems to be compliant with FMI-2.0." in output, output
    assert "No semantic error against the FMI-2 standard." in output, output


def test_the_toolbox_checker_fails_a_broken_copy(tmp_path):
    """The check can fail: the plant with its first output dropped from ModelStructure/Outputs
    (FMI 2.0 §2.2.8: every output is listed) is refused, naming the output."""
    source = artifact("ILCOSIM_FMU")
    broken = tmp_path / "Broken.fmu"
    with zipfile.ZipFile(source) as zin, zipfile.ZipFile(broken, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item)
            if item.filename == "modelDescription.xml":
                text = data.decode()
                outputs = text.index("<Outputs>")
                first = text.index("<Unknown", outputs)
                end = text.index("/>", first) + 2
                data = (text[:first] + text[end:]).encode()
            zout.writestr(item, data)
    status, output = fmutool_check(broken)
    assert status != 0, output
    assert "is not listed in <Outputs>" in output, output


def loop_ssd():
    """plant (TwoLinkArm) and controller (IlcController) in a loop, the controller's inputs
    bound to the plant's start state."""
    connector = '<ssd:Connector name="{}" kind="{}"><ssc:Real/></ssd:Connector>'
    plant = "".join(connector.format(n, "input") for n in TORQUES) + "".join(
        connector.format(n, "output") for n in PLANT_OUT)
    controller = "".join(connector.format(n, "input") for n in PLANT_OUT) + "".join(
        connector.format(n, "output") for n in TORQUES)
    start = {"q1": -1, "q2": 1, "dq1": 0, "dq2": 0}
    binding = "".join(f'<ssv:Parameter name="{n}"><ssv:Real value="{v}"/></ssv:Parameter>'
                      for n, v in start.items())
    links = "".join(
        f'<ssd:Connection startElement="plant" startConnector="{n}" endElement="controller" '
        f'endConnector="{n}"/>' for n in PLANT_OUT) + "".join(
        f'<ssd:Connection startElement="controller" startConnector="{n}" endElement="plant" '
        f'endConnector="{n}"/>' for n in TORQUES)
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="loop"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">
  <ssd:System name="loop">
    <ssd:Elements>
      <ssd:Component name="plant" source="resources/TwoLinkArm.fmu">
        <ssd:Connectors>{plant}</ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="controller" source="resources/IlcController.fmu">
        <ssd:Connectors>{controller}</ssd:Connectors>
        <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
          <ssv:ParameterSet version="1.0" name="start"><ssv:Parameters>{binding}</ssv:Parameters></ssv:ParameterSet>
        </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>{links}</ssd:Connections>
  </ssd:System>
</ssd:SystemStructureDescription>
"""


def container_json(step, sequential):
    """The same loop as an fmucontainer description: links only, the six signals exposed, the
    plant first."""
    plant, controller = "TwoLinkArm.fmu", "IlcController.fmu"
    return {
        "name": "loop.fmu", "step_size": step, "sequential": sequential,
        "auto_link": False, "auto_input": False, "auto_output": False,
        "fmu": [plant, controller],
        "link": [[plant, n, controller, n] for n in PLANT_OUT]
        + [[controller, n, plant, n] for n in TORQUES],
        "output": [[plant, n, n] for n in PLANT_OUT] + [[controller, n, n] for n in TORQUES],
    }


@pytest.mark.parametrize("sequential, algorithm", [(False, "jacobi"), (True, "gauss-seidel")])
def test_a_container_of_both_fmus_runs_the_loop_cosim_runs(tmp_path, sequential, algorithm):
    import json

    plant, controller = artifact("ILCOSIM_FMU"), artifact("ILCOSIM_CONTROLLER_FMU")
    (tmp_path / "TwoLinkArm.fmu").write_bytes(plant.read_bytes())
    (tmp_path / "IlcController.fmu").write_bytes(controller.read_bytes())
    (tmp_path / "loop.json").write_text(json.dumps(container_json(H, sequential)))
    built = subprocess.run([str(BIN / "fmucontainer"), "-container", "loop.json",
                            "-fmu-directory", str(tmp_path)],
                           capture_output=True, text=True, cwd=tmp_path)
    assert built.returncode == 0 and (tmp_path / "loop.fmu").is_file(), built.stdout + built.stderr
    theirs = simulate_fmu(str(tmp_path / "loop.fmu"), stop_time=STOP, step_size=H,
                          output=list(PLANT_OUT + TORQUES))

    system = tmp_path / "loop.ssp"
    with zipfile.ZipFile(system, "w") as z:
        z.writestr("SystemStructure.ssd", loop_ssd())
        z.write(plant, "resources/TwoLinkArm.fmu")
        z.write(controller, "resources/IlcController.fmu")
    out = tmp_path / "cosim.csv"
    run = subprocess.run([str(artifact("ILCOSIM_COSIM")), "run", str(system), "--stop", str(STOP),
                          "--step", str(H), "--algorithm", algorithm, "--out", str(out)],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    header, ours = rows[0], np.array(rows[1:], dtype=np.float64)

    assert len(theirs) == len(ours) == round(STOP / H) + 1
    np.testing.assert_array_equal(theirs["time"], ours[:, 0])
    column = {n: ours[:, header.index(f"plant.{n}")] for n in PLANT_OUT}
    column.update({n: ours[:, header.index(f"controller.{n}")] for n in TORQUES})
    for n in PLANT_OUT:
        np.testing.assert_allclose(theirs[n], column[n], rtol=0, atol=1e-12, err_msg=n)
    for n in TORQUES:
        np.testing.assert_allclose(theirs[n], column[n], rtol=1e-12, atol=1e-12, err_msg=n)
    # The loop is closed: the torques move, and the arm leaves its start.
    assert np.ptp(column["tau1"]) > 10.0
    assert abs(column["q1"][-1] - column["q1"][0]) > 0.1
