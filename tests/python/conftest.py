"""Shared fixtures of the Python tests: the CLI beside the module, and recordings it wrote.

CTest runs these with PYTHONPATH=build/python and PROPRIO_CLI=the built `proprio` (see
python/CMakeLists.txt); by hand: PYTHONPATH=build/python PROPRIO_CLI=build/bin/proprio
python3 -m pytest tests/python.
"""

import os
import subprocess

import pytest

import proprio


def cli_path():
    path = os.environ.get("PROPRIO_CLI", "")
    if not path or not os.access(path, os.X_OK):
        pytest.fail("PROPRIO_CLI must name the built proprio executable (got %r)" % path)
    return path


def run_cli(*args, check=True):
    """Runs the CLI; returns (stdout, stderr). Fails the test on a non-zero exit if check."""
    p = subprocess.run([cli_path(), *map(str, args)], capture_output=True, text=True)
    if check and p.returncode != 0:
        pytest.fail("proprio %s exited %d: %s" % (" ".join(map(str, args)), p.returncode, p.stderr))
    return p.stdout, p.stderr


@pytest.fixture(scope="session")
def cli():
    return run_cli


def _simulated(tmp_path_factory, name, *args):
    out = tmp_path_factory.mktemp(name) / "rec"
    run_cli("simulate", *args, "--out", out)
    return str(out)


@pytest.fixture(scope="session")
def mixed_dir(tmp_path_factory):
    """30 s of the iiwa 14 with mixed collisions at 1 kHz (the CLI's simulator)."""
    return _simulated(tmp_path_factory, "mixed", "--scenario", "mixed", "--duration", 30,
                      "--seed", 11)


@pytest.fixture(scope="session")
def panda_dir(tmp_path_factory):
    """20 s of the Panda with hard static collisions at 1 kHz."""
    return _simulated(tmp_path_factory, "panda", "--robot", "panda", "--scenario", "hard_static",
                      "--duration", 20, "--seed", 5)


@pytest.fixture(scope="session")
def iiwa():
    return proprio.RobotModel.load("iiwa14")
