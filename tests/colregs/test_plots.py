"""draw_closest_approaches: the least outline distance, the nearest points and what is drawn."""

from types import SimpleNamespace

import matplotlib.pyplot as plt
import numpy as np
import shapely
from hypothesis import given
from hypothesis import strategies as st

from autovoyage.colregs.cpa import rectangle_outline
from autovoyage.colregs.plots import closest_approaches, draw_closest_approaches
from autovoyage.sim.scenario import MovingObstacleSpec
from autovoyage.vessel.outline import hull_outline


def _passing(offset, heading, t_meet, dt=0.5, n=400):
    """Own ship north at 0.1 m/s; the other crosses its track line at the own position at
    t_meet, on ``heading``, its track shifted ``offset`` sideways."""
    t = np.arange(n) * dt
    eta = np.stack([0.1 * t, 0 * t, 0 * t])
    f = np.array([np.cos(heading), np.sin(heading)])
    meet = np.array([0.1 * t_meet, 0.0]) + offset * np.array([-f[1], f[0]])
    moving = (meet + 0.12 * (t - t_meet)[:, None] * f)[None]
    spec = MovingObstacleSpec(start=tuple(moving[0, 0]), heading=heading, speed=0.12)
    return SimpleNamespace(t=t, eta=eta, moving=moving,
                           scenario=SimpleNamespace(moving_obstacles=(spec,)))


@given(st.floats(2.5, 8.0), st.floats(-np.pi, np.pi), st.floats(40.0, 150.0))
def test_the_closest_approach_is_the_least_outline_distance(offset, heading, t_meet):
    r = _passing(offset, heading, t_meet)
    (a,) = closest_approaches(r)
    spec = r.scenario.moving_obstacles[0]
    ring = rectangle_outline((0.0, 0.0), spec.heading, spec.size)
    every = [shapely.Polygon(hull_outline(r.eta[:, k]).T).distance(
        shapely.Polygon(ring + r.moving[0, k])) for k in range(r.t.size)]  # fmt: skip
    assert a.distance <= min(every) + 1e-9  # no step is closer (the search is not fooled)
    assert np.isclose(a.distance, every[a.step], atol=1e-9)
    assert np.isclose(np.linalg.norm(a.nearest[1] - a.nearest[0]), a.distance, atol=1e-9)
    own = shapely.Polygon(a.own.T)
    other = shapely.Polygon(a.other)
    assert own.distance(shapely.Point(a.nearest[0])) < 1e-9  # the ends lie on the outlines
    assert other.distance(shapely.Point(a.nearest[1])) < 1e-9


def test_draws_both_hulls_the_line_and_the_distance_for_each_vessel():
    r = _passing(3.0, np.pi, 100.0)
    r2 = _passing(5.0, -np.pi / 2, 120.0)
    r.moving = np.concatenate([r.moving, r2.moving])
    r.scenario.moving_obstacles = r.scenario.moving_obstacles + r2.scenario.moving_obstacles
    fig, ax = plt.subplots()
    drawn = draw_closest_approaches(ax, r)
    assert [a.vessel for a in drawn] == [0, 1]
    assert len(ax.patches) == 4  # two hulls per vessel
    texts = [t.get_text() for t in ax.texts]
    assert [t.split(" m")[0] for t in texts] == [f"{a.distance:.2f}" for a in drawn]
    # the map's convention: east on the horizontal axis, north on the vertical
    e, n = ax.lines[0].get_data()
    assert np.allclose(sorted(e), sorted(drawn[0].nearest[:, 1]))
    assert np.allclose(sorted(n), sorted(drawn[0].nearest[:, 0]))
    plt.close(fig)


def test_no_moving_obstacles_draws_nothing():
    r = _passing(3.0, np.pi, 100.0)
    r.moving = np.zeros((0, r.t.size, 2))
    r.scenario.moving_obstacles = ()
    fig, ax = plt.subplots()
    assert draw_closest_approaches(ax, r) == []
    assert not ax.patches
    plt.close(fig)
