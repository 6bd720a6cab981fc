"""Scenario, load_scenario, MovingObstacleSpec and random_voyage: InputError for bad values and
bad types (issue 16, item 3), never a TypeError or ValueError from deep inside."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest

from autovoyage import InputError
from autovoyage.colregs.situation import ColregSettings
from autovoyage.sim.random_voyages import random_voyage
from autovoyage.sim.scenario import (
    DT_MAX,
    MovingObstacleSpec,
    Scenario,
    load_scenario,
    scenario_from_dict,
)

ROOT = Path(__file__).resolve().parents[2]
OK = {"start": (0.0, 0.0), "goal": (10.0, 0.0)}
BAD_TYPES = ["1", {"a": 1}, 1j, None, True, math.nan, [1.0]]


@pytest.mark.parametrize("value", BAD_TYPES)
@pytest.mark.parametrize("key", ["heading", "speed", "clearance", "acceptance_radius", "dt",
                                 "duration", "position_noise", "lam"])  # fmt: skip
def test_scenario_scalar_of_bad_type_is_input_error_naming_the_field(key, value):
    with pytest.raises(InputError, match=rf"`{key}` must be"):
        Scenario(**OK, **{key: value})


@pytest.mark.parametrize("value", ["ab", (1.0,), (1.0, "x"), (1.0, math.inf), {"x": 1}, 5, None])
@pytest.mark.parametrize("key", ["start", "goal", "cell", "local_area", "current"])
def test_scenario_pair_of_bad_shape_or_type_is_input_error(key, value):
    kw = {**OK, key: value}
    with pytest.raises(InputError, match=rf"`{key}(\[\d\])?`"):
        Scenario(**kw)


@pytest.mark.parametrize(("kw", "match"), [
    ({"seed": 1.5}, r"`seed` must be a whole number, got 1\.5"),
    ({"seed": -1}, r"`seed` must be >= 0, got -1"),
    ({"window": 256.0}, r"`window` must be a whole number"),
    ({"law": "mpc"}, r"`law` must be \"backstepping\" or \"pid\", got 'mpc'"),
    ({"law": "pd"}, r"got 'pd'; did you mean pid\?"),
    ({"use_global": 1}, r"`use_global` must be true or false, got 1"),
    ({"dropouts": 5}, r"`dropouts` must be a list"),
    ({"dropouts": ((5.0, 2.0),)}, r"`dropouts\[0\]` = \(5\.0, 2\.0\) must be \[t_start, t_end\]"),
    ({"failures": ((7, 1.0),)}, r"thruster index must be 1-6, got 7"),
    ({"failures": 5}, r"`failures` must be a list"),
    ({"failures": tuple((k, 10.0 * k) for k in range(1, 7))},
     r"`failures` takes out all six thrusters \(the last at t = 60 s\)"),
    ({"moving_obstacles": (1, 2)}, r"`moving_obstacles` must be a tuple of MovingObstacleSpec"),
    ({"colregs": {}}, r"`colregs` must be a ColregSettings"),
    # zones as wide as the local area: the own ship could never pass a vessel (1e300: froze)
    ({"colregs": ColregSettings(safety_distance=9.9)},
     r"`colregs.safety_distance` \+ `colregs.margin` = 10\.15 m reaches across half the local"),
    ({"obstacles": 5}, r"`obstacles` must be a list of polygons"),
    ({"obstacles": (((0, 0), (1, 1), (1, 0), (0, 1)),)}, r"`obstacles\[0\]` is not a valid polygon"),
    ({"map_file": 5}, r"`map_file` must be a path string"),
    ({"extra": []}, r"`extra` must be a dict"),
    ({"name": ""}, r"`name` must be a non-empty string"),
    ({"dt": 5.0}, rf"`dt` must be <= {DT_MAX:g} s, got 5\.0"),
    ({"dt": 1e-9}, r"`dt` must be >= 0\.001 s"),
    ({"dt": 0.5, "duration": 0.5}, r"`duration` = 0\.5 s must be longer than the step `dt`"),
    ({"speed": 0.9, "dt": 1.0}, r"moves 0\.9 m, not less than the circle of acceptance"),
    ({"current": (10.0, 10.0)}, r"`current` = \(10\.0, 10\.0\) is a current of 14\.1 m/s"),
    ({"local_area": (1e6, 1e6)}, r"local grid of 1000000 x 256 cells .* 51\.2 GB"),
    ({"goal": (0.0, 0.0)}, r"`goal` = \[0\.0, 0\.0\] is the start `start`"),
    ({"start": (1e300, 0.0)}, r"`start\[0\]` must be <= 1e\+06 m"),
    ({"position_noise": 1e5}, r"`position_noise` must be <= 1 m, got 100000\.0"),
])  # fmt: skip
def test_scenario_bad_value_is_input_error_naming_field_and_value(kw, match):
    with pytest.raises(InputError, match=match):
        Scenario(**{**OK, **kw})


def test_replace_on_a_scenario_is_validated_too():
    scn = Scenario(**OK)
    with pytest.raises(InputError, match=r"`dt` must be a number, got '0\.1'"):
        dataclasses.replace(scn, dt="0.1")


def test_defaults_and_every_committed_scenario_pass_unchanged():
    scn = Scenario(**OK)
    assert (scn.seed, scn.window, scn.cell, scn.dt) == (0, 256, (4.0, 1.0), 0.02)
    for path in sorted((ROOT / "scenarios").glob("*.toml")):
        loaded = load_scenario(path)
        assert dataclasses.replace(loaded) == loaded  # re-validation keeps every value


@pytest.mark.parametrize("path", [5, None, {"a": 1}, 1j])
def test_load_scenario_of_a_non_path_is_input_error(path):
    with pytest.raises(InputError, match=r"`path` must be a path"):
        load_scenario(path)


def test_scenario_from_dict_of_a_non_table_is_input_error():
    with pytest.raises(InputError, match=r"a scenario must be a table of tables, got \[1\]"):
        scenario_from_dict([1])
    with pytest.raises(InputError, match=r"\[voyage\] must be a table, got `voyage` = 5"):
        scenario_from_dict({"voyage": 5})


@pytest.mark.parametrize(("kw", "match"), [
    ({"start": "ab"}, r"`moving obstacle\.start` must be a list of 2"),
    ({"start": (0, 0), "speed": "1"}, r"`moving obstacle\.speed` must be a number, got '1'"),
    ({"start": (0, 0), "speed": -0.1}, r"`moving obstacle\.speed` must be >= 0 m/s"),
    ({"start": (0, 0), "inflate": 0.5}, r"`moving obstacle\.inflate` must be >= 1"),
    ({"start": (0, 0), "size": (1.0, None)}, r"`moving obstacle\.size\[1\]` must be a number"),
    ({"start": (0, 0), "heading": 1e16}, r"`moving obstacle\.heading` must be <= 1000 rad"),
])  # fmt: skip
def test_moving_obstacle_spec_bad_value_is_input_error(kw, match):
    with pytest.raises(InputError, match=match):
        MovingObstacleSpec(**kw)


@pytest.mark.parametrize(("kw", "match"), [
    ({"seed": "3"}, r"`seed` must be an integer >= 0, got '3'"),
    ({"seed": 1.5}, r"`seed` must be an integer >= 0, got 1\.5"),
    ({"seed": 1, "size": "big"}, r"`size` must be two positive lengths \(m\), got 'big'"),
    ({"seed": 1, "size": (30.0, "x")}, r"`size` must be two positive lengths"),
    ({"seed": 1, "n_obstacles": 2.0}, r"`n_obstacles` must be an integer >= 0, got 2\.0"),
    ({"seed": 1, "obstacle_size": ("a", 2)}, r"`obstacle_size` must be \(smallest, largest\)"),
    ({"seed": 1, "distance": {}}, r"`distance` must be \(shortest, longest\)"),
    ({"seed": 1, "speed": 1j}, r"`speed` must be positive \(m/s\), got 1j"),
    ({"seed": 1, "current": "x"}, r"`current` must be two finite numbers"),
    ({"seed": 1, "law": ["pid"]}, r"`law` must be \"backstepping\" or \"pid\""),
    ({"seed": 1, "duration": "10"}, r"`duration` must be positive \(s\) or None, got '10'"),
])  # fmt: skip
def test_random_voyage_bad_argument_is_input_error(kw, match):
    with pytest.raises(InputError, match=match):
        random_voyage(**kw)


def test_unknown_key_of_a_moving_obstacle_names_its_path_with_a_hint():
    doc = {"voyage": {"start": [0, 0], "goal": [5, 5]},
           "moving_obstacles": [{"start": [1, 1], "sped": 0.1}]}  # fmt: skip
    with pytest.raises(InputError, match=r"unknown key `moving_obstacles\[0\]\.sped`; did you "
                                         r"mean speed\?"):  # fmt: skip
        scenario_from_dict(doc)


def test_a_large_safety_distance_needs_a_local_area_wide_enough():
    """The zones reach safety distance + margin either side of a vessel's track: within half
    the local area's width a scenario is accepted; colregs values out of their bounds never."""
    Scenario(**OK, colregs=ColregSettings(safety_distance=9.9), local_area=(40.0, 5.0))
    Scenario(**OK, colregs=ColregSettings(safety_distance=9.9, enabled=False))  # no zones
    for kw in ({"safety_distance": 1e300}, {"tcpa_horizon": math.inf}, {"risk_margin": 2e3},
               {"stand_on_tcpa": 1e300}):
        with pytest.raises(InputError, match=f"colregs.{next(iter(kw))}"):
            ColregSettings(**kw)
