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


def _build_dir():
    build = os.environ.get("PROPRIO_BUILD_DIR")
    if not build:
        pytest.skip("PROPRIO_BUILD_DIR not set (CTest sets it)")
    return build


def test_installs_into_a_fresh_virtual_environment_without_network(tmp_path, mixed_dir):
    """A user's venv (made with --system-site-packages, so that Debian's NumPy is seen) gets the
    module with scripts/install-python.sh and runs a detection from anywhere."""
    build = _build_dir()
    venv = tmp_path / "venv"
    p = subprocess.run([sys.executable, "-m", "venv", "--without-pip", "--system-site-packages",
                        str(venv)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    py = str(venv / "bin" / "python")
    script = os.path.join(SOURCE, "scripts", "install-python.sh")
    p = subprocess.run(["bash", script, py, build], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    p = subprocess.run([py, "-c",
                        "import sys, proprio; print(proprio.__file__.startswith(sys.prefix)); "
                        "r = proprio.detect(proprio.Recording.load(sys.argv[1])); "
                        "print(len(r.events) > 0)", mixed_dir],
                       capture_output=True, text=True, env=env, cwd=str(tmp_path))
    assert p.returncode == 0, p.stderr
    assert p.stdout.split() == ["True", "True"]
    # Installed again over itself: still one importable package.
    p = subprocess.run(["bash", script, py, build], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert sorted(os.listdir(venv / "lib" / ("python%d.%d" % sys.version_info[:2]) /
                             "site-packages" / "proprio"))[0] == "__init__.py"


def test_an_interpreter_without_numpy_is_told_at_import(tmp_path):
    """NumPy missing: `import proprio` itself fails, naming the interpreter and the way out."""
    p = subprocess.run([sys.executable, "-c",
                        "import sys; sys.modules['numpy'] = None; import proprio"],
                       capture_output=True, text=True, cwd=str(tmp_path))
    assert p.returncode != 0
    assert "proprio needs NumPy" in p.stderr and sys.executable in p.stderr, p.stderr
    assert "-DPROPRIO_PYTHON=" in p.stderr


def test_install_script_refuses_an_interpreter_without_numpy(tmp_path):
    build = _build_dir()
    venv = tmp_path / "bare"  # no --system-site-packages: Debian's NumPy is not seen
    p = subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    script = os.path.join(SOURCE, "scripts", "install-python.sh")
    p = subprocess.run(["bash", script, str(venv / "bin" / "python"), build],
                       capture_output=True, text=True)
    assert p.returncode == 1 and "cannot import NumPy" in p.stderr, p.stderr
    assert not (venv / "lib" / ("python%d.%d" % sys.version_info[:2]) / "site-packages" /
                "proprio").exists()
