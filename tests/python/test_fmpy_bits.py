"""`cosim simulate` and `fmpy simulate` with the same settings write the same CSV, value for
value and character for character (issue 18), on a third-party FMU built here: "Mixed"
(c_fmus/mixed.c, compiled against the FMI 2.0 headers that fmi-sys ships) with Real,
Integer and Boolean inputs and outputs.

- by default both record the outputs y (Real), count (Integer) and odd (Boolean), in FMPy's
  column order and number format (the shortest text that reads back to the same double);
- `--output-variables` / `output=[...]` record a local and a parameter as well;
- the same FMU without outputs records what FMPy records then (its first five variables);
- Integer and Boolean inputs from the same CSV reach the FMU (count and odd depend on them,
  and differ from a run without them);
- `--digits 6` writes Reals as C's %g (Python's `%g`), Integers and Booleans unchanged.

The input's discrete changes lie on the communication grid, where FMPy adds no step of its
own (it shortens a step to an input event between two communication points when the FMU can
vary its step size; cosim keeps the grid).
"""

import os
import pathlib
import re
import shutil
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.util import read_csv, write_csv

from artifacts import REPO, artifact

SOURCE = pathlib.Path(__file__).resolve().parent / "c_fmus" / "mixed.c"
GUID = "{6d1b2f1e-6a55-4bfb-9c1a-3c2b7a5e0001}"
STOP = 1.0
STEP = 0.01


def fmi2_headers():
    """The FMI 2.0 headers of the fmi-sys crate the workspace builds with (the version of
    Cargo.lock, as cargo unpacked it under $CARGO_HOME/registry/src)."""
    lock = (REPO / "Cargo.lock").read_text()
    match = re.search(r'name = "fmi-sys"\nversion = "([^"]+)"', lock)
    assert match, "Cargo.lock has no fmi-sys"
    home = pathlib.Path(os.environ.get("CARGO_HOME") or pathlib.Path.home() / ".cargo")
    found = sorted(home.glob(f"registry/src/*/fmi-sys-{match[1]}/fmi-standard2/headers"))
    if not found:
        pytest.fail(f"fmi-sys {match[1]} is not unpacked under {home}: run `cargo fetch`")
    return found[0]


def description(outputs=True):
    """Mixed's modelDescription.xml; without `outputs`, y, count and odd are locals."""
    out = 'causality="output"' if outputs else 'causality="local"'
    structure = """
    <Outputs>
      <Unknown index="2" dependencies="1"/>
      <Unknown index="6" dependencies="5"/>
      <Unknown index="8" dependencies="5 7"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="2"/>
      <Unknown index="6"/>
      <Unknown index="8"/>
    </InitialUnknowns>""" if outputs else ""
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Mixed" guid="{GUID}" generationTool="mixed.c">
  <CoSimulation modelIdentifier="Mixed" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stopTime="{STOP}" stepSize="{STEP}"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" {out} variability="continuous" initial="calculated"><Real/></ScalarVariable>
    <ScalarVariable name="gain" valueReference="2" causality="parameter" variability="fixed"><Real start="1.5"/></ScalarVariable>
    <ScalarVariable name="energy" valueReference="3" causality="local" variability="continuous" initial="calculated"><Real/></ScalarVariable>
    <ScalarVariable name="n" valueReference="0" causality="input" variability="discrete"><Integer start="0"/></ScalarVariable>
    <ScalarVariable name="count" valueReference="1" {out} variability="discrete" initial="calculated"><Integer/></ScalarVariable>
    <ScalarVariable name="b" valueReference="0" causality="input" variability="discrete"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="odd" valueReference="1" {out} variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>{structure}
  </ModelStructure>
