"""Fixtures of the FMPy tests: the FMU under test (ILCOSIM_FMU, else target/fmu/TwoLinkArm.fmu,
as `cargo xtask fmu` writes it), its model description and an extracted copy."""

import shutil

import pytest
from fmpy import extract, read_model_description

from artifacts import artifact


@pytest.fixture(scope="session")
def fmu_path():
    """Absolute path of TwoLinkArm.fmu; fails with a hint when it was not built."""
    return str(artifact("ILCOSIM_FMU"))


@pytest.fixture(scope="session")
def model_description(fmu_path):
    """The FMU's model description as FMPy reads it."""
    return read_model_description(fmu_path, validate=False)


@pytest.fixture(scope="session")
def unzipdir(fmu_path):
    """The FMU extracted once per session (removed afterwards)."""
    directory = extract(fmu_path)
    yield directory
    shutil.rmtree(directory, ignore_errors=True)


@pytest.fixture(scope="session")
def solver_rtol(model_description):
    """The FMU's default relative tolerance of its internal integrator (parameter solver.rtol)."""
    for v in model_description.modelVariables:
        if v.name == "solver.rtol":
            return float(v.start)
    pytest.fail("TwoLinkArm.fmu has no parameter solver.rtol")
