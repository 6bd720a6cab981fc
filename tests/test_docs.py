"""The documentation builds with warnings as errors (``make docs`` executes the notebooks too)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_docs_build_without_warnings(tmp_path):
    pytest.importorskip("sphinx")
    pytest.importorskip("numpydoc")
    pytest.importorskip("myst_nb")
    out = tmp_path / "html"
    # The notebooks are executed by tests/test_notebooks.py; here they are rendered unexecuted.
    env = {**os.environ, "AUTOVOYAGE_DOCS_EXECUTE": "0", "MPLBACKEND": "Agg"}
    cmd = [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-E", "-q", "-b", "html",
           "-d", str(tmp_path / "doctrees"), str(ROOT / "docs"), str(out)]  # fmt: skip
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-8000:]

    pathgen = (out / "api" / "pathgen.html").read_text(encoding="utf-8")
    assert 'id="autovoyage.pathgen.StepwisePath"' in pathgen
    assert 'id="autovoyage.pathgen.StepwisePath.extend"' in pathgen
    for stage in ("vessel", "symbolic", "codegen", "planning_global", "planning_binn", "colregs",
                  "pathgen", "control", "allocation", "sim", "tuning", "sweep", "cli", "outputs",
                  "errors"):  # fmt: skip
        assert (out / "api" / f"{stage}.html").is_file(), stage
    rendered = sorted(p.stem for p in (out / "notebooks").glob("*.html"))
    assert rendered == sorted(p.stem for p in (ROOT / "notebooks").glob("[0-9][0-9]_*.py"))
    assert "Verifying the derivations" in (out / "derivations.html").read_text(encoding="utf-8")
    index = (out / "index.html").read_text(encoding="utf-8")
    assert 'href="api/index.html"' in index and 'href="derivations.html"' in index
