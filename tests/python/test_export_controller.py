"""`cosim ilc --export-controller` and examples/ilc_system.ssd (issue 5, the controller as an FMU).

A 5-trial stribeck run exports IlcController.fmu with the feedforward its last trial ran with;
`cosim run examples/ilc_system.ssd` then closes the loop around TwoLinkArm.fmu:

- gauss-seidel reproduces trial 5: error_l1 computed here from the CSV (the definition of
  controller::TrialRecord::metrics, sum over joints j and samples k = 0..N of
  |q_d,j(k h) - q_j(t_k)| h) equals summary.csv's to 1e-9 relative;
- jacobi feeds the controller the plant outputs of the previous communication point: its
  torque at t_k is tau(k, q(t_{k-1}), dq(t_{k-1})), checked here against the controller law
  evaluated independently from the exported memory.json, and the delayed loop tracks worse;
- the exported FMU passes FMPy's validation and carries the run's settings as start values;
- a resumed run and a run stopped by SIGINT export the memory their last trial ran with;
- a run on a CSV trajectory exports a controller that carries it and reproduces that run;
- a bad template, an unwritable target and a trajectory the controller FMU cannot follow are
  refused, naming the problem, before any trial.

Needs ILCOSIM_COSIM, ILCOSIM_FMU and ILCOSIM_CONTROLLER_FMU (set by `cargo xtask test`).
"""

import csv
import json
import math
import pathlib
import re
import shutil
import signal
import subprocess
import time
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu
from scipy.interpolate import CubicSpline

from artifacts import artifact

REPO = pathlib.Path(__file__).resolve().parents[2]
SSD = REPO / "examples" / "ilc_system.ssd"
TRIALS = 5
H = 1e-3
OMEGA = 2 * math.pi
# The paper's gains (cosim ilc has no gain option): Kp = diag(160, 80), Kv = diag(80, 40).
KP, KV = (160.0, 80.0), (80.0, 40.0)


def run(*args):
    return subprocess.run([str(a) for a in args], capture_output=True, text=True)


def read_columns(path):
    data = np.genfromtxt(path, delimiter=",", names=True, deletechars="")
    return {name: data[name] for name in data.dtype.names}


def summary_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def reference(t):
    """q_d, dq_d, ddq_d of the paper's trajectory, per joint (arrays over t)."""
    s, c = np.sin(OMEGA * t), np.cos(OMEGA * t)
    return ((-c, c), (OMEGA * s, -OMEGA * s), (OMEGA**2 * c, -OMEGA**2 * c))


def error_l1(result, n_samples):
    """controller::TrialRecord::metrics: sum_j sum_k |q_d,j(t_k) - q_j(t_k)| h, t_k = k h."""
    t = np.arange(n_samples) * H
    q_d, _, _ = reference(t)
    return sum(float(np.sum(np.abs(q_d[j] - result[f"plant.q{j + 1}"][:n_samples]) * H))
               for j in range(2))


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """The run (5 trials, stribeck) and the system directory: ilc_system.ssd next to
    resources/TwoLinkArm.fmu and the exported resources/IlcController.fmu."""
    cosim, arm = artifact("ILCOSIM_COSIM"), artifact("ILCOSIM_FMU")
    template = artifact("ILCOSIM_CONTROLLER_FMU")
    root = tmp_path_factory.mktemp("export")
    system = root / "system"
    (system / "resources").mkdir(parents=True)
    shutil.copy(SSD, system / "ilc_system.ssd")
    shutil.copy(arm, system / "resources" / "TwoLinkArm.fmu")
    controller = system / "resources" / "IlcController.fmu"
    done = run(cosim, "ilc", "--fmu", arm, "--friction", "stribeck", "--trials", TRIALS,
               "--out", root / "results", "--controller-template", template,
               "--export-controller", controller)
    assert done.returncode == 0, done.stderr
    assert f"written to {controller}" in done.stdout
    return {"cosim": cosim, "arm": arm, "template": template, "root": root,
            "results": root / "results", "system": system, "controller": controller}


