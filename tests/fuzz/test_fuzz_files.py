"""Generated bad input files through the command line (issue 16, item 7).

Each example mutates one committed file (a scenario of ``scenarios/``, a gains file of
``tuning/``, a map of ``scenarios/``): a key dropped, a value replaced by a wrong type, NaN,
inf, a huge or negative number, an empty list or a nested table, an unknown key or table
added, bytes that are not UTF-8, or the file cut short. It then runs ``autovoyage simulate``
(or ``plan`` for a map) in this process and checks the property of every run: exit status 0,
or exit status 1 with exactly one stderr line ``autovoyage: error: ...``; never a traceback
(an exception out of ``main``) and never a warning (the suite turns warnings into errors).

Voyages are kept short: every scenario's ``[simulation] duration`` is set to a few seconds
before it is mutated (and put back if a mutation makes it longer), so a mutation that
happens to be valid costs a short voyage.
"""

from __future__ import annotations

import copy
import json
import math
import tomllib
from pathlib import Path

import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from autovoyage.cli import main

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = sorted((ROOT / "scenarios").glob("*.toml"))
GAINS = sorted((ROOT / "tuning").glob("*/*.toml"))
# maps with a start and goal that a committed scenario plans between (local metres)
MAPS = {"global_scenario1.geojson": ("0,12", "30,30"), "global_scenario2.geojson": ("0,0", "50,50"),
        "current_course.geojson": ("0,0", "40,0")}  # fmt: skip
SHORT = 2.0  # [s] simulated per voyage

# replacement values: wrong types, non-finite, huge, negative, empty, nested
BAD_VALUES = ["x", "", True, False, 0, -1, 1.5, -2.5, 1e300, -1e300, math.nan, math.inf,
              -math.inf, 2**62, [], [1, 2], [[1, 2]], ["a", "b"], [True, 1], {}, {"a": 1},
              {"nested": {"deep": [1]}}, [1, [2, 3]]]  # fmt: skip
JSON_EXTRA = [None, [[[[]]]], {"type": "Blob"}]


def _paths(node: object, prefix: tuple = ()) -> list[tuple]:
    """Every path (keys and indices) to a value inside ``node``, tables and lists included."""
    out = []
    if isinstance(node, dict):
        for k, v in node.items():
            out.append((*prefix, k))
            out += _paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out.append((*prefix, i))
            out += _paths(v, (*prefix, i))
    return out


def _parent(doc: object, path: tuple) -> object:
    for key in path[:-1]:
        doc = doc[key]
    return doc


def _mutate(doc: dict, data: st.DataObject, values: list) -> tuple[dict | None, str]:
    """One structural mutation of ``doc`` (None: the document is replaced by bytes later)."""
    doc = copy.deepcopy(doc)
    paths = _paths(doc)
    kind = data.draw(st.sampled_from(["drop", "replace", "replace", "replace", "add", "add_table"]),
                     label="mutation")  # fmt: skip
    if kind in ("drop", "replace") and paths:
        path = data.draw(st.sampled_from(paths), label="path")
        parent = _parent(doc, path)
        if kind == "drop":
            del parent[path[-1]]
            return doc, f"drop {path}"
        value = data.draw(st.sampled_from(values), label="value")
        parent[path[-1]] = copy.deepcopy(value)
        return doc, f"{path} = {value!r}"
    tables = [()] + [p for p in paths if isinstance(_parent(doc, p + (None,)), dict)]
    where = data.draw(st.sampled_from(tables), label="where")
    table = _parent(doc, where + (None,))
    name = data.draw(st.sampled_from(["extra", "backsteping", "speeed", "vessel", "K9"]),
                     label="name")  # fmt: skip
    table[name] = {"x": 1} if kind == "add_table" else 1.0
    return doc, f"{where} + {name}"


def _corrupt(text: str, data: st.DataObject) -> tuple[bytes, str]:
    """Bytes of ``text`` with one non-UTF-8 byte put in, or cut short."""
    raw = text.encode()
    at = data.draw(st.integers(0, max(len(raw) - 1, 0)), label="offset")
    if data.draw(st.booleans(), label="truncate"):
        return raw[:at], f"cut at {at}"
    return raw[:at] + b"\xff\xfe" + raw[at:], f"0xff at {at}"


def _run(argv: list[str], capsys: pytest.CaptureFixture, what: str) -> int:
    """Run the CLI; check its one-line error contract; return the exit status."""
    capsys.readouterr()
    try:
        rc = main(argv)
    except SystemExit as exc:  # argparse: bad usage (not expected from a file)
        rc = exc.code
    except Exception as exc:  # noqa: BLE001 - the property under test: no traceback
        pytest.fail(f"traceback ({type(exc).__name__}: {exc}) for {what}")
    err = capsys.readouterr().err
    assert rc in (0, 1), f"exit status {rc} for {what}: {err}"
    if rc == 1:
        lines = err.splitlines()
        assert len(lines) == 1 and lines[0].startswith("autovoyage: error: "), (what, err)
        assert "Traceback" not in err
    return rc


