import json

import pytest

from autovoyage.cli import main


@pytest.mark.parametrize("argv, match", [
    (["--every", "0"], "--every"),
    (["--workers", "0"], "--workers"),
    (["--workers", "100000"], "--workers"),  # a pool starts them all at once
    (["--seeds", "-1"], "seeds"),
    (["--draw", "-1"], "--draw"),
    (["--seeds", "1000000000"], "--seeds"),  # 22 cases each, all made before --every
    (["--safety-distance", "20.0000001"], "20.0000001"),  # the value itself, not rounded
])
def test_bad_options_exit_1_with_one_line(argv, match, capsys):
    assert main(["encounters", *argv]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("autovoyage: error:") and match in err[0]


def test_bad_usage_exits_2():
    with pytest.raises(SystemExit) as exc:
        main(["encounters", "--every"])
    assert exc.value.code == 2


def test_encounters_writes_table_summary_and_polar_plot(tmp_path):
    out = tmp_path / "enc"
    assert main(["encounters", "--every", "190", "--seeds", "0", "--workers", "1",
                 "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["encounters"] == 2 and s["safety_distance_m"] == 1.0
    rows = (out / "encounters.csv").read_text().splitlines()
    assert rows[0].startswith("case,group,bearing_deg") and len(rows) == 3
    assert (out / "polar.png").stat().st_size > 1000
    fresh = tmp_path / "fresh"  # a fresh draw: other geometries, the same report
    assert main(["encounters", "--draw", "1", "--every", "190", "--seeds", "0", "--workers",
                 "1", "--out", str(fresh)]) == 0
    names = [r.split(",")[0] for r in (fresh / "encounters.csv").read_text().splitlines()[1:]]
    assert len(names) == 2 and not set(names) & {r.split(",")[0] for r in rows[1:]}
    assert s["draw"] == 0 and json.loads((fresh / "summary.json").read_text())["draw"] == 1


def test_summary_is_strict_json_when_no_voyage_arrives(tmp_path):
    """A voyage that never arrives has an infinite delay: summary.json says null, not
    Infinity (which strict JSON readers refuse)."""
    from autovoyage.colregs.outcome import EncounterOutcome, VesselOutcome
    from autovoyage.colregs.report import write_report

    v = VesselOutcome("head-on", "14", 2.0, 100.0, "port", True)
    o = EncounterOutcome("x", "sweep", 0.0, 1.0, 0.0, (v,), False, "time limit", 1500.0,
                         float("inf"), 0.0)  # fmt: skip
    write_report([o], 399.0, tmp_path, safety_distance=1.0, draw=3)
    s = json.loads((tmp_path / "summary.json").read_text(),
                   parse_constant=lambda c: pytest.fail(f"non-strict JSON constant {c}"))
    assert s["median_delay"] is None and s["draw"] == 3 and s["not_arrived"] == ["x"]
