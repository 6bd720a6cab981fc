"""The package installs from a wheel and runs from another folder.

A fresh virtual environment, the wheel built from this tree installed into it (not editable),
and `autovoyage demo` run from an empty folder: the generated C and the scenarios must come
from the installed package data, not from the checkout. To spare downloading the
dependencies again, the fresh environment sees the test environment's packages through a
.pth file (which does not bring the checkout's editable install along).
"""

import json
import os
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_wheel_installs_and_runs_the_demo_from_another_folder(tmp_path):
    wheels = tmp_path / "wheels"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", str(ROOT), "-w",
                    str(wheels)], check=True, cwd=tmp_path)  # fmt: skip
    (wheel,) = wheels.glob("autovoyage-*.whl")
    env_dir = tmp_path / "fresh"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(env_dir)], check=True)
    py = env_dir / "bin" / "python"
    site = subprocess.run([py, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          check=True, capture_output=True, text=True).stdout.strip()  # fmt: skip
    Path(site, "_test_deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    subprocess.run([sys.executable, "-m", "pip", "--python", str(py), "install", "-q",
                    "--no-deps", str(wheel)], check=True)  # fmt: skip
    work = tmp_path / "elsewhere"
    work.mkdir()
    env = {**os.environ, "AUTOVOYAGE_CACHE": str(tmp_path / "cache")}
    for name in ("AUTOVOYAGE_GENERATED", "MPLBACKEND"):  # the CLI picks its own backend
        env.pop(name, None)
    where = subprocess.run([py, "-c", "import autovoyage; print(autovoyage.__file__)"], cwd=work,
                           env=env, check=True, capture_output=True, text=True).stdout  # fmt: skip
    assert Path(where.strip()).is_relative_to(env_dir), where
    proc = subprocess.run([env_dir / "bin" / "autovoyage", "demo", "--out", "out"], cwd=work,
                          env=env, capture_output=True, text=True, timeout=600)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((work / "out" / "summary.json").read_text())
    assert summary["reached"] is True
    assert (work / "out" / "map.png").stat().st_size > 10_000
