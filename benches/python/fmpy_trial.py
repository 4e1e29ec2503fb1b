"""The Python side of `cargo xtask bench`: what a user who drives TwoLinkArm.fmu from Python
gets, to compare with cosim.

1. ``fmpy.trial_s``: one ILC trial of the paper's experiment (Stribeck friction with
   stick-slip, h = 1 ms, 1000 steps, PD law with current-trial PD feedback, paper gains) driven
   from Python through FMPy's ``FMU2Slave``, the way one writes it by hand: restart by
   ``setFMUstate`` of the state saved after initialization (as ``cosim ilc`` does), then per
   step ``getReal`` (q, q'), the controller in plain Python floats, ``setReal`` (tau),
   ``doStep``; finally the learning update (numpy, vectorized). Median over repetitions of
   trial 1 (v = 0), the trial cosim's benchmark also repeats; its error_l1 is written too, so
   the caller can check that both compute the same trial.
2. ``fmpy.step_ns``: one communication step's calls (setReal, doStep, getReal) on the trivial
   step of the Rust benchmark (frictionless arm without gravity at rest, tau = 0, h = 1 ms).
3. ``fmpy.simulate_s``: ``fmpy.simulate_fmu`` on the FMU's default experiment (0 to 1 s,
   h = 1 ms, no input) recording every Real output, the FMU unpacked and its model
   description read once (passed in, so neither is timed): what the Rust benchmark's
   ``simulate/fmu`` computes for ``cosim simulate``. Median over repetitions; the number of
   rows and the last row are written, so the caller can check that both computed the same.
   ``fmpy.simulate_file_s``: the same from the ``.fmu`` file path, so that each call
   extracts the archive, reads the model description, loads the library and removes the
   extracted files, as a script calling ``simulate_fmu("TwoLinkArm.fmu")`` does (the Rust
   benchmark's ``simulate/fmu_file``); its last row is written too.
4. ``scipy.<case>.*``: right-hand-side evaluations per simulated second that scipy's DOP853
   (``solve_ivp``) needs for 1e-8 absolute accuracy in q on the two runs of
   ``benches/rust/solver_work.rs``, on the same equations written here from the textbook
   model of ``tests/python/arm.py``: rtol = 10^(-k/4), atol = rtol/100, k = 12..52, scanned
   from the tightest tolerance up; the result is the loosest rtol at which it and every tighter
   one stays within 1e-8 at the 10 checkpoints (``t_eval``, dense output, whose extra
   evaluations ``nfev`` counts), against a scipy reference at rtol = 1e-13, atol = 1e-15.
   ``rhs_per_s_no_output`` is the same integration without the checkpoints (the same steps,
   without the dense output's evaluations).
   With ``--rust-solver FILE`` (the Rust benchmark's figures) the largest difference between
   the Rust and the scipy references is written as ``scipy.<case>.reference_diff``: small
   means both solve the same equations.

Results are written as ``key value...`` lines to ``--out``. With ``--trial-only`` only 1. is
measured (row 12's FMPy trial of ``cargo xtask bench --only isolate``).
"""

import argparse
import math
import os
import shutil
import statistics
import sys
import time

import fmpy
import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from scipy.integrate import solve_ivp

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "tests", "python"))
import arm  # noqa: E402  (the independent textbook model of the tests)

H = 1e-3
STEPS = 1000
# The paper's gains: PD-type law L = 6, Lambda = 7/3, feedback Kp = 2 Kv = diag(160, 80).
L, LAMBDA = (6.0, 6.0), (7.0 / 3.0, 7.0 / 3.0)
KP, KV = (160.0, 80.0), (80.0, 40.0)
W = 2.0 * math.pi
ACCURACY = 1e-8
CHECKPOINTS = np.linspace(0.1, 1.0, 10)


