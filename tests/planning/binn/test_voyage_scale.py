"""The BINN in a voyage on fine cells: no decision storm, a moving window, refusals up front."""

import pytest

from autovoyage import InputError
from autovoyage.sim.scenario import scenario_from_dict
from autovoyage.sim.voyage import simulate_voyage


def _leg(**planner):
    return scenario_from_dict({
        "voyage": {"start": [0.0, 0.0], "goal": [40.0, 0.0], "speed": 0.2},
        "planner": {"global": False, "cell": [0.5, 0.5], "acceptance_radius": 0.3,
                    "local_area": [10.0, 2.0], **planner},
        "simulation": {"duration": 400.0},
    })  # fmt: skip


def test_fine_cells_decide_at_most_once_per_cell_crossed_in_a_moving_window():
    # 40 m of 0.5 m cells (80 crossed), a window of 30 of the leg's 88 columns
    res = simulate_voyage(_leg(window=30), progress=False)
    assert res.reached
    decisions = sum(1 for _, kind, _ in res.events if kind in ("move", "reached", "wait"))
    assert decisions <= 1.2 * 40.0 / 0.5
    assert decisions <= 40.0 / 2.0 + 2  # chains of 4 cells (chain_length 2 m) on open water


def test_a_decision_circle_the_chain_does_not_leave_is_refused_before_the_voyage():
    with pytest.raises(InputError, match=r"decision radius 1 m .* not smaller than the 0.5 m"):
        simulate_voyage(_leg(chain_length=0.5), progress=False)


def test_a_huge_local_area_is_refused_before_the_voyage_with_its_sizes():
    with pytest.raises(InputError, match=r"local grid of 2000000 x 256 cells"):
        simulate_voyage(_leg(local_area=[1e6, 1e6]), progress=False)


@pytest.mark.parametrize("window", [1, 2.5, "x"])
def test_bad_window_key_is_one_line(window):
    with pytest.raises(InputError, match=r"`planner.window`"):
        _leg(window=window)

