"""SIGINT and SIGTERM end a voyage cleanly: exit 130/143, what was simulated written whole."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from autovoyage.cli import main
from autovoyage.interrupts import deferred
from autovoyage.sim import loop, report

SCENARIO = Path(__file__).parents[1] / "scenarios" / "complete_fig9_7.toml"


def _long_scenario(tmp_path: Path) -> Path:
    """Fig. 9.7's voyage at a twentieth of its speed: about 20x as long (some 10 s of wall
    time), for a signal to land in (at a fifth, the whole run ended within 4 s)."""
    text = SCENARIO.read_text()
    swap = {"duration =": "duration = 100000.0", "speed =": "speed = 0.005"}
    lines = [next((new for key, new in swap.items() if line.startswith(key)), line)
             for line in text.splitlines()]  # fmt: skip
    out = tmp_path / "long.toml"
    out.write_text("\n".join(lines) + "\n")
    for name in ("file",):  # the map is relative to the scenario: copy it beside
        for line in lines:
            if line.startswith(f"{name} ="):
                m = line.split("=", 1)[1].strip().strip('"')
                (tmp_path / m).write_bytes((SCENARIO.parent / m).read_bytes())
    return out


def _whole(out: Path) -> dict:
    """The results folder is complete and consistent; return its summary."""
    summary = json.loads((out / "summary.json").read_text())
    rows = (out / "trajectory.csv").read_text().splitlines()
    assert len(rows) - 1 == summary["steps"]  # header + one row per step: not truncated
    assert (out / "map.png").stat().st_size > 0 and (out / "timeseries.png").stat().st_size > 0
    return summary


@pytest.mark.parametrize("signum, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_during_the_voyage_writes_what_was_simulated(signum, status, tmp_path,
                                                              monkeypatch, capsys):  # fmt: skip
    calls = {"n": 0}
    run = loop.LoopRunner.run

    def run_then_signal(self, *args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 5:
            os.kill(os.getpid(), signum)
        return run(self, *args, **kwargs)

    monkeypatch.setattr(loop.LoopRunner, "run", run_then_signal)
    out = tmp_path / "out"
    assert main(["simulate", str(_long_scenario(tmp_path)), "--out", str(out)]) == status
    summary = _whole(out)
    assert summary["interrupted"] is True and not summary["reached"]
    assert summary["reason"].startswith(f"interrupted by {signal.Signals(signum).name} at t = ")
    assert summary["steps"] > 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("autovoyage: error: interrupted by")


def test_a_signal_while_the_results_are_written_waits_until_they_are_whole(tmp_path,
                                                                          monkeypatch, capsys):  # fmt: skip
    draw, caller = report._plot_map, os.getpid()

    def draw_then_signal(r, path, *a, **k):
        # the plots are drawn in a child (autovoyage.beside): SIGTERM to the whole group, as
        # a service manager sends it; the child ignores it, the caller holds it back
        os.kill(caller, signal.SIGTERM)
        if os.getpid() != caller:
            os.kill(os.getpid(), signal.SIGTERM)
        return draw(r, path, *a, **k)

    monkeypatch.setattr(report, "_plot_map", draw_then_signal)
    out = tmp_path / "out"
    scn = tmp_path / "short.toml"
    scn.write_text(SCENARIO.read_text().replace("duration = ", "duration = 20.0 #"))
    for f in SCENARIO.parent.glob("*.geojson"):
        (tmp_path / f.name).write_bytes(f.read_bytes())
    assert main(["simulate", str(scn), "--out", str(out)]) == 143
    assert _whole(out)["interrupted"] is False  # the voyage had ended; its results are whole
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"autovoyage: error: interrupted by SIGTERM while writing; the results are "
                   f"complete in {out}"]  # fmt: skip


def test_deferred_restores_the_handlers_it_replaced():
    before = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    with deferred():
        assert signal.getsignal(signal.SIGINT) is not before[signal.SIGINT]
    assert {s: signal.getsignal(s) for s in before} == before


def test_a_second_signal_while_held_is_not_ignored():
    with pytest.raises(KeyboardInterrupt), deferred():
        os.kill(os.getpid(), signal.SIGINT)
        os.kill(os.getpid(), signal.SIGINT)  # raises here, inside the block
        pytest.fail("the second signal was ignored")


@pytest.mark.slow
def test_sigterm_from_outside_leaves_results_whole_or_absent(tmp_path):
    # a real process killed at some moment: its folder is complete or not there at all
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "autovoyage.cli", "simulate", str(_long_scenario(tmp_path)),
           "--out", str(out)]  # fmt: skip
    proc = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True)
    time.sleep(4.0)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 143, err
    assert "Traceback" not in err and err.strip().count("\n") == 0
    if out.exists():  # interrupted mid-voyage (interrupted: true) or while writing (held)
        _whole(out)
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".out.")]