@pytest.fixture(scope="module")
def system_runs(exported):
    """`cosim run` of the system under both algorithms, every bit printed."""
    results = {}
    for algorithm in ["gauss-seidel", "jacobi"]:
        out = exported["root"] / f"{algorithm}.csv"
        done = run(exported["cosim"], "run", exported["system"] / "ilc_system.ssd",
                   "--algorithm", algorithm, "--digits", "17", "--out", out)
        assert done.returncode == 0, done.stderr
        results[algorithm] = read_columns(out)
    return results


def exported_memory(fmu):
    with zipfile.ZipFile(fmu) as archive:
        return json.loads(archive.read("resources/memory.json"))


def test_gauss_seidel_reproduces_the_last_trial(exported, system_runs):
    rows = summary_rows(exported["results"] / "summary.csv")
    assert [int(r["trial"]) for r in rows] == list(range(1, TRIALS + 1))
    expected = float(rows[-1]["error_l1"])
    result = system_runs["gauss-seidel"]
    n = int(round(1.0 / H)) + 1
    assert len(result["time"]) == n
    np.testing.assert_allclose(result["time"], np.arange(n) * H, rtol=0, atol=1e-12)
    assert error_l1(result, n) == pytest.approx(expected, rel=1e-9)
    # The exported feedforward is the one trial 5 ran with, not the one learned after it:
    # with the latter (results/memory.json) the loop would run trial 6, whose error differs.
    assert exported_memory(exported["controller"])["trials"] == TRIALS - 1
    first = float(rows[0]["error_l1"])
    assert expected < 0.9 * first, "the run learned (error_l1 fell over the trials)"


def controller_law(memory, q, dq, t):
    """tau_j = v_j(t_k) + ddq_d,j + Kp_j (q_d,j - q_j) + Kv_j (dq_d,j - dq_j) (the controller
    crate's PD-type ILC law), for measured q, dq per joint (arrays over k)."""
    q_d, dq_d, ddq_d = reference(t)
    return [np.asarray(memory["feedforward"][j][:len(t)]) + ddq_d[j]
            + KP[j] * (q_d[j] - q[j]) + KV[j] * (dq_d[j] - dq[j]) for j in range(2)]


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
def test_the_controller_sees_the_current_or_the_previous_outputs(exported, system_runs, algorithm):
    """gauss-seidel: tau at t_k from q(t_k); jacobi: from q(t_{k-1}) (at k = 0 the inputs'
    start values in the SSD, the plant's start state). Up to rounding of cos/sin (numpy vs
    Rust libm: |d tau| <= (Kp + Kv omega + omega^2) * 1e-15 ~ 1e-12)."""
    memory = exported_memory(exported["controller"])
    r = system_runs[algorithm]
    t = r["time"]
    q = [r["plant.q1"], r["plant.q2"]]
    dq = [r["plant.dq1"], r["plant.dq2"]]
    if algorithm == "jacobi":
        start = {"q": (-1.0, 1.0), "dq": (0.0, 0.0)}
        q = [np.concatenate(([start["q"][j]], q[j][:-1])) for j in range(2)]
        dq = [np.concatenate(([start["dq"][j]], dq[j][:-1])) for j in range(2)]
    expected = controller_law(memory, q, dq, t)
    for j in range(2):
        np.testing.assert_allclose(r[f"controller.tau{j + 1}"], expected[j], rtol=1e-12,
                                   atol=1e-9, err_msg=f"{algorithm} tau{j + 1}")


