"""Random voyages: one scenario per seed, obstacles placed as promised, a route on every map."""

import dataclasses
import itertools

import numpy as np
import pytest
from shapely.geometry import LineString, Point, Polygon, box

from autovoyage import InputError, NoPathError
from autovoyage.planning import GlobalPlanner, Map
from autovoyage.sim import random_voyages
from autovoyage.sim.random_voyages import (
    GAP,
    KEEP_OFF,
    LOCAL_KEEP_OFF,
    LOCAL_NEAR,
    LOCAL_PASSAGE,
    LOCAL_SIZE,
    TargetCheck,
    evaluate_random_voyages,
    random_voyage,
)
from autovoyage.sim.scenario import load_scenario
from autovoyage.sim.voyage import simulate_voyage

SEEDS = range(20)


@pytest.fixture(scope="module")
def voyages():
    return {seed: random_voyage(seed) for seed in SEEDS}


@pytest.fixture(scope="module")
def local_voyages():
    return {seed: random_voyage(seed, n_local=2) for seed in SEEDS}


def _route(v):
    world = Map.from_coordinates([list(o) for o in v.obstacles], list(v.boundary))
    return GlobalPlanner(world, v.clearance).plan(np.array(v.start), np.array(v.goal))


def test_same_seed_same_scenario_other_seed_other_map(voyages):
    for seed in (0, 7, 19):
        assert random_voyage(seed) == voyages[seed]
    assert len({v.obstacles for v in voyages.values()}) == len(SEEDS)
    assert [v.name for v in voyages.values()] == [f"random_{s}" for s in SEEDS]


def test_planner_settings_are_those_of_the_complete_scenario(voyages):
    ref = load_scenario("scenarios/complete_fig9_7.toml")
    for v in voyages.values():
        for key in ("clearance", "cell", "acceptance_radius", "local_area", "lam", "dt",
                    "use_global"):  # fmt: skip
            assert getattr(v, key) == getattr(ref, key), key
        assert v.local_obstacles == () and v.moving_obstacles == () and v.map_file is None
        assert v.speed == 0.1 and v.current == (0.0, 0.0) and v.law == "backstepping"


def test_obstacles_convex_apart_inside_and_off_start_and_goal(voyages):
    for v in voyages.values():
        water = box(0.0, 0.0, 30.0, 30.0)
        assert Polygon(v.boundary).equals(water)
        polys = [Polygon(o) for o in v.obstacles]
        assert len(polys) == 8
        for p in polys:
            assert p.is_valid and p.area == pytest.approx(p.convex_hull.area, rel=1e-9)
            xy = np.asarray(p.exterior.coords)
            across = np.max(np.linalg.norm(xy[:, None] - xy[None], axis=-1))
            assert 1.0 <= across <= 4.0
            assert water.buffer(-GAP).covers(p)
            for end in (v.start, v.goal):
                assert p.distance(Point(end)) >= v.clearance + KEEP_OFF
        for a, b in itertools.combinations(polys, 2):
            assert a.distance(b) >= GAP
        assert 15.0 <= np.hypot(*np.subtract(v.goal, v.start)) <= 25.0


def test_global_planner_finds_a_route_for_seeds_0_to_19(voyages):
    for seed, v in voyages.items():
        world = Map.from_coordinates([list(o) for o in v.obstacles], list(v.boundary))
        route = GlobalPlanner(world, v.clearance).plan(np.array(v.start), np.array(v.goal))
        assert route.clearance >= v.clearance - 1e-9, seed
        assert route.length == pytest.approx(v.extra["route_length_m"]), seed
        leg = route.waypoints[1] - route.waypoints[0]
        assert v.heading == pytest.approx(np.arctan2(leg[1], leg[0])), seed  # along leg 1
        assert v.duration >= 2 * route.length / v.speed, seed


def test_simulate_voyage_accepts_a_random_voyage():
    r = simulate_voyage(dataclasses.replace(random_voyage(4), duration=20.0))
    assert r.t[-1] == pytest.approx(20.0) and r.route.shape[0] >= 2


def test_a_draw_without_a_route_is_drawn_again_from_the_derived_seed(monkeypatch):
    plain = random_voyage(5)
    assert plain.extra["attempt"] == 0
    original = GlobalPlanner.plan

    def first_draw_fails(self, p0, pt):  # no route on the draw (5, 0), as if it were walled
        if np.allclose(p0, plain.start):
            raise NoPathError("no route (test)")
        return original(self, p0, pt)

    monkeypatch.setattr(random_voyages.GlobalPlanner, "plan", first_draw_fails)
    again = random_voyage(5)
    assert again.extra["attempt"] == 1 and again.obstacles != plain.obstacles
    assert random_voyage(5) == again  # the retry is deterministic too

    def never(self, p0, pt):
        raise NoPathError("no route (test)")

    monkeypatch.setattr(random_voyages.GlobalPlanner, "plan", never)
    with pytest.raises(InputError, match=r"no route on 25 of 25 draws for seed 5"):
        random_voyage(5)


