"""The example systems in ecos (`ecospy` 0.7.2, pinned in tests/requirements.txt), in the
forms of examples/two_arms/ecos.ssd and examples/ilc_system_ecos.ssd, against `cosim run` on
the same .ssp archive, and driven_arm's torques given to ecos through its API against `cosim
run --input`. docs/interoperability.md says why the examples themselves do not run in ecos;
one test checks that they still fail as documented.

ecos's master (read in its source, simulation.cpp and fixed_step_algorithm.cpp, and checked
here): at initialization it passes every connection's value, outputs to inputs, as often as
there are instances; each step, every instance sets its inputs, steps and reads its outputs;
then the connections pass the values on and every instance sets its inputs and reads its
outputs again. So a component's input over [t_k, t_k+1] is its source's output at t_k, as in
cosim's Jacobi, and the outputs recorded at t_k are read after the inputs of t_k are set, as
in cosim's Gauss-Seidel. It applies one named parameter set, the one given to init().

- two_arms: arm A has no inputs, so both of cosim's algorithms move the arms as ecos does,
  and Gauss-Seidel also reads B's friction torques after its inputs are set: every column
  agrees.
- ilc_system: the controller's torque has direct feedthrough from q, dq, so the motion is
  Jacobi's (the plant gets the torque computed from the previous q), while ecos records the
  torque recomputed from the new q; the motion (q, dq) is compared.

ecos accumulates its time (t_k = t_k-1 + h) where cosim multiplies (t_k = k h), and the FMUs
see those times: the tolerance is 1e-12 (measured: 2e-16 s in t, 1.3e-15 rad/s in dq after
250 steps of 1 ms), far below the effects the tests check the parameters by.
"""

import csv
import pathlib
import subprocess
import zipfile

import ecospy
import numpy as np
import pytest

from artifacts import artifact

REPO = pathlib.Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "examples"
H = 1e-3
STEPS = 250


def pack(directory, name, ssd_text, files):
    """`directory/name` with SystemStructure.ssd and `files` (archive name: path)."""
    archive = pathlib.Path(directory) / name
    with zipfile.ZipFile(archive, "w") as z:
        z.writestr("SystemStructure.ssd", ssd_text)
        for entry, path in files.items():
            z.write(path, entry)
    return str(archive)


def cosim_run(archive, algorithm, out):
    """`cosim run` of `archive` over STEPS steps of H: (header, rows)."""
    run = subprocess.run([str(artifact("ILCOSIM_COSIM")), "run", archive, "--stop", repr(STEPS * H),
                          "--step", repr(H), "--algorithm", algorithm, "--out", str(out)],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], dtype=np.float64)


def ecos_run(archive, parameter_set, columns):
    """ecos on `archive` with `parameter_set`: rows (t, columns...) at start and after every
    step; columns named as cosim names them (`component.variable`)."""
    rows = []
    with ecospy.EcosSimulation(ssp_path=archive, step_size=H) as sim:
        sim.init(parameter_set=parameter_set)
        for k in range(STEPS + 1):
            if k:
                sim.step()
            rows.append([sim.get_time()] + [sim.get_real(c.replace(".", "::", 1)) for c in columns])
        sim.terminate()
    return np.array(rows)


def two_arms(tmp_path):
    plant = artifact("ILCOSIM_FMU")
    return pack(tmp_path, "two_arms_ecos.ssp", (EXAMPLES / "two_arms" / "ecos.ssd").read_text(), {
        "resources/TwoLinkArm.fmu": plant,
        "resources/TwoLinkArmB.fmu": plant,
        "arm_b.ssv": EXAMPLES / "two_arms" / "arm_b.ssv",
    })


def ilc_files():
    return {"resources/TwoLinkArm.fmu": artifact("ILCOSIM_FMU"),
            "resources/IlcController.fmu": artifact("ILCOSIM_CONTROLLER_FMU")}


def test_two_arms_in_ecos_equals_cosim_gauss_seidel(tmp_path):
    archive = two_arms(tmp_path)
    header, ours = cosim_run(archive, "gauss-seidel", tmp_path / "cosim.csv")
    theirs = ecos_run(archive, "arm_b", header[1:])
    assert theirs.shape == ours.shape == (STEPS + 1, 13)
    np.testing.assert_allclose(theirs[:, 0], ours[:, 0], rtol=0, atol=1e-12)
    for j, name in enumerate(header[1:], start=1):
        np.testing.assert_allclose(theirs[:, j], ours[:, j], rtol=0, atol=1e-12, err_msg=name)
    # ecos applied arm_b.ssv: B starts at q2 = 0.5 (the FMU's default is 1), and the arms move.
    b_q2 = header.index("B.q2")
    assert theirs[0, b_q2] == 0.5
    assert np.ptp(ours[:, header.index("B.q1")]) > 1e-3


