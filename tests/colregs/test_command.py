import json

import pytest

from autovoyage.cli import main


@pytest.mark.parametrize("argv, match", [
    (["--every", "0"], "--every"),
    (["--workers", "0"], "--workers"),
    (["--seeds", "-1"], "seeds"),
    (["--draw", "-1"], "--draw"),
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