def test_local_obstacles_are_deterministic_and_keep_the_known_map(voyages, local_voyages):
    for seed in (0, 7, 19):
        assert random_voyage(seed, n_local=2) == local_voyages[seed]
    same_map = 0
    for seed, v in local_voyages.items():
        plain = voyages[seed]
        assert v.name == f"random_{seed}_local2" and len(v.local_obstacles) == 2
        # drawn from streams of their own: the known map, route and settings are unchanged
        # unless the map has no room for them and is drawn again (seed 17: two turns 3.2 m
        # apart on its route)
        if v.extra["attempt"] == plain.extra["attempt"]:
            assert dataclasses.replace(v, local_obstacles=(), name=plain.name) == plain
            same_map += 1
    assert same_map >= 18
    assert len({v.local_obstacles for v in local_voyages.values()}) == len(SEEDS)


def test_local_obstacles_near_the_route_off_its_waypoints_and_passable(local_voyages):
    for seed, v in local_voyages.items():
        route = _route(v)
        line = LineString(route.waypoints)
        known = [Polygon(o) for o in v.obstacles]
        local = [Polygon(o) for o in v.local_obstacles]
        water = box(0.0, 0.0, 30.0, 30.0)
        for p in local:
            assert p.is_valid and p.area == pytest.approx(p.convex_hull.area, rel=1e-9)
            xy = np.asarray(p.exterior.coords)
            across = np.max(np.linalg.norm(xy[:, None] - xy[None], axis=-1))
            assert LOCAL_SIZE[0] <= across <= LOCAL_SIZE[1], seed
            assert p.distance(line) <= LOCAL_NEAR, seed  # the BINN has to react
            for corner in route.waypoints:  # start, goal and the turns
                assert p.distance(Point(corner)) >= LOCAL_KEEP_OFF, seed
            assert water.buffer(-LOCAL_PASSAGE).covers(p), seed
            assert all(p.distance(q) >= LOCAL_PASSAGE for q in known), seed
        assert local[0].distance(local[1]) >= LOCAL_PASSAGE, seed
    # a good part of them lie across the route itself, not only beside it (13 of 40)
    crossing = sum(Polygon(o).intersects(LineString(_route(v).waypoints))
                   for v in local_voyages.values() for o in v.local_obstacles)  # fmt: skip
    assert crossing >= len(SEEDS) // 2


def test_too_many_local_obstacles_are_refused_by_name(monkeypatch):
    monkeypatch.setattr(random_voyages, "MAX_ATTEMPTS", 3)  # fewer hopeless draws: faster
    monkeypatch.setattr(random_voyages, "LOCAL_DRAWS", 2)
    with pytest.raises(InputError, match=r"cannot place `n_local` = 60 local obstacles of 1-2.5 m"
                                         r" within 1 m of the route.*\(3 draws\)"):  # fmt: skip
        random_voyage(0, n_local=60)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"n_obstacles": 400}, r"cannot place `n_obstacles` = 400 obstacles of 1-4 m"),
    ({"distance": (60.0, 70.0)}, r"`distance` = \(60.0, 70.0\) does not fit"),
    ({"law": "lqr"}, r"`law` must be \"backstepping\" or \"pid\", got 'lqr'"),
    ({"speed": 0.0}, r"`speed` must be positive"),
    ({"obstacle_size": (4.0, 1.0)}, r"`obstacle_size` must be"),
    ({"size": (30.0, -1.0)}, r"`size` must be two positive lengths"),
    ({"n_local": -1}, r"`n_local` must be an integer >= 0, got -1"),
    ({"n_local": 1.5}, r"`n_local` must be an integer >= 0, got 1.5"),
])  # fmt: skip
def test_bad_arguments_are_refused_by_name(kwargs, match):
    with pytest.raises(InputError, match=match):
        random_voyage(0, **kwargs)


def test_negative_seed_is_refused():
    with pytest.raises(InputError, match=r"`seed` must be an integer >= 0, got -1"):
        random_voyage(-1)


def test_evaluate_random_voyages_checks_each_seed_against_the_targets():
    (check,) = evaluate_random_voyages([3])
    assert isinstance(check, TargetCheck) and check.name == "random_3"
    assert check.metrics["reached"]
    assert check.missed == random_voyages.check_targets(check.metrics)
