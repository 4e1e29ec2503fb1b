"""`cosim ilc` against an independent computation of the paper's experiment.

The reference is written here from the paper, not from the Rust code: the arm of `arm.py`, the
plain static friction map with sgn(0) = 0, classical RK4 at h/4 = 0.25 ms, the torque held over
each 1 ms step, tau_k = v_k + qdd_d(t_k) + Kp e_k + Kv de_k and v <- v + L (de + Lambda e).

The two computations differ only in how the friction discontinuity at a velocity reversal is
integrated (RK4 steps over it, the FMU locates it and may stick). Over the first trials the
arm passes zero velocity only briefly, so the trial errors agree closely. Measured here: relative
differences of about 1e-6 at trial 1, and 2e-3 at trial 100 (a 100-trial run takes a minute in
Python, too slow for a test). The tolerance of 1e-4 over three trials is 100x the measured gap
and far below what a wrong sign, gain or grid offset would give (above 1e-2).
"""

import csv
import math
import pathlib
import subprocess

import numpy as np
import pytest

from arm import PAPER_ARM, coriolis, gravity, mass_matrix

from artifacts import artifact

KP = (160.0, 80.0)
KV = (80.0, 40.0)
L = 6.0
LAMBDA = 7.0 / 3.0
H = 1e-3
SUBSTEPS = 4
TRIALS = 3

FRICTION = {
    "coulomb-viscous": lambda v: v + 2.0 * np.sign(v),
    "stribeck": lambda v: (2.5 + 2.0 * np.exp(-1.5 * abs(v)) + 2.0 * (1.0 - np.exp(-1.5 * abs(v))))
    * np.sign(v),
}


def rhs(x, tau, friction):
    """State derivative of (q1, q2, dq1, dq2) under torque tau."""
    q, dq = x[:2], x[2:]
    tau_f = np.array([friction(dq[0]), friction(dq[1])])
    ddq = np.linalg.solve(mass_matrix(q), tau - coriolis(q, dq) - gravity(q) - tau_f)
    return np.concatenate([dq, ddq])


def desired(t):
    """The paper's q_d = (-cos 2 pi t, cos 2 pi t) and its derivatives."""
    w = 2.0 * math.pi
    c, s = math.cos(w * t), math.sin(w * t)
    return np.array([-c, c]), np.array([w * s, -w * s]), np.array([w * w * c, -w * w * c])


def reference_errors(friction, trials):
    """error_l1 per trial of the independent computation."""
    n = round(1.0 / H)
    v = np.zeros((n + 1, 2))
    hs = H / SUBSTEPS
    errors = []
    for _ in range(trials):
        x = np.array([-1.0, 1.0, 0.0, 0.0])
        e_all, de_all = np.zeros((n + 1, 2)), np.zeros((n + 1, 2))
        for k in range(n + 1):
            qd, dqd, ddqd = desired(k * H)
            e, de = qd - x[:2], dqd - x[2:]
            e_all[k], de_all[k] = e, de
            if k == n:
                break
            tau = v[k] + ddqd + np.array(KP) * e + np.array(KV) * de
            for _ in range(SUBSTEPS):
                k1 = rhs(x, tau, friction)
                k2 = rhs(x + hs / 2 * k1, tau, friction)
                k3 = rhs(x + hs / 2 * k2, tau, friction)
                k4 = rhs(x + hs * k3, tau, friction)
                x = x + hs / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        errors.append(float(np.sum(np.abs(e_all)) * H))
        v += L * (de_all + LAMBDA * e_all)
    return errors


def cosim_errors(fmu_path, friction, out_dir):
    """error_l1 per trial as `cosim ilc` writes them to summary.csv."""
    cosim = str(artifact("ILCOSIM_COSIM"))
    subprocess.run(
        [cosim, "ilc", "--fmu", fmu_path, "--friction", friction, "--trials", str(TRIALS),
         "--out", str(out_dir)],
        check=True, capture_output=True, text=True,
    )
    with open(pathlib.Path(out_dir) / "summary.csv", newline="") as f:
        return [float(row["error_l1"]) for row in csv.DictReader(f)]


def test_reference_arm_is_the_papers():
    """The reference uses the paper's arm (guards against arm.py drifting)."""
    assert PAPER_ARM == {"m1": 6.0, "m2": 4.0, "l1": 0.4, "l2": 0.4, "g": 9.8}


@pytest.mark.parametrize("friction", sorted(FRICTION))
def test_cosim_ilc_matches_independent_reference(fmu_path, friction, tmp_path):
    expected = reference_errors(FRICTION[friction], TRIALS)
    measured = cosim_errors(fmu_path, friction, tmp_path / friction)
    assert len(measured) == TRIALS
    # The paper's first trial (PD feedback alone) has error_l1 near 0.26 in both cases.
    assert 0.25 < expected[0] < 0.27
    for trial, (want, got) in enumerate(zip(expected, measured), start=1):
        assert got == pytest.approx(want, rel=1e-4), f"trial {trial}: cosim {got}, reference {want}"
    # And the learning reduces the error from trial to trial in both computations.
    assert measured[0] > measured[1] > measured[2]
