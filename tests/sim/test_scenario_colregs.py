import pytest

from autovoyage.errors import InputError
from autovoyage.sim.scenario import scenario_from_dict

BASE = {"voyage": {"start": [0.0, 0.0], "goal": [40.0, 0.0]}, "planner": {"global": False}}


def test_safety_distance_defaults_to_one_metre_and_is_set_in_the_scenario():
    assert scenario_from_dict(BASE).colregs.safety_distance == 1.0
    scn = scenario_from_dict({**BASE, "colregs": {"safety_distance": 1.5, "risk_margin": 0.5,
                                                  "tcpa_horizon": 300, "stand_on_tcpa": 80,
                                                  "margin": 0.1, "enabled": True}})
    c = scn.colregs
    assert (c.safety_distance, c.risk_margin, c.tcpa_horizon, c.stand_on_tcpa, c.margin) == (
        1.5, 0.5, 300.0, 80.0, 0.1)


@pytest.mark.parametrize("table, match", [
    ({"safety_distance": -1.0}, "colregs.safety_distance"),
    ({"tcpa_horizon": 0}, "colregs.tcpa_horizon"),
    ({"enabled": "yes"}, "colregs.enabled"),
    ({"safety": 1.0}, "unknown key `colregs.safety`"),
    ({"risk_margin": "x"}, "colregs.risk_margin"),
])
def test_bad_colregs_values_are_refused_naming_the_key(table, match):
    with pytest.raises(InputError, match=match):
        scenario_from_dict({**BASE, "colregs": table})
