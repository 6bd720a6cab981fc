"""Geographic maps: RFC 7946 lon/lat projected to local NED, the frame member, the CLI."""

import json
from pathlib import Path

import numpy as np
import pyproj
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st
from shapely.geometry import Polygon, box

from autovoyage import InputError
from autovoyage.cli import main
from autovoyage.planning import GlobalPlanner, Map, load_geojson
from autovoyage.planning.global_.geo import LocalProjection
from autovoyage.planning.global_.geojson import write_geojson

GEOD = pyproj.Geod(ellps="WGS84")
R_EARTH = 6371e3  # [m] mean radius, for the sphere's scale formula


def _strict_json(text):
    def refuse(name):
        raise ValueError(f"{name} is not JSON")

    return json.loads(text, parse_constant=refuse)


def _collection(features, frame=None):
    doc = {"type": "FeatureCollection"}
    if frame is not None:
        doc["autovoyage:frame"] = frame
    doc["features"] = [
        {"type": "Feature", "properties": {"role": role} if role else {},
         "geometry": {"type": "Polygon", "coordinates": coords}}
        for coords, role in features
    ]  # fmt: skip
    return doc


def _ring(poly):
    rings = (poly.exterior, *poly.interiors)
    return [[list(xy) for xy in ring.coords] for ring in rings]


CENTRES = st.tuples(st.floats(-179, 179), st.floats(-80, 80))


@given(centre=CENTRES, offsets=st.lists(st.tuples(st.floats(-0.5, 0.5), st.floats(-0.5, 0.5)),
                                        min_size=1, max_size=20))  # fmt: skip
def test_lonlat_to_ned_and_back_to_1e9_deg(centre, offsets):
    proj = LocalProjection(*centre)
    ll = np.array(centre) + np.array(offsets)
    ll[:, 1] = np.clip(ll[:, 1], -89, 89)
    back = proj.to_lonlat(proj.to_ned(ll))
    dlon = (back[:, 0] - ll[:, 0] + 180) % 360 - 180
    assert np.max(np.abs(dlon)) < 1e-9 and np.max(np.abs(back[:, 1] - ll[:, 1])) < 1e-9


@given(centre=CENTRES, bearing=st.floats(0, 360), dist=st.floats(100, 150e3))
def test_distance_and_bearing_from_the_centre_are_geodesic(centre, bearing, dist):
    # azimuthal equidistant: the centre's geodesics map to straight lines of true length
    proj = LocalProjection(*centre)  # (a centre within 1e-6 deg of the equator is put on it)
    lon, lat, _ = GEOD.fwd(proj.lon0, proj.lat0, bearing, dist)
    ned = proj.to_ned([lon, lat])
    assert np.hypot(*ned) == pytest.approx(dist, rel=1e-9)
    angle = np.rad2deg(np.arctan2(ned[1], ned[0])) % 360  # from north towards east
    assert abs((angle - bearing + 180) % 360 - 180) < 1e-6


@pytest.mark.parametrize("d_km", [15, 45, 150])
def test_scale_error_grows_as_the_square_of_the_distance(d_km):
    proj = LocalProjection(10.6, 59.25)
    pts = [GEOD.fwd(10.6, 59.25, az, d_km * 1e3)[:2] for az in range(0, 360, 30)]
    err = proj.scale_error(np.array(pts))
    sphere = (d_km * 1e3) ** 2 / (6 * R_EARTH**2)  # k - 1 = rho^2 / 6 (module docstring)
    assert 0.7 * sphere < err < 1.3 * sphere


def test_geographic_map_keeps_areas_and_its_projection(tmp_path):
    island = Polygon([(10.60, 59.20), (10.63, 59.20), (10.64, 59.23), (10.60, 59.22)])
    water = box(10.5, 59.1, 10.8, 59.35)
    path = tmp_path / "chart.geojson"
    path.write_text(json.dumps(_collection([(_ring(water), "boundary"), (_ring(island), None)])))
    world = load_geojson(path)
    assert world.projection is not None
    area, _ = GEOD.geometry_area_perimeter(island)
    err = world.projection.scale_error(np.array(water.exterior.coords))
    assert world.obstacles[0].area == pytest.approx(abs(area), rel=3 * err + 1e-9)
    back = world.projection.to_lonlat(np.array(world.obstacles[0].exterior.coords))
    np.testing.assert_allclose(back, np.array(island.exterior.coords), atol=1e-9)


def test_write_then_read_gives_the_same_map(tmp_path):
    proj = LocalProjection(10.6, 59.25)
    world = Map(box(-5000, -5000, 5000, 5000), (box(100, 200, 900, 700),), proj)
    write_geojson(world, tmp_path / "geo.geojson")
    again = load_geojson(tmp_path / "geo.geojson")
    # read back in a frame centred on the lon/lat box: the same places to the 1e-7 deg written
    for a, b in ((again.obstacles[0], world.obstacles[0]), (again.boundary, world.boundary)):
        ll_a = again.projection.to_lonlat(np.array(a.exterior.coords))
        ll_b = world.projection.to_lonlat(np.array(b.exterior.coords))
        np.testing.assert_allclose(ll_a, ll_b, atol=1.5e-7)
    local = Map(box(0, 0, 50, 40), (box(10, 10, 20, 20),))
    write_geojson(local, tmp_path / "local.geojson")
    text = (tmp_path / "local.geojson").read_text()
    assert '"autovoyage:frame": "local_ned"' in text
    assert load_geojson(tmp_path / "local.geojson").obstacles[0].equals(local.obstacles[0])


