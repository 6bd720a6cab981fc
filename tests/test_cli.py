"""Command-line conventions: --help everywhere, exit 2 for bad usage, 1 for bad input."""

import json
import subprocess
import sys

import pytest

from autovoyage.cli import main


@pytest.mark.parametrize(
    "argv",
    [["--help"], ["demo", "--help"], ["simulate", "--help"], ["plan", "--help"],
     ["codegen", "--help"], ["open-water", "--help"]],
)  # fmt: skip
def test_help_exits_zero(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 0
    assert "usage: autovoyage" in capsys.readouterr().out


@pytest.mark.parametrize("argv", [[], ["fly"], ["open-water", "--duration", "abc"], ["simulate"]])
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


def test_bad_input_is_one_line_error_with_exit_one(tmp_path, capsys):
    assert main(["open-water", "--out", str(tmp_path), "--duration", "-5"]) == 1
    err = capsys.readouterr().err
    assert err == "autovoyage: error: `--duration` must be positive, got -5.0\n"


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
