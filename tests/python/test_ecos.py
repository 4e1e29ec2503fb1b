"""TwoLinkArm.fmu in a third-party co-simulation engine, ecos (`ecospy`, pinned in
tests/requirements.txt; needs Debian's libtbb12, which `cargo xtask setup` installs), against
`cosim simulate` with the same step and parameter.

ecos advances its time by adding the step (t_n = t_{n-1} + h, 0.5000000000000003 after 500
steps of 1 ms) where cosim multiplies (t_n = n h), and the plant's integrator sees those
times, so the two agree to rounding, not to the bit: |q - q_cosim| <= 1e-12 rad (measured
3e-16), far below the 1e-2 rad by which m2 = 3 kg moves q2 from the default m2 = 4 kg, which
shows that ecos applied the parameter set. ecos cannot read the example systems as they are
(see docs/interoperability.md): it rejects ssv:Enumeration and has no Enumeration variables.
"""

import subprocess

import ecospy
import numpy as np

from artifacts import artifact

H = 1e-3
STEPS = 500
OUTPUTS = ("q1", "q2", "dq1", "dq2")


def ecos_run(fmu, parameters):
    """Rows (t, q1, q2, dq1, dq2) at start and after every step."""
    structure = ecospy.EcosSimulationStructure()
    structure.add_model("arm", str(fmu))
    structure.add_parameter_set("p", {f"arm::{k}": v for k, v in parameters.items()})
    rows = []
    with ecospy.EcosSimulation(structure=structure, step_size=H) as sim:
        sim.init(parameter_set="p")
        for k in range(STEPS + 1):
            if k:
                sim.step()
            rows.append([sim.get_time()] + [sim.get_real(f"arm::{n}") for n in OUTPUTS])
        sim.terminate()
    return np.array(rows)


def cosim_run(fmu, parameters, tmp_path):
    out = tmp_path / "cosim.csv"
    args = [str(artifact("ILCOSIM_COSIM")), "simulate", str(fmu), "--stop", str(STEPS * H),
            "--step", str(H), "--out", str(out), "--output-variables", *OUTPUTS]
    for k, v in parameters.items():
        args += ["--param", f"{k}={v}"]
    run = subprocess.run(args, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    return np.genfromtxt(out, delimiter=",", skip_header=1)


def test_ecos_and_cosim_agree_on_the_arm(tmp_path):
    fmu = artifact("ILCOSIM_FMU")
    ecos = ecos_run(fmu, {"m2": 3.0})
    ours = cosim_run(fmu, {"m2": 3.0}, tmp_path)
    assert ecos.shape == ours.shape == (STEPS + 1, 5)
    np.testing.assert_allclose(ecos[:, 0], ours[:, 0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(ecos[:, 1:], ours[:, 1:], rtol=0, atol=1e-12)
    default = cosim_run(fmu, {}, tmp_path)
    assert np.max(np.abs(default[:, 2] - ours[:, 2])) > 1e-2
