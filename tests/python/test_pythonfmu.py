"""An FMU built by another tool: the PD controller of pythonfmu/pd_controller.py, built at test
time with PythonFMU (pinned in tests/requirements.txt) and run by `cosim` and by FMPy.

- `cosim simulate` and `fmpy.simulate_fmu` give the same tau1, tau2 for the same input table,
  and both equal tau(t_{n+1}, u(t_n)) computed here with numpy (the FMU's documented time
  semantics under a plain simulation);
- `cosim inspect` lists the variables as the modelDescription.xml says (read with FMPy);
- a non-Python host needs the host interpreter's libpython preloaded (see `host_env`), and
  cosim warns about the InitialUnknowns that PythonFMU leaves out (see `pd_fmu`).
The closed loop with TwoLinkArm.fmu in `cosim run` is test_pythonfmu_system.py.

The FMU is built into a pytest tmp dir, never committed. `cosim` is ILCOSIM_COSIM (set by
`cargo xtask test`); the tests that run it are skipped when it is not set.
"""

import math
import os
import pathlib
import subprocess
import sys
import sysconfig
import zipfile
from xml.etree import ElementTree

import fmpy
import numpy as np
import pytest
from fmpy import read_model_description

from artifacts import artifact

SCRIPT = pathlib.Path(__file__).resolve().parent / "pythonfmu" / "pd_controller.py"
INPUTS = ("q1", "q2", "dq1", "dq2")
OUTPUTS = ("tau1", "tau2")
GAINS = {"kp1": 160.0, "kp2": 80.0, "kv1": 80.0, "kv2": 40.0}
H = 1e-3  # communication step
STOP = 1.0
SAMPLE = 0.01  # spacing of the input table: 10 communication steps, so interpolation matters
OMEGA = 2.0 * math.pi
# With 17 digits the file round-trips every bit; what may still differ between cosim and FMPy
# is the last bits of the interpolated inputs (|u| < 8, a few ulp: ~1e-14) and of t_n, which
# the largest gain (160) turns into ~2e-12 in tau.
EXACT_ATOL = 1e-11


@pytest.fixture(scope="module")
def raw_pd_fmu(tmp_path_factory):
    """PdController.fmu exactly as `python -m pythonfmu build` makes it from the script."""
    out = tmp_path_factory.mktemp("pythonfmu")
    run = subprocess.run(
        [sys.executable, "-m", "pythonfmu", "build", "-f", str(SCRIPT), "-d", str(out)],
        capture_output=True, text=True,
    )
    path = out / "PdController.fmu"
    assert run.returncode == 0 and path.is_file(), f"pythonfmu build failed:\n{run.stdout}\n{run.stderr}"
    return path


@pytest.fixture(scope="module")
def pd_fmu(raw_pd_fmu, tmp_path_factory):
    """The built FMU with the one fix its modelDescription.xml needs to conform to FMI 2.0:
    PythonFMU writes ModelStructure/Outputs but no InitialUnknowns, which FMI 2.0 (2.2.8)
    requires to list every output with initial="calculated" (PythonFMU's maintainers say to add
    them by hand, NTNU-IHB/PythonFMU#131). FMPy does not check this; cosim warns and runs the FMU,
    and refuses it with --strict (see
    test_cosim_runs_pythonfmus_own_xml_with_a_warning_and_strict_refuses_it). Everything else is
    PythonFMU's."""
    with zipfile.ZipFile(raw_pd_fmu) as archive:
        entries = {info: archive.read(info) for info in archive.infolist()}
    path = tmp_path_factory.mktemp("pythonfmu_fixed") / "PdController.fmu"
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as archive:
        for info, data in entries.items():
            if info.filename == "modelDescription.xml":
                data = with_initial_unknowns(data)
            archive.writestr(info, data)
    return path