def _short(doc: dict) -> None:
    sim = doc.setdefault("simulation", {})
    if isinstance(sim, dict):
        d = sim.get("duration")
        if not (isinstance(d, int | float) and not isinstance(d, bool) and d <= SHORT):
            sim["duration"] = SHORT


@pytest.fixture
def fast_plots(monkeypatch):
    """Plots stand for themselves as empty files: the runs check input, not figures."""
    import autovoyage.planning.global_.plot as route_plot
    import autovoyage.sim.report as report

    def empty(*args, **kwargs):
        path = next(a for a in reversed(args) if isinstance(a, str | Path))
        Path(path).write_bytes(b"")

    for name in ("_plot_map", "_plot_series"):
        monkeypatch.setattr(report, name, empty, raising=False)
    monkeypatch.setattr(route_plot, "plot_route", empty, raising=False)


def _scenario_doc(path: Path) -> dict:
    doc = tomllib.loads(path.read_text())
    mp = doc.get("map", {})
    if "file" in mp:  # absolute: the mutated file lives in tmp_path
        mp["file"] = str(path.parent / mp["file"])
    _short(doc)
    return doc


# 80 examples per file kind: about 30 s on the CI profile (derandomised) on the shared, loaded
# 2-core machine; most mutations are refused at load, about one in five runs a short voyage.
FUZZ = settings(suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
                deadline=None, max_examples=80)  # fmt: skip


@FUZZ
@given(data=st.data())
def test_mutated_scenario_is_run_or_refused_in_one_line(data, tmp_path, capsys, fast_plots):
    source = data.draw(st.sampled_from(SCENARIOS), label="scenario")
    doc = _scenario_doc(source)
    file = tmp_path / "mutated.toml"
    if data.draw(st.integers(0, 4), label="bytes?") == 0:
        raw, what = _corrupt(tomli_w.dumps(doc), data)
        file.write_bytes(raw)
    else:
        doc, what = _mutate(doc, data, BAD_VALUES)
        _short(doc)
        file.write_text(tomli_w.dumps(doc))
    _run(["simulate", str(file), "--out", str(tmp_path / "out")], capsys,
         f"{source.name}: {what}")  # fmt: skip


@FUZZ
@given(data=st.data())
def test_mutated_gains_file_is_run_or_refused_in_one_line(data, tmp_path, capsys, fast_plots):
    source = data.draw(st.sampled_from(GAINS), label="gains")
    doc = tomllib.loads(source.read_text())
    file = tmp_path / "gains.toml"
    if data.draw(st.integers(0, 4), label="bytes?") == 0:
        raw, what = _corrupt(source.read_text(), data)
        file.write_bytes(raw)
    else:
        doc, what = _mutate(doc, data, BAD_VALUES)
        file.write_text(tomli_w.dumps(doc))
    scenario = tmp_path / "short.toml"
    scenario.write_text(tomli_w.dumps(_scenario_doc(ROOT / "scenarios" / "obstacle_course_fig9_5.toml")))
    _run(["simulate", str(scenario), "--gains", str(file), "--out", str(tmp_path / "out")],
         capsys, f"{source.relative_to(ROOT)}: {what}")  # fmt: skip


@FUZZ
@given(data=st.data())
def test_mutated_map_is_planned_or_refused_in_one_line(data, tmp_path, capsys, fast_plots):
    name = data.draw(st.sampled_from(sorted(MAPS)), label="map")
    text = (ROOT / "scenarios" / name).read_text()
    file = tmp_path / "mutated.geojson"
    choice = data.draw(st.integers(0, 6), label="kind")
    if choice == 0:
        raw, what = _corrupt(text, data)
        file.write_bytes(raw)
    elif choice == 1:  # deep nesting somewhere (json's RecursionError)
        depth = data.draw(st.sampled_from([10, 10_000, 100_000]), label="depth")
        file.write_text(text.replace('"features"', '"deep": ' + "[" * depth + "]" * depth
                                     + ', "features"', 1))  # fmt: skip
        what = f"nesting {depth}"
    else:
        doc, what = _mutate(json.loads(text), data, BAD_VALUES + JSON_EXTRA)
        file.write_text(json.dumps(doc))  # NaN and Infinity as JSON's extension writes them
    start, goal = MAPS[name]
    _run(["plan", str(file), "--start", start, "--goal", goal, "--out", str(tmp_path / "out")],
         capsys, f"{name}: {what}")  # fmt: skip
