"""Every bad-file case of issue 16 in scenarios, gains files and maps, through the CLI.

Each case is one file with one fault; the property: exit status 1, exactly one stderr line
``autovoyage: error: ...`` that names the key (or the file and place) and the bad value, no
traceback, no warning printed before it, and nothing simulated (refused at load).
"""

from __future__ import annotations

import json
import re
import warnings
from pathlib import Path

import pytest

from autovoyage.cli import main

ROOT = Path(__file__).resolve().parents[2]
MAP1 = ROOT / "scenarios" / "global_scenario1.geojson"

BASE = f"""[map]
file = "{MAP1}"
[voyage]
start = [0.0, 12.0]
goal = [30.0, 30.0]
[simulation]
duration = 2.0
"""
NO_MAP = """[voyage]
start = [0.0, 0.0]
goal = [20.0, 0.0]
[planner]
global = false
[simulation]
duration = 2.0
"""


def _cli(argv: list[str], capsys: pytest.CaptureFixture) -> tuple[int, str]:
    capsys.readouterr()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a warning before the error line fails the case
        rc = main(argv)
    return rc, capsys.readouterr().err


def _one_line(rc: int, err: str, match: str) -> None:
    assert rc == 1, err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("autovoyage: error: "), err
    assert re.search(match, lines[0]), lines[0]


SCENARIO_CASES = [
    # (name, TOML text, message pattern)
    ("dropouts = 5", NO_MAP + "[sensors]\ndropouts = 5\n",
     r"`sensors\.dropouts` must be a list of \[t_start, t_end\] windows, got 5"),
    ("failures = 5", NO_MAP + "[thrusters]\nfailures = 5\n",
     r"`thrusters\.failures` must be a list of \[thruster, t\] pairs, got 5"),
    ("failures index 2.5", NO_MAP + "[thrusters]\nfailures = [[2.5, 1.0]]\n",
     r"`thrusters\.failures\[0\]`: thruster index must be 1-6, got 2\.5"),
    ("moving_obstacles = [1, 2]", "moving_obstacles = [1, 2]\n" + NO_MAP,
     r"`moving_obstacles` must be an array of tables .* got \[1, 2\]"),
    ("moving obstacle speed string", NO_MAP + '[[moving_obstacles]]\nstart = [5, 5]\nspeed = "fast"\n',
     r"`moving_obstacles\[0\]\.speed` must be a number, got 'fast'"),
    ("seed = -1", NO_MAP + "[sensors]\nseed = -1\n", r"`sensors\.seed` must be >= 0, got -1"),
    ("seed = 1.5", NO_MAP + "[sensors]\nseed = 1.5\n",
     r"`sensors\.seed` must be a whole number, got 1\.5"),
    ("window = 256.0", NO_MAP.replace("global = false", "global = false\nwindow = 256.0"),
     r"`planner\.window` must be a whole number, got 256\.0"),
    ("speed = true", NO_MAP.replace("goal = [20.0, 0.0]", "goal = [20.0, 0.0]\nspeed = true"),
     r"`voyage\.speed` must be a number, got True"),
    ("heading string", NO_MAP.replace("goal = [20.0, 0.0]", 'goal = [20.0, 0.0]\nheading = "1"'),
     r"`voyage\.heading` must be a number, got '1'"),
    ("current element", NO_MAP + '[environment]\ncurrent = [0.01, "x"]\n',
     r"`environment\.current\[1\]` must be a number, got 'x'"),
    ("current [10, 10]", NO_MAP + "[environment]\ncurrent = [10.0, 10.0]\n",
     r"`environment\.current` = \[10\.0, 10\.0\] is a current of 14\.1 m/s, faster than"),
    ("current nan", NO_MAP + "[environment]\ncurrent = [nan, 0.0]\n",
     r"`environment\.current\[0\]` must be a finite number, got nan"),
    ("inline obstacles with file", BASE.replace(
        "[voyage]", "obstacles = [[[1.5, 20.5], [3.5, 20.5], [3.5, 23.0]]]\n[voyage]"),
     r"`map\.file` and `map\.obstacles` conflict"),
    ("boundary with file", BASE.replace(
        "[voyage]", "boundary = [[0, 0], [50, 0], [50, 50], [0, 50]]\n[voyage]"),
     r"`map\.file` and `map\.boundary` conflict"),
    ("ragged obstacle", NO_MAP.replace("[voyage]", "[map]\nlocal_obstacles = [[[5, 1], [6, 1]]]\n[voyage]"),
     r"`map\.local_obstacles\[0\]` must be a polygon of at least 3 points"),
    ("self-intersecting obstacle", NO_MAP.replace(
        "[voyage]", "[map]\nlocal_obstacles = [[[5, 1], [7, 3], [7, 1], [5, 3]]]\n[voyage]"),
     r"`map\.local_obstacles\[0\]` is not a valid polygon: Self-intersection"),
    ("dt = 5", NO_MAP + "dt = 5.0\n", r"`simulation\.dt` must be <= 1 s, got 5\.0"),
    ("dt = 1e-9", NO_MAP + "dt = 1e-9\n", r"`simulation\.dt` must be >= 0\.001 s, got 1e-09"),
    ("dt > duration", NO_MAP.replace("duration = 2.0", "duration = 0.5\ndt = 1.0"),
     r"`simulation\.duration` = 0\.5 s must be longer than the step `simulation\.dt` = 1 s"),
    ("duration = inf", NO_MAP.replace("duration = 2.0", "duration = inf"),
     r"`simulation\.duration` must be a finite number, got inf"),
    ("duration = 0", NO_MAP.replace("duration = 2.0", "duration = 0"),
     r"`simulation\.duration` must be > 0 s, got 0"),
    ("local_area [1e6, 1e6]", NO_MAP.replace("global = false", "global = false\nlocal_area = [1e6, 1e6]"),
     r"local grid of 1000000 x 256 cells .* about 51\.2 GB at 200 B per cell"),
    ("cells too small", NO_MAP.replace("global = false", "global = false\ncell = [0.001, 0.001]"),
     r"local grid of 20000 x 256 cells \(0\.001 m x 0\.001 m cells"),
    ("start == goal", NO_MAP.replace("goal = [20.0, 0.0]", "goal = [0.0, 0.0]"),
     r"`voyage\.goal` = \[0\.0, 0\.0\] is the start `voyage\.start`"),
    ("unknown key with a hint", BASE + "[planner]\nclearence = 1.0\n",
     r"unknown key `planner\.clearence`; did you mean clearance\?"),
    ("unknown table with a hint", NO_MAP + "[sensor]\nseed = 1\n",
     r"unknown table or key `sensor`; did you mean \[sensors\]\?"),
    ("a table as a number", NO_MAP.replace("[simulation]", "[simulation.dt]\nx = 1\n[simulation]"),
     r"`simulation\.dt` must be a number, got \{'x': 1\}"),
    ("bad TOML", NO_MAP + "dt = = 1\n", r"is not valid TOML: Invalid value \(at line 8, column 6\)"),
    ("a 5000-digit integer", NO_MAP.replace("[simulation]", "[simulation]\nseed = " + "9" * 5000),
     r"holds a number too long to read \(more than \d+ digits\)"),
]  # fmt: skip