def with_initial_unknowns(xml):
    """modelDescription.xml (bytes) with ModelStructure/InitialUnknowns listing the outputs."""
    root = ElementTree.fromstring(xml)
    assert root.find("ModelStructure/InitialUnknowns") is None, "PythonFMU now writes them"
    outputs = root.find("ModelStructure/Outputs")
    initial = ElementTree.Element("InitialUnknowns")
    for unknown in outputs:
        ElementTree.SubElement(initial, "Unknown", index=unknown.get("index"))
    structure = root.find("ModelStructure")
    structure.insert(list(structure).index(outputs) + 1, initial)
    return ElementTree.tostring(root, encoding="UTF-8", xml_declaration=True)


@pytest.fixture(scope="module")
def cosim():
    """The release `cosim` binary (ILCOSIM_COSIM)."""
    return str(artifact("ILCOSIM_COSIM"))


def libpython():
    """The shared libpython of the interpreter running the tests (the venv's base Python)."""
    if not sysconfig.get_config_var("Py_ENABLE_SHARED"):
        pytest.fail(f"{sys.executable} is not a shared-library build of Python: a PythonFMU FMU "
                    "cannot run in a non-Python host without libpython")
    path = pathlib.Path(sysconfig.get_config_var("LIBDIR")) / sysconfig.get_config_var("INSTSONAME")
    assert path.is_file(), f"{path} does not exist"
    return path


def host_env():
    """Environment under which a non-Python process can run a PythonFMU FMU.

    PythonFMU's linux64 binary references the Python C API but links no libpython (so one
    binary serves every Python 3 through the limited API); inside Python the interpreter
    provides the symbols. PythonFMU's README: "Loading an FMU under linux in a non-Python host,
    requires setting LD_PRELOAD=path/to/libpython3.version.so". That is all it needs here: the
    embedded interpreter finds its standard library from the prefix compiled into libpython,
    and the FMU carries the `pythonfmu` package in its resources/. The script uses only the
    standard library, so no PYTHONPATH or PYTHONHOME is needed.
    """
    env = dict(os.environ)
    env["LD_PRELOAD"] = str(libpython())
    return env


def trajectory():
    """The input table: the reference q_d, dq_d plus smooth offsets of a few centiradians,
    sampled every SAMPLE seconds on [0, STOP], as a dict of columns."""
    t = np.linspace(0.0, STOP, int(round(STOP / SAMPLE)) + 1)
    s, c = np.sin(OMEGA * t), np.cos(OMEGA * t)
    return {
        "time": t,
        "q1": -c + 0.05 * np.sin(5.0 * t) + 0.02,
        "q2": c - 0.03 * np.cos(3.0 * t),
        "dq1": OMEGA * s + 0.4 * np.cos(7.0 * t),
        "dq2": -OMEGA * s - 0.2 * np.sin(4.0 * t) + 0.1,
    }


def write_input_csv(path, table):
    """`table` as an input CSV (time,q1,q2,dq1,dq2), numbers in round-trip form."""
    names = ("time",) + INPUTS
    lines = [",".join(names)]
    for row in zip(*(table[n] for n in names)):
        lines.append(",".join(repr(float(v)) for v in row))
    path.write_text("\n".join(lines) + "\n")
    return path


def expected_torques(table, gains):
    """tau at t_n = n H as a plain simulation records it, computed independently: inputs
    interpolated linearly at the previous communication point t_{n-1} (at t_0 for the first
    row) and held, the reference evaluated at t_n, the FMU's time after the step."""
    t = np.arange(int(round(STOP / H)) + 1) * H
    t_in = np.concatenate([[0.0], t[:-1]])
    u = {n: np.interp(t_in, table["time"], table[n]) for n in INPUTS}
    s, c = np.sin(OMEGA * t), np.cos(OMEGA * t)
    qd, dqd, ddqd = (-c, c), (OMEGA * s, -OMEGA * s), (OMEGA**2 * c, -OMEGA**2 * c)
    tau = {}
    for j in (0, 1):
        kp, kv = gains[f"kp{j + 1}"], gains[f"kv{j + 1}"]
        e, de = qd[j] - u[f"q{j + 1}"], dqd[j] - u[f"dq{j + 1}"]
        tau[f"tau{j + 1}"] = ddqd[j] + kp * e + kv * de
    return t, tau


