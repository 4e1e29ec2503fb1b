"""The build artifacts the FMPy tests run: each from its environment variable (`cargo xtask
test` sets them all), else from where `cargo xtask fmu` and `cargo build --release -p cosim`
write it under the target directory (`$CARGO_TARGET_DIR`, else `target/`)."""

import os
import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]

# Environment variable: (path under the target directory, the command that builds it).
ARTIFACTS = {
    "ILCOSIM_FMU": ("fmu/TwoLinkArm.fmu", "cargo xtask fmu"),
    "ILCOSIM_CONTROLLER_FMU": ("fmu/IlcController.fmu", "cargo xtask fmu"),
    "ILCOSIM_COSIM": ("release/cosim", "cargo build --release -p cosim"),
}


def artifact(name):
    """The absolute path of artifact `name` (a key of ARTIFACTS); fails the test, naming the
    command that builds it, when the file is not there."""
    relative, build = ARTIFACTS[name]
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR") or REPO / "target")
    path = pathlib.Path(os.environ.get(name) or target / relative).resolve()
    if not path.is_file():
        pytest.fail(f"{path} does not exist: build it with `{build}` (or set {name})")
    return path