class Plant:
    """An initialized FMU2Slave of TwoLinkArm.fmu with the given start values."""

    def __init__(self, unzipped, description, name, values):
        self.vrs = {v.name: v.valueReference for v in description.modelVariables}
        self.fmu = FMU2Slave(
            guid=description.guid,
            unzipDirectory=unzipped,
            modelIdentifier=description.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmu.instantiate()
        for key, value in values.items():
            if isinstance(value, int):
                self.fmu.setInteger([self.vrs[key]], [value])
            else:
                self.fmu.setReal([self.vrs[key]], [value])
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.tau = [self.vrs["tau1"], self.vrs["tau2"]]
        self.out = [self.vrs[n] for n in ("q1", "q2", "dq1", "dq2")]

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def enum_value(description, name, item):
    """The value of enumeration item `item` of variable `name`."""
    variable = next(v for v in description.modelVariables if v.name == name)
    return next(int(it.value) for it in variable.declaredType.items if it.name == item)


def ilc_trial(plant, start, v):
    """One trial from the saved state `start` with learned feedforward v (2 x (N+1)); returns
    error_l1 and the updated v."""
    fmu, tau_vr, out_vr = plant.fmu, plant.tau, plant.out
    fmu.setFMUstate(start)
    e = np.empty((2, STEPS + 1))
    de = np.empty((2, STEPS + 1))
    kp1, kp2 = KP
    kv1, kv2 = KV
    v1, v2 = v[0].tolist(), v[1].tolist()
    for k in range(STEPS + 1):
        t = k * H
        q1, q2, dq1, dq2 = fmu.getReal(out_vr)
        c, s = math.cos(W * t), math.sin(W * t)
        e1, e2 = -c - q1, c - q2
        de1, de2 = W * s - dq1, -W * s - dq2
        e[0, k], e[1, k], de[0, k], de[1, k] = e1, e2, de1, de2
        if k < STEPS:
            a = W * W * c
            fmu.setReal(tau_vr, [v1[k] + a + kp1 * e1 + kv1 * de1, v2[k] - a + kp2 * e2 + kv2 * de2])
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)
    error_l1 = float(np.sum(np.abs(e)) * H)
    learned = v + np.array(L)[:, None] * (de + np.array(LAMBDA)[:, None] * e)
    return error_l1, learned


def bench_trial(unzipped, description, repeats, figures):
    stribeck = enum_value(description, "friction_model", "stribeck")
    plant = Plant(unzipped, description, "ilc", {"friction_model": stribeck, "q1_0": -1.0, "q2_0": 1.0})
    start = plant.fmu.getFMUstate()
    v = np.zeros((2, STEPS + 1))
    times, errors = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        error, _ = ilc_trial(plant, start, v)
        times.append(time.perf_counter() - t0)
        errors.append(error)
    plant.fmu.freeFMUstate(start)
    plant.close()
    assert len(set(errors)) == 1, errors
    figures["fmpy.trial_s"] = [statistics.median(times)]
    figures["fmpy.trial_error_l1"] = [errors[0]]


def bench_step(unzipped, description, steps, figures):
    none = enum_value(description, "friction_model", "none")
    plant = Plant(unzipped, description, "trivial", {"friction_model": none, "g": 0.0})
    fmu, tau_vr, out_vr = plant.fmu, plant.tau, plant.out
    zero = [0.0, 0.0]
    best = math.inf
    t = 0.0  # the instance's time goes on over the repetitions
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(steps):
            fmu.setReal(tau_vr, zero)
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)
            t += H
            fmu.getReal(out_vr)
        best = min(best, (time.perf_counter() - t0) / steps)
    assert fmu.getReal(out_vr) == [-1.0, 1.0, 0.0, 0.0], "the trivial plant moved"
    plant.close()
    figures["fmpy.step_ns"] = [best * 1e9]