def fmpy_result(fmu, table):
    """fmpy.simulate_fmu over [0, STOP] with step H and the input table."""
    names = ("time",) + INPUTS
    signals = np.array(list(zip(*(table[n] for n in names))),
                       dtype=[(n, np.float64) for n in names])
    return fmpy.simulate_fmu(str(fmu), start_time=0.0, stop_time=STOP, output_interval=H,
                             input=signals, output=list(OUTPUTS))


def cosim_simulate(cosim, fmu, input_csv, out_csv, *extra, env=None):
    """`cosim simulate` over [0, STOP] with step H; the completed process."""
    return subprocess.run(
        [cosim, "simulate", str(fmu), "--input", str(input_csv), "--start", "0",
         "--stop", str(STOP), "--step", str(H), "--out", str(out_csv), *extra],
        capture_output=True, text=True, env=host_env() if env is None else env,
    )


def read_result_csv(path):
    """A result CSV in FMPy's format (quoted header names) as a dict of columns."""
    data = np.genfromtxt(path, delimiter=",", names=True, deletechars="")
    return {name: data[name] for name in data.dtype.names}


def test_pythonfmu_builds_the_documented_interface(pd_fmu):
    md = read_model_description(str(pd_fmu))
    assert md.generationTool == "PythonFMU 0.7.0"
    by_causality = {}
    for v in md.modelVariables:
        by_causality.setdefault(v.causality, []).append(v)
    assert [v.name for v in by_causality["input"]] == list(INPUTS)
    assert [v.name for v in by_causality["output"]] == list(OUTPUTS)
    assert {v.name: float(v.start) for v in by_causality["parameter"]} == GAINS
    # No `dependencies` attribute: each output depends on every input (direct feedthrough).
    for output in md.outputs:
        assert output.dependencies is None, output.variable.name


def test_fmpy_follows_the_documented_time_semantics(pd_fmu):
    table = trajectory()
    result = fmpy_result(pd_fmu, table)
    t, tau = expected_torques(table, GAINS)
    assert np.array_equal(result["time"], t)
    for name in OUTPUTS:
        np.testing.assert_allclose(result[name], tau[name], rtol=0, atol=1e-10, err_msg=name)


def test_cosim_and_fmpy_give_the_same_torques(pd_fmu, cosim, tmp_path):
    table = trajectory()
    input_csv = write_input_csv(tmp_path / "input.csv", table)
    reference = fmpy_result(pd_fmu, table)

    # The default format (the shortest text that reads back to the same double, as FMPy 0.3.32
    # writes it) loses no bit: it reads back as the 17-digit file does.
    run = cosim_simulate(cosim, pd_fmu, input_csv, tmp_path / "fmpy_format.csv")
    assert run.returncode == 0, run.stderr
    printed = read_result_csv(tmp_path / "fmpy_format.csv")
    assert list(printed) == ["time", *OUTPUTS]

    # Every bit printed: equal to within the last bits of input interpolation and time.
    run = cosim_simulate(cosim, pd_fmu, input_csv, tmp_path / "exact.csv", "--digits", "17")
    assert run.returncode == 0, run.stderr
    exact = read_result_csv(tmp_path / "exact.csv")
    for name in printed:
        assert np.array_equal(printed[name], exact[name]), name
    assert np.array_equal(exact["time"], reference["time"])
    for name in OUTPUTS:
        np.testing.assert_allclose(exact[name], reference[name], rtol=0, atol=EXACT_ATOL,
                                   err_msg=name)


def test_cosim_sets_the_pythonfmu_parameters(pd_fmu, cosim, tmp_path):
    """A changed gain reaches the Python slave: tau1 moves by 10 (q_d1 - q1) with kp1 = 170,
    which is ~1e9 times EXACT_ATOL here, and tau2 stays as it was."""
    table = trajectory()
    input_csv = write_input_csv(tmp_path / "input.csv", table)
    run = cosim_simulate(cosim, pd_fmu, input_csv, tmp_path / "kp1.csv", "--digits", "17",
                         "--param", "kp1=170")
    assert run.returncode == 0, run.stderr
    result = read_result_csv(tmp_path / "kp1.csv")
    _, default = expected_torques(table, GAINS)
    _, changed = expected_torques(table, {**GAINS, "kp1": 170.0})
    assert np.max(np.abs(changed["tau1"] - default["tau1"])) > 0.1
    np.testing.assert_allclose(result["tau1"], changed["tau1"], rtol=0, atol=EXACT_ATOL)
    np.testing.assert_allclose(result["tau2"], default["tau2"], rtol=0, atol=EXACT_ATOL)


