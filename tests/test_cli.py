"""Command-line conventions: --help everywhere, exit 2 for bad usage, 1 for bad input."""

import json
import subprocess
import sys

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


@pytest.mark.parametrize("duration", ["-5", "0", "nan", "inf", "1e12"])
def test_open_water_bad_duration_is_one_line_error_before_any_work(duration, tmp_path, capsys):
    # 1e12 s would need terabytes of inputs: refused up front, not a MemoryError traceback
    assert main(["open-water", "--out", str(tmp_path / "o"), "--duration", duration]) == 1
    err = capsys.readouterr().err
    assert err.startswith("autovoyage: error: `--duration` must be a time from 0.02 to")
    assert err.count("\n") == 1 and not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    ("args", "message"),
    [(["missing.toml"], "cannot read scenario missing.toml: No such file or directory"),
     (["{ok}", "--random", "-1"], "`--random` must be a count >= 0, got -1"),
     (["{ok}", "--horizon", "0"], "`horizon` must be a positive number of seconds, got 0.0")],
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
