"""The BINN at scale: a moving window on long legs, the largest grid, chains, priming progress."""

import numpy as np
import pytest
import shapely
from shapely.geometry import box

from autovoyage import InputError
from autovoyage.planning.binn import LocalPlanner
from autovoyage.planning.binn.planner import MAX_CELLS


def test_a_grid_above_the_largest_is_refused_before_any_work_with_its_sizes():
    with pytest.raises(InputError, match=r"local grid of 2000000 x 256 cells .* exceeds the "
                                         r"largest BINN grid of 1,048,576 cells"):  # fmt: skip
        LocalPlanner([0, 0], [300, 0], cell=(0.5, 0.5), width=1e6, extension=1e6)
    # the largest allowed is a full window: n_across x window <= MAX_CELLS
    assert MAX_CELLS == 1024 * 1024


def test_long_leg_is_planned_in_a_window_that_moves_with_the_vessel():
    # 150 m leg of 0.5 m cells (308 columns), a window of 60: the network never holds more
    # than 20 x 60 cells, yet the plan reaches p_k+1 around an obstacle far down the leg.
    wall = box(100, -3, 102, 1.5)
    lp = LocalPlanner([0, 0], [150, 0], cell=(0.5, 0.5), width=10, extension=2,
                      obstacles=[wall], window=60)  # fmt: skip
    assert lp.windowed and lp.net.z.shape == (20, 60) and lp.grid.leg_shape == (20, 308)
    wp = lp.plan_static([0.0, 0.0], 0.0)
    np.testing.assert_allclose(wp[-1], [150, 0])
    assert not shapely.LineString(wp).intersects(wall)
    assert lp.grid.j0 > 200 and lp.net.z.shape == (20, 60)  # the window has moved on
    steps = np.linalg.norm(np.diff(wp, axis=0), axis=1)
    assert steps[1:-1].max() <= np.hypot(0.5, 0.5) + 1e-9  # centre to neighbouring centre


def test_a_window_over_the_whole_leg_is_the_plain_grid():
    lp = LocalPlanner([0, 0], [40, 0], cell=(1.0, 1.0), width=10, extension=2, window=256)
    assert not lp.windowed and lp.grid.columns is None


def test_a_chain_hands_over_a_straight_run_that_single_decisions_would_make():
    kw = {"cell": (0.5, 0.5), "width": 6, "extension": 1, "obstacles": [box(12, -2.5, 13, 0.5)]}
    single = LocalPlanner([0, 0], [25, 0], **kw).plan_static([0.0, 0.0], 0.0)
    lp = LocalPlanner([0, 0], [25, 0], chain=4, **kw)
    chained = lp.plan_static([0.0, 0.0], 0.0)
    on_single = {tuple(np.round(p, 9)) for p in single}
    assert all(tuple(np.round(p, 9)) in on_single for p in chained)  # a subset of the same path
    assert len(chained) < 0.5 * len(single)
    steps = np.linalg.norm(np.diff(chained, axis=0), axis=1)
    assert steps[1:].max() <= 4 * np.hypot(0.5, 0.5) + 1e-9  # at most 4 cells per decision


def test_priming_reports_its_progress_up_to_the_end():
    calls = []
    LocalPlanner([0, 0], [60, 0], cell=(0.5, 0.5), width=10, extension=2,
                 progress=lambda done, total: calls.append((done, total)))  # fmt: skip
    assert len(calls) >= 3
    assert calls[-1][0] == calls[-1][1] and all(d <= t for d, t in calls)
    assert [d for d, _ in calls] == sorted(d for d, _ in calls)


def test_bad_window_or_chain_is_refused():
    with pytest.raises(InputError, match=r"`window` must be >= 2 columns and `chain` >= 1"):
        LocalPlanner([0, 0], [20, 0], window=1)