def test_cosim_without_libpython_names_the_missing_symbol(pd_fmu, cosim, tmp_path):
    """Why host_env preloads libpython: without it cosim's loader (RTLD_NOW) rejects the binary
    and says which Python symbol is unresolved."""
    table = trajectory()
    input_csv = write_input_csv(tmp_path / "input.csv", table)
    env = {k: v for k, v in os.environ.items() if k != "LD_PRELOAD"}
    run = cosim_simulate(cosim, pd_fmu, input_csv, tmp_path / "out.csv", env=env)
    assert run.returncode != 0
    assert "undefined symbol: Py" in run.stderr or "undefined symbol: _Py" in run.stderr, run.stderr
    assert "PdController.so" in run.stderr, run.stderr
    assert not (tmp_path / "out.csv").exists()


def test_cosim_runs_pythonfmus_own_xml_with_a_warning_and_strict_refuses_it(
        raw_pd_fmu, pd_fmu, cosim, tmp_path):
    """PythonFMU's own XML lacks the InitialUnknowns, which leaves a simulation well defined:
    cosim warns, naming the variable and the rule, and gives the torques of the fixed FMU bit
    for bit; `--strict` refuses it (issue 18)."""
    input_csv = write_input_csv(tmp_path / "input.csv", trajectory())
    run = cosim_simulate(cosim, raw_pd_fmu, input_csv, tmp_path / "raw.csv")
    assert run.returncode == 0, run.stderr
    assert "'tau1'" in run.stderr and "initial-unknowns-complete" in run.stderr, run.stderr
    fixed = cosim_simulate(cosim, pd_fmu, input_csv, tmp_path / "fixed.csv")
    assert fixed.returncode == 0, fixed.stderr
    assert (tmp_path / "raw.csv").read_text() == (tmp_path / "fixed.csv").read_text()
    strict = cosim_simulate(cosim, raw_pd_fmu, input_csv, tmp_path / "strict.csv", "--strict")
    assert strict.returncode == 1
    assert "'tau1'" in strict.stderr and "InitialUnknowns" in strict.stderr, strict.stderr


def parse_variable_table(report):
    """The rows of `cosim inspect`'s variable table as dicts keyed by the header's column names
    (columns are cut at the header's word positions, so empty cells stay empty)."""
    lines = report.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("Variables ("))
    header = lines[start + 1]
    names = header.split()
    offsets = [header.index(f" {n}") + 1 if i else header.index(n) for i, n in enumerate(names)]
    rows = []
    for line in lines[start + 2:]:
        if not line.strip():
            break
        cells = [line[a:b].strip() for a, b in zip(offsets, offsets[1:] + [None])]
        rows.append(dict(zip(names, cells)))
    return rows


def test_cosim_inspect_lists_the_variables_of_the_model_description(pd_fmu, cosim):
    # Opening an FMU loads its binary, so inspect needs libpython as well.
    run = subprocess.run([cosim, "inspect", str(pd_fmu)], capture_output=True, text=True,
                         env=host_env())
    assert run.returncode == 0, run.stderr
    md = read_model_description(str(pd_fmu))
    assert f"Model                {md.modelName}" in run.stdout
    assert f"yes (modelIdentifier {md.coSimulation.modelIdentifier})" in run.stdout
    rows = parse_variable_table(run.stdout)
    assert len(rows) == len(md.modelVariables) == 10
    for row, v in zip(rows, md.modelVariables):
        assert row["name"] == v.name
        assert int(row["vr"]) == v.valueReference, v.name
        assert row["type"] == v.type, v.name
        assert row["causality"] == v.causality, v.name
        assert row["variability"] == v.variability, v.name
        if v.start is None:
            assert row["start"] == "", v.name
        else:
            assert float(row["start"]) == float(v.start), v.name

