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


def test_a_voyage_and_its_summary_import_no_scipy_and_no_solver_front_ends():
    """A C-backend voyage on open water, its summary and the command line's modules need
    neither scipy (0.15 s for scipy.sparse alone) nor OSQP's or qpsolvers' Python packages:
    the LPs go to HiGHS directly and the allocation runs in the generated C."""
    code = (
        "import sys\n"
        "from autovoyage.cli import _parser\n"
        "from autovoyage.sim.report import summarize\n"
        "from autovoyage.sim.scenario import scenario_from_dict\n"
        "from autovoyage.sim.voyage import simulate_voyage\n"
        "doc = {'voyage': {'start': [0.0, 0.0], 'goal': [4.0, 1.0]},\n"
        "       'planner': {'global': False, 'cell': [1.0, 1.0]}}\n"
        "r = simulate_voyage(scenario_from_dict(doc))\n"
        "assert r.reached, r.reason\n"
        "summarize(r)\n"
        "print(sorted({m.split('.')[0] for m in sys.modules} & {'scipy', 'osqp', 'qpsolvers'}))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()  # fmt: skip
    assert out == "[]", out