def test_jacobi_delay_changes_the_trial(exported, system_runs):
    """The one-step delay changes tau by about Kp dq h + Kv ddq h (up to ~1 + 3 N.m here),
    which the loop does not correct within the step: the error grows measurably above the
    1e-9 reproduction tolerance, and the torque difference to gauss-seidel is of that order."""
    n = int(round(1.0 / H)) + 1
    gs, jacobi = (error_l1(system_runs[a], n) for a in ["gauss-seidel", "jacobi"])
    assert abs(jacobi - gs) > 1e-3 * gs, (gs, jacobi)
    r = system_runs["gauss-seidel"]
    # The torque change of a one-step delay along the gauss-seidel run, against the estimate
    # Kp max|dq_d| h + Kv max|ddq_d| h of joint 1 (4.2 N.m; the arm tracks q_d to ~0.2 rad).
    delay = max(float(np.max(np.abs(np.diff(r[f"plant.q{j}"]) * KP[j - 1]
                                    + np.diff(r[f"plant.dq{j}"]) * KV[j - 1]))) for j in (1, 2))
    estimate = KP[0] * OMEGA * H + KV[0] * OMEGA**2 * H
    assert estimate / 3 < delay < 3 * estimate, (delay, estimate)
    print(f"error_l1: gauss-seidel {gs:.6e}, jacobi {jacobi:.6e}; "
          f"max one-step torque change {delay:.3f} N.m")


