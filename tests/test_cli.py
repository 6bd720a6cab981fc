"""Command-line conventions: --help everywhere, exit 2 for bad usage, 1 for bad input."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from autovoyage.cli import main


@pytest.mark.parametrize(
    "argv",
    [["--help"], ["demo", "--help"], ["simulate", "--help"], ["plan", "--help"],
     ["codegen", "--help"], ["open-water", "--help"], ["tune", "--help"]],
)  # fmt: skip
def test_help_exits_zero(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 0
    assert "usage: autovoyage" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv",
    [[], ["fly"], ["open-water", "--duration", "abc"], ["simulate"], ["tune"],
     ["tune", "a.toml", "--random", "two"], ["tune", "a.toml", "--method", "bfgs"]],
)  # fmt: skip
def test_bad_usage_exits_two(argv):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2


def test_open_water_writes_plot_and_summary(tmp_path, capsys):
    out = tmp_path / "demo"
    assert main(["open-water", "--out", str(out), "--duration", "30"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["steps"] == 1500 and summary["backend"] == "c"
    assert (out / "open_water.png").stat().st_size > 10_000
    assert "real time" in capsys.readouterr().out


@pytest.mark.parametrize("duration", ["-5", "0", "nan", "inf", "1e12", "0.02", "0.05"])
def test_open_water_bad_duration_is_one_line_error_before_any_work(duration, tmp_path, capsys):
    # 1e12 s would need terabytes of inputs: refused up front, not a MemoryError traceback
    assert main(["open-water", "--out", str(tmp_path / "o"), "--duration", duration]) == 1
    err = capsys.readouterr().err
    assert err.startswith("autovoyage: error: `--duration` must be a time from 0.06 to")
    assert err.count("\n") == 1 and not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    ("args", "message"),
    [(["missing.toml"], "cannot read scenario missing.toml: No such file or directory"),
     (["{ok}", "--random", "-1"], "`--random` must be a count from 0 to 10000, got -1"),
     (["{ok}", "--horizon", "0"], "`--horizon` must be a positive, finite number of seconds, got 0")],
)  # fmt: skip
def test_tune_bad_input_is_one_line_error_with_exit_one(args, message, tmp_path, capsys):
    ok = tmp_path / "ok.toml"
    ok.write_text('[voyage]\nstart = [0.0, 0.0]\ngoal = [8.0, 2.0]\n[planner]\nglobal = false\n')
    argv = ["tune", *(a.format(ok=ok) for a in args), "--out", str(tmp_path / "out")]
    assert main(argv) == 1
    assert capsys.readouterr().err == f"autovoyage: error: {message}\n"


def test_console_script_runs_as_module():
    proc = subprocess.run(
        [sys.executable, "-m", "autovoyage.codegen", "--check"], capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr


@pytest.mark.slow
def test_demo_runs_the_default_voyage(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["reached"] and summary["scenario"] == "complete_fig9_7"
    assert "real time" in capsys.readouterr().out


def test_tune_weights_are_recorded_and_checked(tmp_path, capsys):
    out = tmp_path / "tune"
    assert main(["tune", "scenarios/head_on_fig9_6.toml", "--horizon", "4", "--maxiter", "1",
                 "--method", "nelder-mead", "--weights", "2", "3", "0.5", "--out", str(out)]) == 0
    saved = json.loads((out / "tuning.json").read_text())
    assert saved["weights"] == [2.0, 3.0, 0.5] and "--weights" in saved["argv"]
    assert main(["tune", "scenarios/head_on_fig9_6.toml", "--weights", "1", "-1", "0"]) == 1
    assert "autovoyage: error: `--weights`" in capsys.readouterr().err


def _short_copy(tmp_path, name, duration):
    """A committed scenario cut to ``duration`` seconds, with its map beside it."""
    src = Path(__file__).parents[1] / "scenarios" / name
    text = "\n".join(f"duration = {duration}" if line.startswith("duration =") else line
                     for line in src.read_text().splitlines())  # fmt: skip
    for f in src.parent.glob("*.geojson"):
        (tmp_path / f.name).write_bytes(f.read_bytes())
    (tmp_path / name).write_text(text + "\n")
    return tmp_path / name


def test_the_trajectory_formats_hold_the_same_columns_and_rows(tmp_path):
    import numpy as np
    import pyarrow.parquet as pq

    scn = str(_short_copy(tmp_path, "complete_fig9_7.toml", 30.0))
    tables = {}
    for fmt in ("csv", "parquet", "npz"):
        out = tmp_path / fmt
        assert main(["simulate", scn, "--out", str(out), "--format", fmt, "--no-plots"]) == 0
        assert sorted(p.name for p in out.iterdir()) == [".autovoyage.json", "summary.json",
                                                         f"trajectory.{fmt}"]  # fmt: skip
        path = out / f"trajectory.{fmt}"
        if fmt == "csv":
            names = path.read_text().splitlines()[0].split(",")
            tables[fmt] = dict(zip(names, np.loadtxt(path, delimiter=",", skiprows=1).T,
                                   strict=True))  # fmt: skip
        elif fmt == "npz":
            tables[fmt] = dict(np.load(path))
        else:
            tables[fmt] = {k: np.asarray(v) for k, v in pq.read_table(path).to_pydict().items()}
    assert list(tables["csv"]) == list(tables["npz"]) == list(tables["parquet"])
    for name, col in tables["npz"].items():
        np.testing.assert_array_equal(col, tables["parquet"][name])
        np.testing.assert_allclose(tables["csv"][name], col, rtol=1e-8, atol=1e-12)  # %.9g


def test_animate_writes_a_gif_of_the_voyage_with_the_closest_approach_on_the_map(tmp_path):
    from PIL import Image

    scn = str(_short_copy(tmp_path, "crossing_starboard.toml", 60.0))
    out = tmp_path / "anim"
    assert main(["simulate", scn, "--out", str(out), "--animate"]) == 0
    with Image.open(out / "animation.gif") as im:
        assert im.n_frames > 10
    assert (out / "map.png").stat().st_size > 10_000


def test_help_does_not_import_the_heavy_libraries():
    # `autovoyage --help` builds every subcommand's parser: none may import casadi,
    # scipy or matplotlib (they cost a second; issue 19)
    code = ("import sys, contextlib, io\nfrom autovoyage.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()), contextlib.suppress(SystemExit):\n"
            "    main(['--help'])\n"
            "print(sorted(m for m in ('casadi', 'scipy', 'matplotlib', 'shapely', 'dask') "
            "if m in sys.modules))")  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout  # fmt: skip
    assert out.strip() == "[]"


def test_a_goal_walled_in_without_the_global_planner_is_no_path_in_one_line(tmp_path, capsys):
    walls = [[[7, -3], [13, -3], [13, -2], [7, -2]], [[7, 2], [13, 2], [13, 3], [7, 3]],
             [[7, -2], [8, -2], [8, 2], [7, 2]], [[12, -2], [13, -2], [13, 2], [12, 2]]]
    scn = tmp_path / "walled.toml"
    scn.write_text("[voyage]\nstart = [0.0, 0.0]\ngoal = [10.0, 0.0]\n[map]\n"
                   f"obstacles = {walls}\n[planner]\nglobal = false\ncell = [1.0, 1.0]\n")
    out = tmp_path / "out"
    assert main(["simulate", str(scn), "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("autovoyage: error: walled: no path") and err.count("\n") == 1
    assert not out.exists()  # nothing simulated: no results


@pytest.mark.parametrize(("argv", "message"), [
    (["plan", "scenarios/global_scenario1.geojson", "--start", "0,0", "--goal", "30,30",
      "--clearance", "1e308"], "`--clearance` must be from 1e-06 to 1e+06 m"),
    (["plan", "scenarios/global_scenario1.geojson", "--start", "0,0", "--goal", "0,0"],
     "`--start` and `--goal` are the same point"),
    (["encounters", "--safety-distance", "1e308"], "`--safety-distance` must be in (0, 20] m"),
    (["tune", "scenarios/head_on_fig9_6.toml", "--random", "1000000000"],
     "`--random` must be a count from 0 to 10000"),
    (["simulate", "scenarios/head_on_fig9_6.toml", "--out", "x" * 300], "File name too long"),
])  # fmt: skip
def test_found_by_the_cli_fuzz_campaign_one_line_before_any_work(argv, message, tmp_path,
                                                                 capsys, monkeypatch):  # fmt: skip
    if "--out" not in argv:
        argv = [*argv, "--out", str(tmp_path / "out")]
    else:
        monkeypatch.chdir(tmp_path)
        argv = [str(Path(__file__).parents[1] / a) if a.startswith("scenarios/") else a
                for a in argv]  # fmt: skip
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert err.startswith("autovoyage: error: ") and message in err and err.count("\n") == 1


def test_an_unknown_mplbackend_is_refused_before_the_voyage(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("MPLBACKEND", "nonsense")
    argv = ["simulate", "scenarios/head_on_fig9_6.toml", "--out", str(tmp_path / "o")]
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert "MPLBACKEND='nonsense' is not a matplotlib backend" in err and err.count("\n") == 1


def test_codegen_out_naming_a_file_is_one_line(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("")
    assert main(["codegen", "--out", str(f)]) == 1
    assert capsys.readouterr().err == f"autovoyage: error: `--out` {f} is a file, not a folder\n"


def test_a_full_disk_while_writing_is_one_line_and_leaves_no_results(tmp_path, monkeypatch,
                                                                     capsys):  # fmt: skip
    """An OSError from writing the results (here the plots, which may be drawn in a child
    process) is one line with the errno's text, exit 1, and no results folder."""
    from autovoyage.sim import report

    def full(r, path, *a, **k):
        raise OSError(28, "No space left on device", str(path))

    monkeypatch.setattr(report, "_plot_map", full)
    scn = tmp_path / "short.toml"
    src = Path("scenarios/complete_fig9_7.toml")
    scn.write_text(src.read_text().replace("duration = ", "duration = 5.0 #"))
    for f in src.parent.glob("*.geojson"):
        (tmp_path / f.name).write_bytes(f.read_bytes())
    out = tmp_path / "out"
    assert main(["simulate", str(scn), "--out", str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "No space left on device" in err[0], err
    assert err[0].startswith("autovoyage: error: ") and not out.exists()
