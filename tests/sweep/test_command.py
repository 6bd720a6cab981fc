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
        ("", ["--workers", "100000"], "`--workers` 100000 is more than"),
        ("", ["--scheduler", "nonsense"], "`--scheduler`: cannot connect to 'nonsense'"),
        ("", ["--out", "{tmp}/afile"], "`--out` {tmp}/afile is a file, not a folder"),
        ("", ["--out", "{tmp}/afile/x"], "`--out` {tmp}/afile/x lies under {tmp}/afile, which"),
        ("samples = 200001\n", [], "the sweep has 200001 runs"),
        ('samples = 2.5\n', [], "`sweep.samples` must be a whole number >= 1, got 2.5"),
        ('seed = -1\n', [], "`sweep.seed` must be a whole number >= 0, got -1"),
        ('bogus = 1\n', [], "unknown key `sweep.bogus`"),
        ('[sweep.uniform]\n"environment.current" = [1.0]\n', [],
         'sweep.uniform."environment.current"'),
        ('[sweep.grid]\n"sensors.position_noise" = []\n', [],
         'sweep.grid."sensors.position_noise"'),
        ('[sweep.derived]\n"sensors.seed" = "nope + 1"\n', [], "unknown name `nope`"),
        ("", ["--tune", "--horizon", "nan"], "`--horizon` must be a positive, finite number"),
        ("", ["--tune", "--horizon", "-1"], "`--horizon` must be a positive, finite number"),
        ("", ["--tune", "--horizon", "0.01"], "`--horizon` 0.01 s is shorter than two steps"),
        ("", ["--tune", "--maxiter", "0"], "`--maxiter` must be an iteration count >= 1, got 0"),
        ("", ["--tune", "--weights", "1", "nan", "1"], "`--weights` must be three finite"),
        ('[sweep.grid]\n"control.law" = ["pid", "backstepping"]\n', ["--tune"],
         "`--law`: the sweep's runs use backstepping and pid"),
    ],
)
def test_bad_input_is_one_line_naming_it_exit_1(write_sweep, tmp_path, capsys, body, args,
                                                names):
    (tmp_path / "afile").write_text("x")
    args = [a.format(tmp=tmp_path) for a in args]
    out = [] if "--out" in args else ["--out", str(tmp_path / "out")]
    code = main(["sweep", str(write_sweep(body)), *out, *args])
    captured = capsys.readouterr()
    assert code == 1
    assert captured.err.startswith("autovoyage: error: ") and captured.err.count("\n") == 1
    assert names.format(tmp=tmp_path) in captured.err
    assert "Traceback" not in captured.err and captured.out == ""
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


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
                 "--maxiter", "1", "--out", str(out), "--workers", "0"])
    assert code == 0, capsys.readouterr().err
    info = json.loads((out / "tuning.json").read_text())
    assert [s["run"] for s in info["scenarios"]] == [0, 1]
    assert info["cost_after"] <= info["cost_before"]
    mean = f"mean cost {info['cost_before'] / 2:.4g} -> {info['cost_after'] / 2:.4g}"
    printed = capsys.readouterr().out
    assert mean in printed and "in this process" in printed
    assert (out / "gains.toml").is_file()


@pytest.mark.slow
def test_tune_over_a_sweep_on_two_workers_gives_the_serial_gains(write_sweep, tmp_path, capsys):
    sweep = write_sweep('samples = 3\n[sweep.uniform]\n'
                        '"environment.current" = [[-0.01, -0.01], [0.01, 0.01]]\n')
    info = {}
    for workers in ("0", "2"):
        out = tmp_path / f"tune-{workers}"
        code = main(["sweep", str(sweep), "--tune", "--horizon", "3", "--maxiter", "2",
                     "--out", str(out), "--workers", workers])  # fmt: skip
        assert code == 0, capsys.readouterr().err
        info[workers] = json.loads((out / "tuning.json").read_text())
    assert "on 2 worker(s)" in capsys.readouterr().out
    assert info["2"]["cost_after"] == pytest.approx(info["0"]["cost_after"], rel=1e-9)
    assert info["2"]["history"] == pytest.approx(info["0"]["history"], rel=1e-9)
    assert info["2"]["gains_after"] == info["0"]["gains_after"]
    assert info["0"]["cost_after"] < info["0"]["cost_before"]