def test_exported_fmu_passes_fmpy_validation_with_the_run_settings(exported):
    fmu = str(exported["controller"])
    assert validate_fmu(fmu) == []
    md = read_model_description(fmu)
    template = read_model_description(str(exported["template"]))
    assert md.guid == template.guid and md.coSimulation.modelIdentifier == "IlcController"
    start = {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter"}
    assert start == {"kp1": KP[0], "kp2": KP[1], "kv1": KV[0], "kv2": KV[1], "h": H,
                     "trajectory": 1.0}
    assert float(md.defaultExperiment.stepSize) == H
    memory = exported_memory(fmu)
    assert memory["settings"]["kp"] == list(KP) and memory["step"] == H
    assert memory["settings"]["extra"]["friction"] == "stribeck"
    # Every other entry is the template's, byte for byte.
    with zipfile.ZipFile(fmu) as out, zipfile.ZipFile(exported["template"]) as tpl:
        kept = [n for n in tpl.namelist() if n not in ("modelDescription.xml",
                                                        "resources/memory.json")]
        assert set(kept) <= set(out.namelist())
        for name in kept:
            assert out.read(name) == tpl.read(name), name


def test_a_resumed_run_exports_the_memory_its_last_trial_ran_with(exported):
    """Resuming the 5-trial memory for one more trial: trial 6 ran with the memory saved
    after trial 5 (results/memory.json), which is exactly what is exported."""
    results = exported["results"]
    saved = json.loads((results / "memory.json").read_text())
    target = exported["root"] / "resumed.fmu"
    done = run(exported["cosim"], "ilc", "--fmu", exported["arm"], "--friction", "stribeck",
               "--trials", TRIALS + 1, "--memory", results / "memory.json",
               "--out", exported["root"] / "resumed", "--controller-template",
               exported["template"], "--export-controller", target)
    assert done.returncode == 0, done.stderr
    assert exported_memory(target) == saved


def test_a_bad_template_is_refused_before_any_trial(exported, tmp_path):
    not_a_zip = tmp_path / "broken.fmu"
    not_a_zip.write_text("not a zip")
    no_binary = tmp_path / "no-binary.fmu"
    with zipfile.ZipFile(exported["template"]) as tpl, zipfile.ZipFile(no_binary, "w") as out:
        for name in tpl.namelist():
            if not name.startswith("binaries/"):
                out.writestr(name, tpl.read(name))
    cases = [(exported["arm"], "modelIdentifier is `TwoLinkArm`, not `IlcController`"),
             (not_a_zip, "not an FMU (zip archive)"),
             (no_binary, "no binaries/linux64/IlcController.so"),
             (tmp_path / "missing.fmu", "cannot read it")]
    for template, message in cases:
        out = tmp_path / f"results-{template.name}"
        done = run(exported["cosim"], "ilc", "--fmu", exported["arm"], "--trials", 1,
                   "--out", out, "--controller-template", template,
                   "--export-controller", tmp_path / "x.fmu")
        assert done.returncode != 0
        assert f"controller template {template}" in done.stderr and message in done.stderr, \
            done.stderr
        assert not (out / "summary.csv").exists(), "no trial ran"
        assert not (tmp_path / "x.fmu").exists()


def test_an_unwritable_target_is_refused_before_any_trial(exported, tmp_path):
    cases = [(tmp_path / "no such dir" / "x.fmu", "cannot create a file in"),
             (tmp_path, "it is a directory")]
    for target, message in cases:
        out = tmp_path / "results"
        done = run(exported["cosim"], "ilc", "--fmu", exported["arm"], "--trials", 1,
                   "--out", out, "--controller-template", exported["template"],
                   "--export-controller", target)
        assert done.returncode != 0
        assert f"cannot write the exported controller {target}" in done.stderr, done.stderr
        assert message in done.stderr, done.stderr
        assert not (out / "summary.csv").exists(), "no trial ran"


def test_a_run_stopped_by_sigint_exports_its_last_completed_trial(exported, tmp_path):
    """SIGINT after a few trials: the run stops after the trial in progress (exit 130), and the
    exported controller reproduces the last row of its summary.csv under gauss-seidel."""
    results = tmp_path / "results"
    system = tmp_path / "system"
    shutil.copytree(exported["system"], system)
    target = system / "resources" / "IlcController.fmu"
    target.unlink()
    process = subprocess.Popen(
        [str(a) for a in (exported["cosim"], "ilc", "--fmu", exported["arm"], "--trials", 1000,
                          "--out", results, "--controller-template", exported["template"],
                          "--export-controller", target)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    summary = results / "summary.csv"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not (
            summary.exists() and len(summary.read_text().splitlines()) >= 3):
        time.sleep(0.02)
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stderr
    rows = summary_rows(summary)
    last = int(rows[-1]["trial"])
    assert 2 <= last < 1000
    assert exported_memory(target)["trials"] == last - 1
    out = tmp_path / "gs.csv"
    done = run(exported["cosim"], "run", system / "ilc_system.ssd", "--algorithm",
               "gauss-seidel", "--digits", "17", "--out", out)
    assert done.returncode == 0, done.stderr
    n = int(round(1.0 / H)) + 1
    assert error_l1(read_columns(out), n) == pytest.approx(float(rows[-1]["error_l1"]), rel=1e-9)


def sampled_trajectory(path):
    """Writes a q_d other than the paper's to `path` at t = k/100: the paper's sinusoids bent by
    0.3 sin^2(pi t) and -0.2 sin^2(2 pi t), which keep q_d(0) = (-1, 1) (the system's start) and
    q_d(1); returns the sample times and values (per joint)."""
    t = np.array([k / 100 for k in range(101)])
    q = (-np.cos(OMEGA * t) + 0.3 * np.sin(math.pi * t) ** 2,
         np.cos(OMEGA * t) - 0.2 * np.sin(OMEGA * t) ** 2)
    path.write_text("time,q1,q2\n" + "".join(
        f"{float(t[k])!r},{float(q[0][k])!r},{float(q[1][k])!r}\n" for k in range(len(t))))
    return t, q


def set_start(ssd_text, name, value):
    """`ssd_text` with the Real start value of the plant parameter `name` replaced."""
    pattern = re.compile(rf'(name="{name}"><ssv:Real value=")[^"]*(")')
    assert pattern.search(ssd_text), name
    return pattern.sub(lambda m: m.group(1) + repr(value) + m.group(2), ssd_text)


def test_a_controller_learned_on_a_csv_trajectory_carries_it_and_reproduces_the_last_trial(
        exported, tmp_path):
    """`--trajectory FILE` with `--export-controller`: the FMU carries FILE byte for byte as
    resources/trajectory.csv and starts with trajectory = csv; in closed loop (gauss-seidel) it
    reproduces the run's last error_l1, computed here against scipy's not-a-knot cubic spline
    through the samples (the interpolation `cosim ilc --trajectory` documents)."""
    trajectory = tmp_path / "q_d.csv"
    t, q = sampled_trajectory(trajectory)
    splines = [CubicSpline(t, q[j], bc_type="not-a-knot") for j in range(2)]
    system = tmp_path / "system"
    shutil.copytree(exported["system"], system)
    target = system / "resources" / "IlcController.fmu"
    target.unlink()
    results = tmp_path / "results"
    trials = 3
    done = run(exported["cosim"], "ilc", "--fmu", exported["arm"], "--friction", "stribeck",
               "--trials", trials, "--trajectory", trajectory, "--out", results,
               "--controller-template", exported["template"], "--export-controller", target)
    assert done.returncode == 0, done.stderr
    with zipfile.ZipFile(target) as archive:
        assert archive.read("resources/trajectory.csv") == trajectory.read_bytes()
    description = read_model_description(str(target))
    variable = next(v for v in description.modelVariables if v.name == "trajectory")
    items = {item.name: int(item.value) for item in variable.declaredType.items}
    assert int(variable.start) == items["csv"]

    # The system starts the plant on q_d(0) and the spline's dq_d(0) (what cosim ilc does).
    ssd = system / "ilc_system.ssd"
    text = ssd.read_text()
    for j in range(2):
        text = set_start(text, f"q{j + 1}_0", float(splines[j](0.0)))
        text = set_start(text, f"dq{j + 1}_0", float(splines[j](0.0, 1)))
    ssd.write_text(text)
    out = tmp_path / "gs.csv"
    done = run(exported["cosim"], "run", ssd, "--algorithm", "gauss-seidel", "--digits", "17",
               "--out", out)
    assert done.returncode == 0, done.stderr
    result = read_columns(out)
    n = int(round(1.0 / H)) + 1
    t_k = np.arange(n) * H
    sampled = sum(float(np.sum(np.abs(splines[j](t_k) - result[f"plant.q{j + 1}"][:n]) * H))
                  for j in range(2))
    rows = summary_rows(results / "summary.csv")
    assert len(rows) == trials
    assert sampled == pytest.approx(float(rows[-1]["error_l1"]), rel=1e-9)
    # The controller followed the sampled q_d: its torques are the law with scipy's spline
    # q_d, dq_d, ddq_d and the exported feedforward (the paper's ddq_d alone differs by up
    # to ~10 N.m from the spline's here).
    v = exported_memory(target)["feedforward"]
    q, dq = ([result[f"plant.{x}{j + 1}"][:n] for j in range(2)] for x in ("q", "dq"))
    for j in range(2):
        expected = (np.asarray(v[j][:n]) + splines[j](t_k, 2)
                    + KP[j] * (splines[j](t_k) - q[j]) + KV[j] * (splines[j](t_k, 1) - dq[j]))
        np.testing.assert_allclose(result[f"controller.tau{j + 1}"][:n], expected, rtol=1e-12,
                                   atol=1e-9, err_msg=f"tau{j + 1}")


def test_an_export_the_controller_fmu_cannot_follow_is_refused_before_any_trial(exported,
                                                                                 tmp_path):
    """A CSV trajectory of three joints, and a template of a version without the `csv`
    trajectory item: refused, naming the problem, before any trial."""
    t = [k / 10 for k in range(11)]
    three = tmp_path / "three.csv"
    three.write_text("time,q1,q2,q3\n" + "".join(f"{x!r},-1,1,{x!r}\n" for x in t))
    two = tmp_path / "two.csv"
    sampled_trajectory(two)
    old = tmp_path / "old.fmu"
    with zipfile.ZipFile(exported["template"]) as src, zipfile.ZipFile(old, "w") as dst:
        for entry in src.infolist():
            data = src.read(entry)
            if entry.filename == "modelDescription.xml":
                xml = data.decode()
                dropped = re.sub(r'<Item name="csv"[^>]*/>', "", xml)
                assert dropped != xml, "the template has the csv item"
                data = dropped.encode()
            dst.writestr(entry, data)
    for trajectory, template, message in [
            (three, exported["template"], "3 joint(s); the controller FMU has two"),
            (two, old, "has no item `csv`")]:
        out = tmp_path / "results"
        done = run(exported["cosim"], "ilc", "--fmu", exported["arm"], "--trials", 1,
                   "--trajectory", trajectory, "--out", out, "--controller-template", template,
                   "--export-controller", tmp_path / "x.fmu")
        assert done.returncode != 0
        assert message in done.stderr, done.stderr
        assert not (out / "summary.csv").exists(), "no trial ran"
