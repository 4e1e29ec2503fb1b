"""`cosim run` against FMPy's own SSP master (`fmpy.ssp.simulation.simulate_ssp`) on the same
`.ssp` archives of TwoLinkArm.fmu instances.

What each master documents (FMPy 0.3.32, fmpy/ssp/simulation.py, read for this test):

- FMPy is a Jacobi master. Every step it sets each component's input connectors from the
  connector values, steps it, reads its output connectors; only after all components have
  stepped does it copy outputs to the connected inputs. Connector values start at 0.0, so
  the first step runs with all inputs 0.0. It records, under time t_k, the values *after*
  the step from t_k (i.e. at t_{k+1}), and no row for the stop time; time advances by
  accumulating `time += step_size`.
- FMPy reads ParameterBindings but does not apply them: `simulate_ssp` only applies its
  `parameter_set` argument (hierarchical names `component.variable`, values cast with
  float()/int(), so enumeration items must be given by value). The test passes the
  bindings that FMPy itself read from the archive, renamed and item names mapped.
- `cosim run --algorithm jacobi` uses the outputs of the previous step as well, but starts
  from the outputs after initialization and records t_0 .. t_N.

So the two coincide bit for bit when (1) rows are aligned (FMPy row k = cosim row k + 1),
(2) the step is a power of two so that FMPy's accumulated time equals cosim's k·h exactly,
and (3) every connected output is 0.0 after initialization, which holds here because the
source arms use LuGre friction: with bristle deflection z(0) = 0 and the arm at rest the
friction torque sigma0 z + sigma1 dz/dt + sigma2 v is exactly 0 at t_0 (checked below, on
cosim's own row 0). Same FMU binary, same inputs, same calls: the tolerance is zero.
`--algorithm gauss-seidel` removes the one-step delay: the motion coincides with FMPy's where
no connected output depends on a connected input (the two-arm example, up to the recorded
friction of the driven arm, read after its input is set) and differs downstream of such an
output otherwise (the three-arm chain).
"""

import csv
import pathlib
import re
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd

from artifacts import artifact

REPO = pathlib.Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "examples" / "two_arms"
H = 2.0**-10  # exactly representable: FMPy's accumulated time stays on the grid k*H
STOP = 0.25  # 256 steps
OUTPUTS = ("q1", "q2", "dq1", "dq2", "tau_f1", "tau_f2")


@pytest.fixture(scope="session")
def cosim_binary():
    """The release `cosim` binary (ILCOSIM_COSIM, as `cargo xtask test` sets it)."""
    return str(artifact("ILCOSIM_COSIM"))


def pack(directory, files, ssd_text, fmu_path):
    """Writes `directory/system.ssp` with SystemStructure.ssd, the given files and the FMU in
    resources/."""
    archive = pathlib.Path(directory) / "system.ssp"
    with zipfile.ZipFile(archive, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("SystemStructure.ssd", ssd_text)
        for name, content in files.items():
            zf.writestr(name, content)
        zf.write(fmu_path, "resources/TwoLinkArm.fmu")
    return str(archive)


def run_cosim(cosim_binary, archive, algorithm, out):
    """`cosim run` with 17 significant digits; returns {column: array}."""
    completed = subprocess.run(
        [cosim_binary, "run", archive, "--stop", str(STOP), "--step", repr(H),
         "--algorithm", algorithm, "--digits", "17", "--out", str(out)],
        capture_output=True, text=True, check=False,
    )
    assert completed.returncode == 0, completed.stderr
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], np.array(rows[1:], dtype=np.float64)
    return {name: data[:, j] for j, name in enumerate(header)}


def fmpy_parameter_set(archive, model_description):
    """The component-level ParameterBindings FMPy read from the archive, as the hierarchical
    parameter set `simulate_ssp` applies (enumeration items mapped to their values)."""
    items = {}
    for t in model_description.typeDefinitions:
        for item in t.items or []:
            items[(t.name, item.name)] = item.value
    declared = {v.name: v for v in model_description.modelVariables}
    merged = ParameterSet(name="bindings")
    for component in read_ssd(archive).system.elements:
        for binding in component.parameterBindings:
            for parameter_set in binding.parameterValues:
                for p in parameter_set.parameters:
                    value = p.value
                    if p.type == "Enumeration":
                        value = items[(declared[p.name].declaredType.name, p.value)]
                    merged.parameters.append(Parameter(name=f"{component.name}.{p.name}", type=p.type, value=value))
    return merged


def run_fmpy(archive, fmu_path):
    md = read_model_description(fmu_path)
    return simulate_ssp(archive, stop_time=STOP, step_size=H, parameter_set=fmpy_parameter_set(archive, md))


def compare(cosim, fmpy, columns):
    """Max |cosim - FMPy| per column over FMPy's rows k (= cosim rows k + 1)."""
    n = len(fmpy)
    assert n == round(STOP / H) and len(cosim["time"]) == n + 1
    assert np.array_equal(cosim["time"][1:], fmpy["time"] + H), "time grids differ"
    return {c: float(np.max(np.abs(cosim[c][1:] - fmpy[c]))) for c in columns}


def example_ssd():
    return (EXAMPLE / "SystemStructure.ssd").read_text()


