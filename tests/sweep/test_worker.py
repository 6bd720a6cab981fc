"""What a worker does: flat rows, and the libraries loaded once per process."""

import os

from autovoyage.sweep.worker import flatten_summary, warm


def test_warm_loads_each_stretch_once_per_process():
    from autovoyage.sim import loop
    from autovoyage.symbolic.closed_loop import LoopOptions

    # the process-wide cache of loaded closed-loop libraries (`_stretch` before issue 19)
    load = getattr(loop, "_loop", None) or loop._stretch
    assert warm((("backstepping", "brorby", "daqp"),)) == os.getpid()
    before = load.cache_info()
    loaded = load(LoopOptions("backstepping", damping="brorby", allocator="daqp"))
    after = load.cache_info()
    assert (after.hits, after.misses) == (before.hits + 1, before.misses)  # no second load
    assert loaded is load(LoopOptions("backstepping", damping="brorby", allocator="daqp"))


def test_summary_flattens_to_scalar_columns():
    row = flatten_summary({"reached": False, "continuity": {"p": 0.0, "psi_d": 1e-9},
                           "targets": {"tau_ratio": [1.0, 2.0, 3.0], "missed": []},
                           "events": [{"t": 0.0}, {"t": 1.0}]})
    assert row == {"reached": False, "continuity.p": 0.0, "continuity.psi_d": 1e-9,
                   "targets.tau_ratio[0]": 1.0, "targets.tau_ratio[1]": 2.0,
                   "targets.tau_ratio[2]": 3.0, "targets.missed": "", "events": 2}
