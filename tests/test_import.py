"""Importing the package chooses no matplotlib backend (that is the application's call)."""

import subprocess
import sys


def test_import_does_not_choose_a_matplotlib_backend():
    code = ("import matplotlib, autovoyage, autovoyage.sim.report, autovoyage.tuning.report, "
            "autovoyage.planning.binn.plot, autovoyage.planning.global_.plot; "
            "import matplotlib.pyplot; "
            "print(matplotlib.rcParams._get_backend_or_none())")  # fmt: skip
    env = {"PATH": "", "MPLBACKEND": "", "HOME": "/tmp"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True).stdout.strip()  # fmt: skip
    # None: no backend was set by anyone; pyplot resolves one lazily on first use.
    assert out == "None", out
