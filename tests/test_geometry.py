"""The union of polygons keeps every polygon (``autovoyage.geometry.union_all``).

GEOS' own union lost two of the five zones below (libgeos/geos#965); the checked union
returns GEOS' result untouched where it is right and a snap-rounded one where a piece is
missing.
"""

import json
from pathlib import Path

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from autovoyage.colregs.cpa import rectangle_outline
from autovoyage.geometry import union_all

# the zones of that decision (tests/geos_lost_zones.json)
ZONES = json.loads((Path(__file__).resolve().parent / "geos_lost_zones.json").read_text())["zones"]


def test_the_zones_geos_loses_are_all_in_the_checked_union():
    zones = [shapely.Polygon(z) for z in ZONES]
    u = union_all(zones)
    assert shapely.covers(u, shapely.point_on_surface(zones)).all()
    exact = zones[0]
    for z in zones[1:]:
        exact = exact.union(z)  # pairwise: right for these five
    assert abs(u.area - exact.area) < 1e-6 * exact.area


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.floats(-50, 50), st.floats(-50, 50), st.floats(0.1, 20),
                          st.floats(0.1, 5), st.floats(-np.pi, np.pi)), min_size=1, max_size=8))
def test_a_union_covers_every_piece_and_equals_geos_where_geos_is_right(rects):
    pieces = [shapely.Polygon(rectangle_outline((x, y), a, (length, width)))
              for x, y, length, width, a in rects]
    u = union_all(pieces)
    assert shapely.covers(u, shapely.point_on_surface(pieces)).all()
    geos = shapely.union_all(pieces)
    if shapely.covers(geos, shapely.point_on_surface(pieces)).all():
        assert shapely.equals_exact(u, geos, tolerance=0.0)  # bit for bit


def test_the_parts_of_collections_are_checked_one_by_one():
    """The same zones inside one GeometryCollection (a point of the collection is a point of
    one part only) and as MultiPolygons: every part is in the union."""
    zones = [shapely.Polygon(z) for z in ZONES]
    for grouped in ([shapely.GeometryCollection(zones)],
                    [shapely.MultiPolygon(zones[:3]), shapely.MultiPolygon(zones[3:])]):
        u = union_all(grouped)
        assert shapely.covers(u, shapely.point_on_surface(zones)).all()
        assert u.area > 137.0


def test_none_and_empty_inputs_count_for_nothing_and_keep_geos_result():
    a, b = shapely.box(0, 0, 1, 1), shapely.box(1, 0, 2, 1)
    u = union_all([a, None, shapely.Polygon(), b])
    assert shapely.equals_exact(u, shapely.union_all([a, b]), tolerance=0.0)


def test_no_geometries_give_an_empty_union():
    assert union_all([]).is_empty
    assert union_all([None]).is_empty