@pytest.mark.parametrize(
    ("content", "names"),
    [
        (b'[sweep]\nscenario = "base.toml"\n# \xff\xfe\n',
         "is not UTF-8 text: byte 0xff at offset"),
        (b'[sweep]\nscenario = "base.toml"\n[sweep.derived]\n"sensors.seed" = "10**10**10"\n',
         "`sweep.derived.sensors.seed`: (34, 'Numerical result out of range')"),
        (b'[sweep]\nscenario = "base.toml"\n[sweep.derived]\n"sensors.seed" = "[1] * 1000000000"\n',
         "arithmetic is on numbers, not lists"),
        (b'[sweep]\nscenario = "base.toml"\n[sweep.derived]\n"sensors.seed" = "'
         + b"+".join([b"1"] * 100_000) + b'"\n', "is nested too deeply"),
        (b"[sweep]\nx = " + b"[" * 50_000 + b"]" * 50_000 + b"\n", "is nested too deeply to read"),
        (b'[sweep]\nscenario = "latin1.toml"\n', "latin1.toml is not UTF-8 text"),
    ],
    ids=["not-utf8", "huge-power", "list-repeat", "deep-expression", "deep-toml",
         "base-not-utf8"],
)  # fmt: skip
def test_hostile_sweep_files_are_one_line_errors_in_seconds(base, tmp_path, capsys, content,
                                                            names):
    """Each is refused quickly (a 10**10**10 would take hours, a [1] * 1e9 gigabytes)."""
    import time

    (tmp_path / "latin1.toml").write_bytes(b"[voyage]\n# caf\xe9\n")
    sweep = tmp_path / "hostile.toml"
    sweep.write_bytes(content)
    t0 = time.perf_counter()
    code = main(["sweep", str(sweep), "--out", str(tmp_path / "out"), "--workers", "0"])
    err = capsys.readouterr().err
    assert code == 1 and err.count("\n") == 1 and err.startswith("autovoyage: error: ")
    assert names in err and len(err) < 400
    assert time.perf_counter() - t0 < 10.0


def test_interrupted_sweep_writes_the_finished_rows_and_resumes(write_sweep, tmp_path, capsys,
                                                                monkeypatch):
    """Ctrl-C after two voyages: exit 130, one stderr line, a table of the two marked
    interrupted; the same command then runs the other two only."""
    from autovoyage.sweep import worker

    sweep = write_sweep('[sweep.grid]\n"voyage.goal" = [[3.0, 0.0], [3.0, 1.0], [2.0, 0.0], '
                        "[2.0, 1.0]]\n")
    out = tmp_path / "out"
    real, calls = worker._run_one, []

    def interrupt_third(task):
        calls.append(task.index)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(task)

    monkeypatch.setattr(worker, "_run_one", interrupt_third)
    argv = ["sweep", str(sweep), "--out", str(out), "--workers", "0", "--task-size", "1",
            "--no-plots"]  # fmt: skip
    assert main(argv) == 130
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "interrupted by SIGINT after 2 of 4 voyages" in err
    assert [r["run"] for r in pq.read_table(out / "results.parquet").to_pylist()] == [0, 1]
    assert json.loads((out / "summary.json").read_text())["interrupted"] is True
    monkeypatch.setattr(worker, "_run_one", real)
    assert main(argv) == 0
    assert "2 run now" in capsys.readouterr().out
    assert len(pq.read_table(out / "results.parquet")) == 4
    assert json.loads((out / "summary.json").read_text())["interrupted"] is False
