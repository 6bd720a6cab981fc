"""The union of polygons keeps every polygon (``autovoyage.geometry.union_all``).

GEOS' own union lost two of the five zones below (libgeos/geos#965); the checked union
returns GEOS' result untouched where it is right and a snap-rounded one where a piece is
missing.
"""

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from autovoyage.geometry import union_all

# the zones of one COLREG decision (draw 1, sweep-b175.3-k2.00-c+0.11), full precision [m]
ZONES = [
    [
        (-19.110935398959764, 1.3161520498772368),
        (-14.115147512542793, 1.1109609342571023),
        (-14.08231693404357, 1.9102869960838178),
        (-19.078104820460542, 2.1154781117039523)],
    [
        (-20.49321417259866, -0.9284458782764085),
        (-12.921598051945093, -1.2394335331102844),
        (-12.700038160404677, 4.154884924237463),
        (-20.271654281058243, 4.465872579071339)],
    [
        (-20.49321417259866, -0.9284458782764085),
        (-6.041612773183205, -1.5220139562378459),
        (-5.820052881642789, 3.8723045011099018),
        (-20.271654281058243, 4.465872579071339)],
    [
        (2.9508054223673454, -1.891357964354088),
        (11.342596611565277, -2.2360325252665847),
        (11.564156503105693, 3.1582859320811627),
        (3.172365313907761, 3.502960492993659)],
    [
        (-6.041612773183205, -1.5220139562378459),
        (2.9508054223673454, -1.891357964354088),
        (3.01348449016282, -0.3653107635374926),
        (-5.978933705387731, 0.004033244578749651)],
]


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
    pieces = []
    for x, y, length, width, a in rects:
        f, s = np.array([np.cos(a), np.sin(a)]), np.array([-np.sin(a), np.cos(a)])
        c = np.array([x, y])
        pieces.append(shapely.Polygon([c, c + length * f, c + length * f + width * s,
                                       c + width * s]))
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