</fmiModelDescription>
"""


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    out = tmp_path_factory.mktemp("mixed") / "Mixed.so"
    cc = shutil.which("cc") or pytest.fail("no C compiler `cc` on PATH")
    subprocess.run([cc, "-shared", "-fPIC", "-O1", "-Wall", "-Werror", "-I", str(fmi2_headers()),
                    "-o", str(out), str(SOURCE), "-lm"], check=True)
    return out.read_bytes()


def build(directory, library, outputs=True):
    path = directory / ("Mixed.fmu" if outputs else "MixedNoOutputs.fmu")
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("modelDescription.xml", description(outputs))
        archive.writestr("binaries/linux64/Mixed.so", library)
    return path


@pytest.fixture(scope="module")
def mixed(library, tmp_path_factory):
    return build(tmp_path_factory.mktemp("fmu"), library)


@pytest.fixture
def input_csv(tmp_path):
    """u sampled every 0.1 s (so it is interpolated between samples), n and b switching on
    grid points."""
    path = tmp_path / "input.csv"
    rows = ["time,u,n,b"]
    for i in range(11):
        t = i / 10
        rows.append(f"{t!r},{float(np.sin(3 * t)) + 0.25 * t!r},{2 if t >= 0.5 else 0},{1 if 0.3 <= t < 0.8 else 0}")
    path.write_text("\n".join(rows) + "\n")
    return path


def fmpy_csv(fmu, path, input_csv=None, output=None):
    result = simulate_fmu(str(fmu), start_time=0, stop_time=STOP, output_interval=STEP,
                          input=None if input_csv is None else read_csv(input_csv), output=output)
    write_csv(path, result)
    return path.read_text()


def cosim_csv(fmu, path, *args):
    run = subprocess.run([str(artifact("ILCOSIM_COSIM")), "simulate", str(fmu), "--stop", str(STOP),
                          "--step", str(STEP), "--out", str(path), *map(str, args)],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    return path.read_text()


def test_default_outputs_are_written_as_fmpy_writes_them(mixed, input_csv, tmp_path):
    reference = fmpy_csv(mixed, tmp_path / "fmpy.csv", input_csv)
    written = cosim_csv(mixed, tmp_path / "cosim.csv", "--input", input_csv)
    lines = written.splitlines()
    assert lines[0] == '"time","y","count","odd"'
    assert len(lines) == 102
    assert written == reference
    # The Integer and Boolean inputs matter: without them count and odd differ.
    plain = cosim_csv(mixed, tmp_path / "plain.csv")
    assert plain == fmpy_csv(mixed, tmp_path / "fmpy_plain.csv")
    counts = [line.split(",")[2] for line in (written.splitlines()[-1], plain.splitlines()[-1])]
    # count += n + 1 per step: 100 steps, n = 2 from t = 0.5 (50 steps) -> 200, else 100.
    assert counts == ["200", "100"]
    assert {line.split(",")[3] for line in lines[1:]} == {"True", "False"}


def test_any_variable_is_recorded_in_fmpy_column_order(mixed, input_csv, tmp_path):
    chosen = ["odd", "count", "energy", "gain", "u", "y"]
    reference = fmpy_csv(mixed, tmp_path / "fmpy.csv", input_csv, output=chosen)
    written = cosim_csv(mixed, tmp_path / "cosim.csv", "--input", input_csv,
                        "--output-variables", *chosen)
    assert written.splitlines()[0] == '"time","u","y","gain","energy","count","odd"'
    assert written == reference


def test_an_fmu_without_outputs_records_what_fmpy_records(library, input_csv, tmp_path):
    fmu = build(tmp_path, library, outputs=False)
    reference = fmpy_csv(fmu, tmp_path / "fmpy.csv", input_csv)
    written = cosim_csv(fmu, tmp_path / "cosim.csv", "--input", input_csv)
    assert written.splitlines()[0] == '"time","u","y","gain","energy","n"'
    assert written == reference


def test_digits_write_percent_g(mixed, input_csv, tmp_path):
    full = cosim_csv(mixed, tmp_path / "full.csv", "--input", input_csv)
    short = cosim_csv(mixed, tmp_path / "short.csv", "--input", input_csv, "--digits", "6")
    full_rows = [line.split(",") for line in full.splitlines()[1:]]
    short_rows = [line.split(",") for line in short.splitlines()[1:]]
    for f, s in zip(full_rows, short_rows):
        assert s[0] == f"{float(f[0]):g}" and s[1] == f"{float(f[1]):g}"
        assert s[2:] == f[2:], "Integers and Booleans are written alike"
    assert any(len(f[1]) > len(s[1]) for f, s in zip(full_rows, short_rows))
