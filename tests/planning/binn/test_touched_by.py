"""Obstacle neurons from several geometries: every cell any of them touches, never fewer.

The local planner marks the cells of the COLREG zones and the static obstacles with
``LocalGrid.touched_by``. Through ``shapely.union_all`` (GEOS 3.14.1, shapely 2.2) the five
zones of one overtaken encounter lost two of their rectangles, the corridor ahead of the
own ship among them, and the own ship stepped back into the other vessel's track (contact,
``autovoyage encounters --draw 1``, case sweep-b175.3-k2.00-c+0.11). The geometries are
therefore tested one by one.
"""

import json
from pathlib import Path

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from autovoyage.colregs.cpa import rectangle_outline
from autovoyage.planning.binn import LocalPlanner, MovingObstacle
from autovoyage.planning.binn.grid import LocalGrid

# the zones of that decision (tests/geos_lost_zones.json)
ZONES = json.loads((Path(__file__).resolve().parent.parents[1] / "geos_lost_zones.json").read_text())["zones"]


def _grid():
    return LocalGrid([-8.0, 0.0], [40.0, 0.0], cell=(4.0, 1.0), width=20.0, extension=5.0)


def _each(grid, geoms):
    out = np.zeros(grid.shape, dtype=bool)
    for g in geoms:
        out |= grid.touched_by(g)
    return out


def test_the_zones_that_a_union_dropped_all_mark_their_cells():
    zones = [shapely.Polygon(z) for z in ZONES]
    grid = _grid()
    mask = grid.touched_by(zones)
    assert np.array_equal(mask, _each(grid, zones))
    ahead = grid.cell_of(np.array([4.0, 1.5]))  # inside the corridor ahead (zones[3])
    assert zones[3].intersects(grid.cell_boxes()[ahead]) and mask[ahead]
    # and the planner marks them so (the own ship there, the other vessel astern)
    lp = LocalPlanner([-8.0, 0.0], [40.0, 0.0], cell=(4.0, 1.0), width=20.0, extension=5.0,
                      decision_steps=60)  # fmt: skip
    other = MovingObstacle([-16.6, 1.6], -0.041, 0.2)
    lp.set_moving_obstacles([other], [0.09, 1.51], 0.54, zones=zones)
    assert lp.obstacle[lp.grid.cell_of(np.array([4.0, 1.5]))]


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.floats(-5, 40), st.floats(-9, 9), st.floats(0.1, 12),
                          st.floats(0.1, 6), st.floats(-np.pi, np.pi)), min_size=1, max_size=6))
def test_several_geometries_mark_exactly_the_cells_one_of_them_touches(rects):
    """Random rotated rectangles: the mask of the list is the union of the single masks."""
    geoms = [shapely.Polygon(rectangle_outline((x, y), angle, (length, 2 * half_b)))
             for x, y, length, half_b, angle in rects]
    grid = _grid()
    assert np.array_equal(grid.touched_by(geoms), _each(grid, geoms))
