"""`autovoyage sweep`: usage, one-line errors, and a small sweep on a real LocalCluster."""

import json

import pyarrow.parquet as pq
import pytest

from autovoyage.cli import main


def test_help_exits_0(capsys):
    with pytest.raises(SystemExit) as info:
        main(["sweep", "--help"])
    assert info.value.code == 0
    assert "--scheduler" in capsys.readouterr().out


def test_bad_usage_exits_2(write_sweep):
    with pytest.raises(SystemExit) as info:
        main(["sweep", str(write_sweep("")), "--workers", "two"])
    assert info.value.code == 2


@pytest.mark.parametrize(
    ("body", "args", "names"),
    [
        ('[sweep.grid]\n"environment.flow" = [0.0]\n', [], "environment.flow"),
        ("", ["--workers", "-1"], "--workers"),
        ("", ["--task-size", "0"], "--task-size"),
        ("", ["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "--scheduler"),
    ],
)
def test_bad_input_is_one_line_naming_it_exit_1(write_sweep, tmp_path, capsys, body, args,
                                                names):
    code = main(["sweep", str(write_sweep(body)), "--out", str(tmp_path / "out"), *args])
    err = capsys.readouterr().err
    assert code == 1
    assert err.startswith("autovoyage: error: ") and err.count("\n") == 1
    assert names in err


@pytest.mark.slow
def test_sweep_on_a_local_cluster_writes_one_row_per_voyage(write_sweep, tmp_path, capsys):
    sweep = write_sweep("""\
samples = 2
[sweep.uniform]
"environment.current" = [[-0.01, -0.01], [0.01, 0.01]]
[sweep.grid]
"voyage.goal" = [[3.0, 0.0], [11.0, 0.0]]
""")
    out = tmp_path / "out"
    code = main(["sweep", str(sweep), "--out", str(out), "--workers", "2", "--task-size", "1",
                 "--no-plots"])
    assert code == 0, capsys.readouterr().err
    rows = pq.read_table(out / "results.parquet").to_pylist()
    assert [r["run"] for r in rows] == [0, 1, 2, 3]
    assert [r["status"] for r in rows] == ["ok", "ok", "failed", "failed"]  # goal in obstacle
    assert all(r["reached"] for r in rows[:2])
    assert all(r["worker"] for r in rows)  # pid of the worker process
    assert json.loads((out / "summary.json").read_text())["voyages"] == 4
    # Resumed with every row there: nothing runs, no cluster is started.
    assert main(["sweep", str(sweep), "--out", str(out), "--no-plots"]) == 0
    assert "0 run now" in capsys.readouterr().out


def test_tune_over_a_sweep_reports_the_mean_cost(write_sweep, tmp_path, capsys):
    sweep = write_sweep('[sweep.grid]\n"environment.current" = [[0.0, 0.0], [0.01, 0.0]]\n')
    out = tmp_path / "tune"
    code = main(["sweep", str(sweep), "--tune", "--method", "nelder-mead", "--horizon", "2",
                 "--maxiter", "1", "--out", str(out)])
    assert code == 0, capsys.readouterr().err
    info = json.loads((out / "tuning.json").read_text())
    assert [s["run"] for s in info["scenarios"]] == [0, 1]
    assert info["cost_after"] <= info["cost_before"]
    mean = f"mean cost {info['cost_before'] / 2:.4g} -> {info['cost_after'] / 2:.4g}"
    assert mean in capsys.readouterr().out
    assert (out / "gains.toml").is_file()