def test_ilc_system_in_ecos_moves_as_cosim_jacobi(tmp_path):
    archive = pack(tmp_path, "ilc_ecos.ssp", (EXAMPLES / "ilc_system_ecos.ssd").read_text(),
                   ilc_files())
    header, ours = cosim_run(archive, "jacobi", tmp_path / "cosim.csv")
    motion = [n for n in header if n.split(".")[-1] in ("q1", "q2", "dq1", "dq2")
              and n.startswith("plant.")]
    assert len(motion) == 4
    theirs = ecos_run(archive, "initial", motion)
    assert theirs.shape == (STEPS + 1, 5)
    np.testing.assert_allclose(theirs[:, 0], ours[:, 0], rtol=0, atol=1e-12)
    for j, name in enumerate(motion, start=1):
        np.testing.assert_allclose(theirs[:, j], ours[:, header.index(name)], rtol=0, atol=1e-12,
                                   err_msg=name)
    # The controller drives the arm away from its start.
    assert abs(ours[-1, header.index("plant.q1")] - ours[0, header.index("plant.q1")]) > 0.1


def test_the_ecos_form_of_ilc_system_is_the_same_system(tmp_path):
    """Leaving out friction_model = stribeck and renaming the parameter sets changes nothing:
    cosim runs both files to the same bits."""
    variant = pack(tmp_path, "variant.ssp", (EXAMPLES / "ilc_system_ecos.ssd").read_text(),
                   ilc_files())
    original = pack(tmp_path, "original.ssp", (EXAMPLES / "ilc_system.ssd").read_text(),
                    ilc_files())
    for algorithm in ("jacobi", "gauss-seidel"):
        a = cosim_run(variant, algorithm, tmp_path / "variant.csv")
        b = cosim_run(original, algorithm, tmp_path / "original.csv")
        assert a[0] == b[0]
        np.testing.assert_array_equal(a[1], b[1])


@pytest.mark.parametrize("example, files, message", [
    ("two_arms/SystemStructure.ssd", {"arm_b.ssv": "two_arms/arm_b.ssv"},
     "Unknown XML node in ssv:Parameter encountered!"),
    ("ilc_system.ssd", {}, "Unknown XML node in ssv:Parameter encountered!"),
    ("driven_arm.ssd", {}, "No element named: "),
])
def test_ecos_still_refuses_the_examples_as_documented(tmp_path, example, files, message):
    entries = {name: EXAMPLES / path for name, path in files.items()}
    entries.update(ilc_files())
    archive = pack(tmp_path, "example.ssp", (EXAMPLES / example).read_text(), entries)
    with pytest.raises(Exception, match=message):
        with ecospy.EcosSimulation(ssp_path=archive, step_size=H):
            pass


def test_driven_arm_through_the_ecos_api_equals_cosim_run_with_the_csv(tmp_path):
    """ecos cannot read driven_arm.ssd's connections from the system's inputs (above), so the
    torques of driven_arm.csv are given through its API instead: before the step from t_k,
    tau = the CSV interpolated linearly at t_k = k h, as `cosim run --input` sets the system
    inputs. The arm then moves as cosim moves it over 1 s (the ramp at 0.5-0.6 s included)."""
    steps = 1000
    table = np.genfromtxt(EXAMPLES / "driven_arm.csv", delimiter=",", names=True)
    archive = pack(tmp_path, "driven.ssp", (EXAMPLES / "driven_arm.ssd").read_text(),
                   {"resources/TwoLinkArm.fmu": artifact("ILCOSIM_FMU")})
    out = tmp_path / "cosim.csv"
    run = subprocess.run([str(artifact("ILCOSIM_COSIM")), "run", archive, "--input",
                          str(EXAMPLES / "driven_arm.csv"), "--step", repr(H), "--out", str(out)],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    header, ours = rows[0], np.array(rows[1:], dtype=np.float64)
    motion = [f"arm.{n}" for n in ("q1", "q2", "dq1", "dq2")]

    structure = ecospy.EcosSimulationStructure()
    structure.add_model("arm", str(artifact("ILCOSIM_FMU")))
    theirs = []
    with ecospy.EcosSimulation(structure=structure, step_size=H) as sim:
        sim.init()
        for k in range(steps + 1):
            if k:
                sim.step()
            theirs.append([sim.get_time()] + [sim.get_real(c.replace(".", "::")) for c in motion])
            for name, column in (("tau1", "shoulder"), ("tau2", "elbow")):
                sim.set_real(f"arm::{name}", float(np.interp(k * H, table["time"], table[column])))
        sim.terminate()
    theirs = np.array(theirs)
    assert theirs.shape == (steps + 1, 5) and ours.shape[0] == steps + 1
    np.testing.assert_allclose(theirs[:, 0], ours[:, 0], rtol=0, atol=1e-12)
    for j, name in enumerate(motion, start=1):
        np.testing.assert_allclose(theirs[:, j], ours[:, header.index(name)], rtol=0, atol=1e-12,
                                   err_msg=name)
    # The ramp moves the arm: it leaves its start (held against gravity until 0.5 s).
    assert np.ptp(ours[:, header.index("arm.q1")]) > 1e-2