def timed_simulations(repeats, run):
    """The median wall time of `repeats` calls of `run`, and the last call's result."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = run()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), result


def bench_simulate(fmu, unzipped, description, repeats, figures):
    """`fmpy.simulate_fmu` on the unpacked FMU with its parsed description, and on the .fmu
    file (extracted, parsed, loaded and removed by each call), all Real outputs recorded."""
    outputs = [v.name for v in description.modelVariables if v.causality == "output" and v.type == "Real"]
    seconds, result = timed_simulations(repeats, lambda: fmpy.simulate_fmu(
        unzipped, model_description=description, output=outputs))
    figures["fmpy.simulate_s"] = [seconds]
    figures["fmpy.simulate_rows"] = [float(len(result))]
    figures["fmpy.simulate_last_row"] = [float(x) for x in result[-1]]
    seconds, result = timed_simulations(repeats, lambda: fmpy.simulate_fmu(fmu, output=outputs))
    figures["fmpy.simulate_file_s"] = [seconds]
    figures["fmpy.simulate_file_last_row"] = [float(x) for x in result[-1]]


def rhs_for(p, tau, friction):
    """x' = f(t, x), x = (q1, q2, q1', q2'): M(q) q'' = tau - C(q, q') q' - G(q) - F(q')."""
    tau = np.asarray(tau, dtype=float)

    def rhs(_t, x):
        q, dq = x[:2], x[2:]
        force = tau - arm.coriolis(q, dq, p) - arm.gravity(q, p)
        if friction is not None:
            force = force - arm.coulomb_viscous(dq, *friction)
        return np.concatenate([dq, np.linalg.solve(arm.mass_matrix(q, p), force)])

    return rhs


#: The runs of benches/rust/solver_work.rs: (parameters, torque, q'(0), friction (fc, fv)).
CASES = {
    "frictionless": (arm.PAPER_ARM, (0.0, 0.0), (0.0, 0.0), None),
    "coulomb_viscous": (dict(arm.PAPER_ARM, g=0.0), (10.0, -10.0), (2.0, -2.0), (2.0, 1.0)),
}


#: scipy's implementation of each of the plant's Runge-Kutta pairs (``solver.method``).
SCIPY_METHODS = {"dop853": "DOP853", "dopri5": "RK45"}


def bench_solver(rust_figures, figures):
    for name, (p, tau, dq0, friction) in CASES.items():
        rhs = rhs_for(p, tau, friction)
        x0 = [-1.0, 1.0, *dq0]

        def solve(method, rtol, atol, **kwargs):
            s = solve_ivp(rhs, (0.0, 1.0), x0, method=method, rtol=rtol, atol=atol, **kwargs)
            assert s.success, s.message
            return s

        reference = solve("DOP853", 1e-13, 1e-15, t_eval=CHECKPOINTS)
        if friction is not None:
            # The smooth segment: no velocity reaches zero.
            assert np.min(np.abs(reference.y[2:])) >= 1.0
        for label, method in SCIPY_METHODS.items():
            chosen = None
            for k in range(52, 11, -1):
                rtol = 10.0 ** (-k / 4.0)
                s = solve(method, rtol, rtol / 100.0, t_eval=CHECKPOINTS)
                error = float(np.max(np.abs(s.y[:2] - reference.y[:2])))
                if error > ACCURACY:
                    break
                chosen = (rtol, error, s.nfev)
            rtol, error, nfev = chosen
            # The same steps without output at the checkpoints.
            plain = solve(method, rtol, rtol / 100.0)
            key = f"scipy.{name}.{label}"
            figures[f"{key}.rtol"] = [rtol]
            figures[f"{key}.error"] = [error]
            figures[f"{key}.rhs_per_s"] = [nfev / 1.0]
            figures[f"{key}.rhs_per_s_no_output"] = [plain.nfev / 1.0]
        rust = rust_figures.get(f"{name}.reference")
        if rust is not None:
            rust_q = np.array(rust).reshape(-1, 2).T
            figures[f"scipy.{name}.reference_diff"] = [float(np.max(np.abs(rust_q - reference.y[:2])))]


def read_figures(path):
    figures = {}
    with open(path) as f:
        for line in f:
            key, *values = line.split()
            figures[key] = [float(v) for v in values]
    return figures


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--fmu", required=True, help="TwoLinkArm.fmu")
    parser.add_argument("--out", required=True, help="file for the figures")
    parser.add_argument("--rust-solver", help="solver_work.txt of the Rust benchmark")
    parser.add_argument("--quick", action="store_true", help="fewer repetitions")
    parser.add_argument("--trial-only", action="store_true", help="only the ILC trial (fmpy.trial_s)")
    args = parser.parse_args()
    description = read_model_description(args.fmu)
    unzipped = extract(args.fmu)
    figures = {}
    try:
        bench_trial(unzipped, description, 3 if args.quick else 15, figures)
        if not args.trial_only:
            bench_step(unzipped, description, 2000 if args.quick else 20000, figures)
            bench_simulate(args.fmu, unzipped, description, 5 if args.quick else 30, figures)
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)
    if not args.trial_only:
        bench_solver(read_figures(args.rust_solver) if args.rust_solver else {}, figures)
    tmp = args.out + ".tmp"
    with open(tmp, "w") as f:
        for key, values in figures.items():
            f.write(key + "".join(f" {v!r}" for v in values) + "\n")
    os.replace(tmp, args.out)
    for key, values in figures.items():
        print(key, *values, file=sys.stderr)


if __name__ == "__main__":
    main()
