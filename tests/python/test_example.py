"""The example script runs and draws its figure; the package installs with cmake --install."""

import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))


def test_example_script_writes_its_figure(tmp_path, mixed_dir):
    out = tmp_path / "tau.png"
    script = os.path.join(SOURCE, "examples", "python", "detect_and_localize.py")
    p = subprocess.run([sys.executable, script, mixed_dir, "--out", str(out)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "event 1:" in p.stdout and "detected" in p.stdout
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20000


def test_cmake_install_puts_an_importable_package_in_the_prefix(tmp_path):
    build = os.environ.get("PROPRIO_BUILD_DIR")
    if not build:
        pytest.skip("PROPRIO_BUILD_DIR not set (CTest sets it)")
    prefix = tmp_path / "prefix"
    p = subprocess.run(["cmake", "--install", build, "--prefix", str(prefix),
                        "--component", "python"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    site = prefix / "lib" / "python3" / "dist-packages"
    env = dict(os.environ, PYTHONPATH=str(site))
    p = subprocess.run([sys.executable, "-c",
                        "import proprio; print(proprio.__file__); "
                        "print(proprio.RobotModel.load('panda').dof)"],
                       capture_output=True, text=True, env=env, cwd=str(tmp_path))
    assert p.returncode == 0, p.stderr
    lines = p.stdout.split()
    assert lines[0].startswith(str(site)) and lines[1] == "7"
