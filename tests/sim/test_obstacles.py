"""The static obstacles of a voyage include the land beyond the map's boundary."""

import shapely
from shapely.geometry import Point, box

from autovoyage.planning import Map
from autovoyage.sim.obstacles import static_obstacles


def test_the_land_beyond_the_boundary_is_an_obstacle_and_the_water_is_not():
    world = Map(box(0, 0, 20, 10), (box(5, 4, 6, 5),))
    local = [box(12, 2, 13, 3)]
    union = shapely.union_all(static_obstacles(world, local))
    assert union.contains(Point(-1.0, 5.0)) and union.contains(Point(21.0, 5.0))  # land
    assert union.contains(Point(5.5, 4.5)) and union.contains(Point(12.5, 2.5))  # obstacles
    assert not union.contains(Point(2.0, 2.0))  # open water
    assert abs(union.distance(Point(1.0, 5.0)) - 1.0) < 1e-12  # 1 m from the west edge


def test_open_water_has_only_the_local_obstacles():
    local = [box(0, 0, 1, 1)]
    assert static_obstacles(None, local) == local