def test_two_arm_example_equals_fmpy_bitwise_under_both_algorithms(tmp_path, fmu_path, cosim_binary):
    archive = pack(tmp_path, {"arm_b.ssv": (EXAMPLE / "arm_b.ssv").read_bytes()}, example_ssd(), fmu_path)
    fmpy = run_fmpy(archive, fmu_path)
    columns = [f"{c}.{o}" for c in "AB" for o in OUTPUTS]
    for algorithm in ("jacobi", "gauss-seidel"):
        cosim = run_cosim(cosim_binary, archive, algorithm, tmp_path / f"{algorithm}.csv")
        assert cosim["A.tau_f1"][0] == 0.0 and cosim["A.tau_f2"][0] == 0.0, "premise: LuGre friction starts at 0"
        # The bindings were applied by both: B starts at q2_0 = 0.5 rad from arm_b.ssv.
        assert cosim["B.q2"][0] == 0.5
        differences = compare(cosim, fmpy, columns)
        if algorithm == "jacobi":
            assert all(d == 0.0 for d in differences.values()), differences
        else:
            # A's friction torques depend on no connected input, so B receives the same torques
            # and both arms move identically; only B's own friction, which depends on B's torque
            # input, is recorded after that input is set at t_k (FMPy: before).
            same = {c: d for c, d in differences.items() if not c.startswith("B.tau_f")}
            assert all(d == 0.0 for d in same.values()), differences
            assert max(differences["B.tau_f1"], differences["B.tau_f2"]) > 0.0, differences
        # FMPy's input connectors hold the values copied after each step: A's friction.
        assert np.array_equal(fmpy["B.tau1"], cosim["A.tau_f1"][1:])
    # The arms move: B is driven by A's friction torque, which builds up as A falls.
    assert np.max(np.abs(fmpy["A.tau_f1"])) > 0.1
    assert abs(fmpy["B.q1"][-1] - fmpy["B.q1"][0]) > 1e-3


def chain_ssd():
    """A -> B -> C: each arm's friction torques drive the next arm's motors. A is the example's
    LuGre arm falling under gravity. B is the example's arm B made horizontal (g = 0): at rest,
    its static friction holds it, and its friction torque is the holding torque, opposite to
    the applied torque - an output with true direct feedthrough, exactly 0 at t_0. C is a plain
    arm under gravity."""
    ssd = example_ssd()
    b_component = ssd[ssd.index('<ssd:Component name="B"'):ssd.index("</ssd:Elements>")]
    c_component = re.sub(r"<ssd:ParameterBindings>.*</ssd:ParameterBindings>", "",
                         b_component.replace('name="B"', 'name="C"'), flags=re.S)
    ssd = ssd.replace('<ssd:ParameterBinding source="arm_b.ssv"/>',
                      '<ssd:ParameterBinding source="arm_b.ssv"/><ssd:ParameterBinding source="horizontal.ssv"/>')
    ssd = ssd.replace("</ssd:Elements>", c_component + "</ssd:Elements>")
    links = "".join(
        f'<ssd:Connection startElement="B" startConnector="tau_f{j}" endElement="C" endConnector="tau{j}"/>'
        for j in (1, 2))
    return ssd.replace("</ssd:Connections>", links + "</ssd:Connections>")


HORIZONTAL_SSV = """<?xml version="1.0" encoding="UTF-8"?>
<ssv:ParameterSet version="1.0" name="horizontal" xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues">
  <ssv:Parameters><ssv:Parameter name="g"><ssv:Real value="0"/></ssv:Parameter></ssv:Parameters>
</ssv:ParameterSet>
"""


def test_three_arm_chain_jacobi_equals_fmpy_and_gauss_seidel_removes_the_delay(tmp_path, fmu_path, cosim_binary):
    files = {"arm_b.ssv": (EXAMPLE / "arm_b.ssv").read_bytes(), "horizontal.ssv": HORIZONTAL_SSV}
    archive = pack(tmp_path, files, chain_ssd(), fmu_path)
    fmpy = run_fmpy(archive, fmu_path)
    columns = [f"{c}.{o}" for c in "ABC" for o in OUTPUTS]
    jacobi = run_cosim(cosim_binary, archive, "jacobi", tmp_path / "jacobi.csv")
    assert all(jacobi[f"{c}.tau_f{j}"][0] == 0.0 for c in "AB" for j in (1, 2)), "premise: sources start at 0"
    differences = compare(jacobi, fmpy, columns)
    assert all(d == 0.0 for d in differences.values()), differences
    # B's friction depends on B's torque input (direct feedthrough), so under Gauss-Seidel C
    # receives it without FMPy's one-step delay: C differs, A and B (upstream) do not.
    gauss_seidel = run_cosim(cosim_binary, archive, "gauss-seidel", tmp_path / "gs.csv")
    differences = compare(gauss_seidel, fmpy, columns)
    upstream = [f"A.{o}" for o in OUTPUTS] + [f"B.{o}" for o in OUTPUTS if not o.startswith("tau_f")]
    assert all(differences[c] == 0.0 for c in upstream), differences
    assert differences["C.q1"] > 0.0 and differences["C.dq1"] > 0.0, differences
