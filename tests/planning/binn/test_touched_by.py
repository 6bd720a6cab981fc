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
from autovoyage.planning.binn.planner import SLIVER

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


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.floats(-5, 40), st.floats(-9, 9), st.floats(0.1, 12),
                          st.floats(0.1, 6), st.floats(-np.pi, np.pi)), min_size=1, max_size=6),
       st.floats(0.005, 0.5))
def test_with_a_least_overlap_a_cell_is_marked_exactly_when_a_geometry_covers_more(rects, least):
    """Random rotated rectangles and a least overlap [m^2]: a cell counts exactly when one
    geometry overlaps it by more than that (a sliver grazing its corner does not), and
    never unless it counts with any contact."""
    geoms = [shapely.Polygon(rectangle_outline((x, y), angle, (length, 2 * half_b)))
             for x, y, length, half_b, angle in rects]
    grid = _grid()
    mask = grid.touched_by(geoms, min_area=least)
    boxes = grid.cell_boxes()
    want = np.zeros(grid.shape, dtype=bool)
    for g in geoms:
        want |= shapely.area(shapely.intersection(g, boxes)) > least
    assert np.array_equal(mask, want)
    assert not np.any(mask & ~grid.touched_by(geoms))


@given(st.floats(0.02, 0.12), st.floats(1.05, 3.0), st.floats(0.1, 0.95))
def test_a_moving_zone_closes_a_cell_it_reaches_into_not_one_whose_end_it_clips(graze, cover,
                                                                                clip):  # fmt: skip
    """The planner's moving zones: a zone that grazes a neighbour cell's corner by a sliver
    (well inside its safety distance and margin) leaves that cell open, and with it the
    diagonal past it (the corner rule); so does one that clips only the outer quarter of
    its length along the leg (planner.CORE: the own ship's waypoint is the centre); one
    that reaches into its middle half closes it."""
    lp = LocalPlanner([0.0, 0.0], [40.0, 0.0], cell=(4.0, 1.0), width=20.0, extension=5.0,
                      decision_steps=60)  # fmt: skip
    far = [MovingObstacle([500.0, 500.0], 0.0, 0.1)]
    side = lp.grid.cell_of(np.array([20.0, 1.5]))  # beside the own cell (20, 0.5)
    x0, y0, x1, y1 = lp.grid.cell_boxes()[side].bounds
    corner = shapely.Polygon([(x1 - graze, y1), (x1, y1 - graze), (x1 + 3, y1 + 3)])
    assert 0 < corner.intersection(lp.grid.cell_boxes()[side]).area < 0.01  # a sliver
    lp.set_moving_obstacles(far, [20.0, 0.5], 0.0, zones=[corner])
    assert not lp.obstacle[side]
    end = shapely.box(x1 - clip, y0, x1 + 3, y1 + 3)  # x is north, along the leg
    lp.set_moving_obstacles(far, [20.0, 0.5], 0.0, zones=[end])
    assert not lp.obstacle[side]
    overlap = shapely.box(x1 - cover, y0, x1 + 3, y1 + 3)
    lp.set_moving_obstacles(far, [20.0, 0.5], 0.0, zones=[overlap])
    assert lp.obstacle[side]


@given(st.floats(0.05, 1.9), st.floats(-0.9, 0.9))
def test_a_zone_too_thin_to_reach_any_cell_s_middle_still_closes_the_cells_it_crosses(depth,
                                                                                     at):
    """A band across the leg, thinner than the outer quarters of two neighbouring cells
    (less than 2 m of 4 m cells) and lying across their boundary, reaches into neither
    cell's middle half: it closes both all the same, so that no zone goes unseen."""
    lp = LocalPlanner([0.0, 0.0], [40.0, 0.0], cell=(4.0, 1.0), width=20.0, extension=5.0,
                      decision_steps=60)  # fmt: skip
    _, _, x1, _ = lp.grid.cell_boxes()[lp.grid.cell_of(np.array([20.0, 0.5]))].bounds
    edge = x1 + at * min(depth, 2.0 - depth) / 2  # about the boundary, inside both quarters
    band = shapely.box(edge - depth / 2, -30.0, edge + depth / 2, 30.0)
    lp.set_moving_obstacles([MovingObstacle([500.0, 500.0], 0.0, 0.1)], [4.0, 0.5], 0.0,
                            zones=[band])  # fmt: skip
    overlap = shapely.area(shapely.intersection(band, lp.grid.cell_boxes()))
    crossed = overlap > SLIVER * 4.0  # (a sliver of a cell closes it nowhere)
    assert crossed.any() and np.array_equal(lp.obstacle & crossed, crossed)


def test_an_invalid_zone_or_least_overlap_is_a_clear_error():
    """A self-intersecting zone handed to the planner, or a least overlap that is no area,
    is refused with a message that names it, not a GEOS exception from deep inside."""
    import pytest

    from autovoyage.errors import InputError

    lp = LocalPlanner([0.0, 0.0], [40.0, 0.0], cell=(4.0, 1.0), width=20.0, extension=5.0,
                      decision_steps=60)  # fmt: skip
    far = [MovingObstacle([500.0, 500.0], 0.0, 0.1)]
    bowtie = shapely.Polygon([(10, -2), (14, 2), (14, -2), (10, 2)])
    with pytest.raises(InputError, match=r"`zones` \[1\] is not a valid geometry"):
        lp.set_moving_obstacles(far, [0.0, 0.5], 0.0, zones=[shapely.box(20, 1, 22, 3), bowtie])
    for bad in (-1.0, float("nan"), float("inf"), "0.1"):
        with pytest.raises(InputError, match="min_area"):
            _grid().touched_by([shapely.box(0, 0, 1, 1)], min_area=bad)
    for bad in (0.0, 1e-300, 0.005, -0.5, 1.5, float("nan"), True, "0.5"):
        with pytest.raises(InputError, match="along_share"):
            _grid().touched_by([shapely.box(0, 0, 1, 1)], along_share=bad)
        with pytest.raises(InputError, match="along_share"):
            _grid().cell_boxes(bad)
    assert _grid().touched_by([shapely.box(0, 0, 1, 1)], along_share=np.float32(0.5)).shape