@pytest.mark.parametrize(("text", "match"), [c[1:] for c in SCENARIO_CASES],
                         ids=[c[0] for c in SCENARIO_CASES])  # fmt: skip
def test_bad_scenario_is_one_line_naming_key_and_value(text, match, tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    rc, err = _cli(["simulate", str(path), "--out", str(tmp_path / "out")], capsys)
    _one_line(rc, err, match)
    assert not (tmp_path / "out" / "summary.json").exists()


def test_scenario_that_is_not_utf8_names_the_file_and_byte(tmp_path, capsys):
    path = tmp_path / "latin1.toml"
    path.write_bytes(NO_MAP.replace("[voyage]", "# Brørby\n[voyage]").encode("latin-1"))
    rc, err = _cli(["simulate", str(path), "--out", str(tmp_path / "out")], capsys)
    _one_line(rc, err, rf"scenario {re.escape(str(path))} is not UTF-8 text: byte 0xf8 at "
                       r"offset 4; save it as UTF-8")  # fmt: skip


GAINS_CASES = [
    ('K1 = "abc"', '[backstepping]\nK1 = "abc"\n',
     r"\[backstepping\]: gain `K1` must be 3 finite numbers \(a diagonal\), got 'abc'"),
    ("ragged K1", "[backstepping]\nK1 = [[0.1, 0.1], 0.1, 0.1]\n",
     r"gain `K1` must be 3 finite numbers \(a diagonal\), got \[\[0\.1, 0\.1\], 0\.1, 0\.1\]"),
    ("short K2", "[backstepping]\nK2 = [1.0, 2.0]\n", r"gain `K2` must be 3 finite numbers"),
    ('kappa1 = "x"', '[backstepping]\nkappa1 = "x"\n', r"gain `kappa1` must be >= 0 .* got 'x'"),
    ("mu = [1, 2]", "[backstepping]\nmu = [1, 2]\n", r"gain `mu` must be >= 0 .* got \[1, 2\]"),
    ("mu = true", "[backstepping]\nmu = true\n", r"gain `mu` must be >= 0 .* got True"),
    ('t_resume = "2"', '[observer]\nt_resume = "2"\n',
     r"\[observer\]: gain `t_resume` must be positive .* got '2'"),
    ("Kp = {a = 1}", "[pid]\nKp = {a = 1}\n", r"\[pid\]: gain `Kp` must be 3 finite numbers .* \{'a': 1\}"),
    ("huge K2", "[backstepping]\nK2 = [1e300, 1.0, 1.0]\n", r"gain `K2` must be at most 1e\+06"),
    ("[backsteping]", "[backsteping]\nK1 = [0.1, 0.1, 0.1]\n",
     r"unknown table `\[backsteping\]`; did you mean \[backstepping\]\?"),
    ("unknown gain", "[pid]\nKpp = [1.0, 1.0, 1.0]\n",
     r"unknown key\(s\) \['Kpp'\] in \[pid\]; did you mean Kp\?"),
    ("bad TOML", "[pid]\nKp = 1.0.0\n", r"gains file .* is not valid TOML: .*\(at line 2, column"),
]  # fmt: skip


@pytest.mark.parametrize(("text", "match"), [c[1:] for c in GAINS_CASES],
                         ids=[c[0] for c in GAINS_CASES])  # fmt: skip
def test_bad_gains_file_is_one_line_naming_table_gain_and_value(text, match, tmp_path, capsys):
    scenario, gains = tmp_path / "ok.toml", tmp_path / "gains.toml"
    scenario.write_text(NO_MAP)
    gains.write_text(text)
    rc, err = _cli(["simulate", str(scenario), "--gains", str(gains), "--out",
                    str(tmp_path / "out")], capsys)  # fmt: skip
    _one_line(rc, err, match)


def test_gains_file_that_is_not_utf8_names_the_file_and_byte(tmp_path, capsys):
    scenario, gains = tmp_path / "ok.toml", tmp_path / "gains.toml"
    scenario.write_text(NO_MAP)
    gains.write_bytes(b"[pid]\n# \xe9\nKp = [1.0, 1.0, 1.0]\n")
    rc, err = _cli(["simulate", str(scenario), "--gains", str(gains)], capsys)
    _one_line(rc, err, r"gains file .*gains\.toml is not UTF-8 text: byte 0xe9 at offset 8")


def _map(mutate) -> str:
    doc = json.loads(MAP1.read_text())
    mutate(doc)
    return json.dumps(doc)


def _set(path, value):
    def mutate(doc):
        node = doc
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value

    return mutate


MAP_CASES = [
    ('geometry type "Blob"', _map(_set(["features", 1, "geometry", "type"], "Blob")),
     r"`features\[1\]\.geometry\.type` = 'Blob' is not a GeoJSON geometry type; a map takes "
     r"Polygon and MultiPolygon"),
    ("a LineString", _map(_set(["features", 1, "geometry"],
                               {"type": "LineString", "coordinates": [[0, 0], [1, 1]]})),
     r"`features\[1\]\.geometry\.type` = 'LineString' is not an area"),
    ('"features": 5', _map(_set(["features"], 5)),
     r"`features` must be an array of Features, got 5"),
    ('"properties": "boundary"', _map(_set(["features", 0, "properties"], "boundary")),
     r"`features\[0\]\.properties` must be an object or null, got 'boundary'"),
    ("role a number", _map(_set(["features", 0, "properties", "role"], 1)),
     r"`features\[0\]\.properties\.role` must be a string, got 1"),
    ("100,000-deep nesting", '{"type": "FeatureCollection", "features": ' + "[" * 100_000
     + "]" * 100_000 + "}", r"is nested too deeply to read"),
    ("NaN coordinate", _map(_set(["features", 1, "geometry", "coordinates", 0, 1, 0], float("nan"))),
     r"`features\[1\]\.geometry\.coordinates\[0\]\[1\]\[0\]` must be a finite number, got nan"),
    ("string coordinate", _map(_set(["features", 1, "geometry", "coordinates", 0, 1, 1], "5")),
     r"`features\[1\]\.geometry\.coordinates\[0\]\[1\]\[1\]` must be a number, got '5'"),
    ("huge coordinate", _map(_set(["features", 1, "geometry", "coordinates", 0, 1, 1], 2.0**62)),
     r"`features\[1\]\.geometry\.coordinates\[0\]\[1\]\[1\]` = 4\.61169e\+18 lies beyond 1e\+06"),
    ("self-intersecting polygon", _map(_set(["features", 1, "geometry", "coordinates"],
                                            [[[5, 1], [7, 3], [7, 1], [5, 3], [5, 1]]])),
     r"obstacle feature 1 is not a valid polygon: Self-intersection"),
    ("empty MultiPolygon", _map(_set(["features", 1, "geometry"],
                                     {"type": "MultiPolygon", "coordinates": []})),
     r"`features\[1\]\.geometry\.coordinates` is empty: a MultiPolygon needs a polygon"),
    ("MultiPolygon of a ringless polygon", _map(_set(["features", 1, "geometry"],
                                                     {"type": "MultiPolygon", "coordinates": [[]]})),
     r"`features\[1\]\.geometry\.coordinates\[0\]` is empty: a polygon needs its outer ring"),
    ("open ring", _map(_set(["features", 1, "geometry", "coordinates"], [[[5, 1], [7, 3], [5, 1]]])),
     r"`features\[1\]\.geometry\.coordinates\[0\]` must be a closed ring of at least 4 positions"),
    ("truncated", MAP1.read_text()[:200], r"is not valid JSON: .*\(line \d+, column \d+\)"),
    ("a 5000-digit coordinate", MAP1.read_text().replace("30", "9" * 5000, 1),
     r"holds a number too long to read \(more than \d+ digits\)"),
]  # fmt: skip


@pytest.mark.parametrize(("text", "match"), [c[1:] for c in MAP_CASES],
                         ids=[c[0] for c in MAP_CASES])  # fmt: skip
def test_bad_map_is_one_line_naming_member_and_value(text, match, tmp_path, capsys):
    path = tmp_path / "bad.geojson"
    path.write_text(text)
    rc, err = _cli(["plan", str(path), "--start", "0,12", "--goal", "30,30", "--out",
                    str(tmp_path / "out")], capsys)  # fmt: skip
    _one_line(rc, err, rf"map file {re.escape(str(path))}.*{match}")
    assert not (tmp_path / "out" / "route.json").exists()


def test_map_of_a_scenario_that_is_not_utf8_names_the_map(tmp_path, capsys):
    bad = tmp_path / "bad.geojson"
    bad.write_bytes(MAP1.read_bytes().replace(b"obstacle 1", b"\xff obstacle 1"))
    scenario = tmp_path / "s.toml"
    scenario.write_text(BASE.replace(str(MAP1), str(bad)))
    rc, err = _cli(["simulate", str(scenario), "--out", str(tmp_path / "out")], capsys)
    _one_line(rc, err, rf"map file {re.escape(str(bad))} is not UTF-8 text: byte 0xff at offset")


def test_a_map_of_nearly_zero_size_is_one_line_not_a_qhull_traceback(tmp_path, capsys):
    """A boundary 1e-12 m across gives the roadmap a single generator point: refused in one
    line naming the map, not a QhullError from deep inside."""
    path = tmp_path / "tiny.geojson"
    ring = [[0, 0], [1e-12, 0], [1e-12, 1e-12], [0, 1e-12], [0, 0]]
    boundary = {"type": "Feature", "properties": {"role": "boundary"},
                "geometry": {"type": "Polygon", "coordinates": [ring]}}
    path.write_text(json.dumps({"type": "FeatureCollection", "autovoyage:frame": "local_ned",
                                "features": [boundary]}))
    rc, err = _cli(["plan", str(path), "--start", "0,0", "--goal", "1e-12,1e-12", "--clearance",
                    "1.0", "--out", str(tmp_path / "out")], capsys)  # fmt: skip
    _one_line(rc, err, r"distinct roadmap generator point\(s\)")