@pytest.mark.parametrize(
    "name", ["global_scenario1", "global_scenario2", "current_course", "binn_maze", "binn_u_shape"]
)
def test_committed_maps_are_local_ned_metres(name):
    data = json.loads(Path(f"scenarios/{name}.geojson").read_text())
    assert data["autovoyage:frame"] == "local_ned"
    world = load_geojson(f"scenarios/{name}.geojson")
    assert world.projection is None
    first = data["features"][0]["geometry"]["coordinates"][0][0]
    assert list(shapely.get_coordinates(world.boundary if data["features"][0].get(
        "properties", {}).get("role") == "boundary" else world.obstacles[0])[0]) == first


def test_metres_without_the_member_are_refused_naming_it(tmp_path):
    path = tmp_path / "m.geojson"
    path.write_text(json.dumps(_collection([(_ring(box(0, 0, 300, 40)), None)])))
    with pytest.raises(InputError, match=r'\(300, 0\).*"autovoyage:frame": "local_ned"') as exc:
        load_geojson(path)
    assert "\n" not in str(exc.value)


def test_unknown_frame_is_refused(tmp_path):
    path = tmp_path / "m.geojson"
    path.write_text(json.dumps(_collection([(_ring(box(0, 0, 3, 4)), None)], frame="enu")))
    with pytest.raises(InputError, match=r'"autovoyage:frame" = \'enu\' is not a known frame'):
        load_geojson(path)


def test_map_too_large_for_one_frame_is_refused(tmp_path):
    path = tmp_path / "m.geojson"
    path.write_text(json.dumps(_collection([(_ring(box(0, 40, 20, 60)), None)])))
    with pytest.raises(InputError, match=r"too large for one local frame"):
        load_geojson(path)


def _chart(tmp_path):
    water = box(10.50, 59.10, 10.70, 59.25)
    islands = [box(10.57, 59.15, 10.63, 59.20), box(10.52, 59.21, 10.55, 59.23)]
    path = tmp_path / "chart.geojson"
    feats = [(_ring(water), "boundary")] + [(_ring(i), None) for i in islands]
    path.write_text(json.dumps(_collection(feats)))
    return path


def test_cli_plan_on_a_chart_takes_lonlat_and_writes_waypoints_lonlat(tmp_path, capsys):
    out = tmp_path / "plan"
    code = main(["plan", str(_chart(tmp_path)), "--start", "10.52,59.17", "--goal", "10.68,59.18",
                 "--clearance", "50", "--out", str(out), "--json"])  # fmt: skip
    assert code == 0
    saved = _strict_json((out / "route.json").read_text())
    assert saved == _strict_json(capsys.readouterr().out)
    ll = np.array(saved["waypoints_lonlat"])
    np.testing.assert_allclose(ll[0], [10.52, 59.17], atol=1e-9)
    np.testing.assert_allclose(ll[-1], [10.68, 59.18], atol=1e-9)
    assert len(ll) == len(saved["waypoints"]) >= 3  # around the island
    assert saved["clearance"] >= 50 * (1 - 1e-9) and saved["frame"]["projection"] == "aeqd"
    assert (out / "route.png").stat().st_size > 10_000


def test_cli_plan_refuses_metres_on_a_chart(tmp_path, capsys):
    code = main(["plan", str(_chart(tmp_path)), "--start", "500,20", "--goal", "10.68,59.18",
                 "--out", str(tmp_path / "out")])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 1 and "`--start` = 500,20 is not LON,LAT" in err and err.count("\n") == 1


def test_cli_plan_takes_negative_numbers_and_writes_null_without_land(tmp_path, capsys):
    path = tmp_path / "open.geojson"
    path.write_text(json.dumps(_collection([(_ring(box(-50, -50, 50, 50)), "boundary")],
                                           frame="local_ned")))  # fmt: skip
    out = tmp_path / "plan"
    assert main(["plan", str(path), "--start", "-30,-30.5", "--goal", "-1e1,40",
                 "--out", str(out)]) == 0  # fmt: skip
    text = (out / "route.json").read_text()
    saved = _strict_json(text)
    assert "Infinity" not in text and saved["clearance"] is None
    assert saved["waypoints"] == [[-30.0, -30.5], [-10.0, 40.0]]


def test_boundary_hole_is_land_and_routed_around():
    hole = box(30, 30, 70, 70)
    world = Map(Polygon(box(0, 0, 100, 100).exterior.coords, [hole.exterior.coords]), ())
    planner = GlobalPlanner(world, 5.0, cache="memory")
    route = planner.plan((10, 50), (90, 50))
    line = shapely.LineString(route.waypoints)
    assert line.distance(hole) >= 5 * (1 - 1e-9) and route.clearance >= 5 * (1 - 1e-9)
    # the shortest way round: p0 -> the hole's inflated corner -> the other corner -> pt
    assert route.length <= 2 * np.hypot(20 + 5, 20 + 5) + 40 + 2 * 5 * np.tan(np.pi / 8) * 2 + 1
    with pytest.raises(InputError, match=r"goal `pt` = \(50, 50\) lies in hole 0 of the boundary"):
        planner.plan((10, 50), (50, 50))
