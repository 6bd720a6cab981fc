"""Tracking sweeps: the path-following validation runs as sweep runs, one row of figures each."""

import numpy as np
import pytest

from autovoyage.errors import InputError
from autovoyage.pathgen import generate_path
from autovoyage.sim.tracking import TrackingConfig, simulate_tracking
from autovoyage.sweep import load_sweep, run_sweep, varied_columns, write_results
from autovoyage.sweep.robust import tune_over_sweep

TRACK = ('tracking = { waypoints = [[0.0, 0.0], [6.0, 1.0], [10.0, 5.0]], heading = 0.2, '
         'x0 = [0.3, -0.3, 0.4, 0.0, 0.0, 0.0], duration = 40.0, dt = 0.05 }\n')  # fmt: skip


def _write(tmp_path, body):
    path = tmp_path / "track.toml"
    path.write_text(f"[sweep]\n{body}")
    return path


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ('scenario = "x.toml"\n' + TRACK, "`sweep.scenario` and `sweep.tracking` exclude"),
        ("tracking = 3\n", "`sweep.tracking` must be a table"),
        ("tracking = { waypoints = [[0, 0]] }\n", "`tracking.waypoints` must list 2 or more"),
        ("tracking = { waypoints = [[0, 0], [5, 0]], speed = 1 }\n",
         "unknown key `tracking.speed`"),
        (TRACK + '[sweep.grid]\n"tracking.law" = ["lqr"]\n', "`law` must be 'backstepping' or"),
        (TRACK + '[sweep.grid]\n"tracking.bias" = [[1.0, 2.0]]\n', "`tracking.bias` must be 3"),
        (TRACK + '[sweep.grid]\n"tracking.dt" = [0.0]\n', "need 0 < `dt` <= `duration`"),
        (TRACK + '[sweep.grid]\n"tracking.observer" = [1]\n', "`tracking.observer` must be true"),
    ],
)  # fmt: skip
def test_bad_tracking_keys_are_one_line_errors(tmp_path, body, message):
    with pytest.raises(InputError) as info:
        load_sweep(_write(tmp_path, body))
    assert message in str(info.value) and "\n" not in str(info.value)


def test_a_tracking_sweep_cannot_be_tuned(tmp_path):
    spec = load_sweep(_write(tmp_path, TRACK))
    with pytest.raises(InputError, match="is a tracking sweep"):
        tune_over_sweep(spec, horizon=2.0)


@pytest.mark.slow
def test_tracking_sweep_on_a_cluster_reports_what_simulate_tracking_gives(tmp_path, client):
    spec = load_sweep(_write(tmp_path, TRACK + 'samples = 2\n[sweep.uniform]\n'
                                               '"tracking.bias" = [[-0.3, -0.3, 0.0], '
                                               '[0.3, 0.3, 0.0]]\n[sweep.grid]\n'
                                               '"tracking.law" = ["backstepping", "pid"]\n'))
    out = tmp_path / "out"
    outcome = run_sweep(spec, out, client=client, size=1, progress=False)
    rows = outcome.rows
    assert [r["status"] for r in rows] == ["ok"] * 4, [r.get("error") for r in rows]
    assert [r["tracking.law"] for r in rows] == ["backstepping"] * 2 + ["pid"] * 2
    path = generate_path(np.array([[0.0, 0.0], [6.0, 1.0], [10.0, 5.0]]), heading=0.2)
    for row, run in zip(rows, spec.runs, strict=True):
        bias = tuple(run.values["tracking.bias"])
        assert [row[f"tracking.bias[{i}]"] for i in range(3)] == list(bias)
        r = simulate_tracking(path, [0.3, -0.3, 0.4, 0, 0, 0],
                              TrackingConfig(law=run.values["tracking.law"], bias=bias,
                                             duration=40.0, dt=0.05))  # fmt: skip
        err = np.linalg.norm(r.eta[:2] - r.eta_d[:2], axis=0)
        assert row["tracking.final_position_error_m"] == pytest.approx(err[-1], rel=1e-9)
        assert row["tracking.rms_position_error_m"] == pytest.approx(
            np.sqrt(np.mean(err**2)), rel=1e-9)  # fmt: skip
        assert row["reached"] == bool(err[-1] < 0.05)
        if row["tracking.law"] == "backstepping":
            z = np.linalg.norm(r.z1, axis=0)
            assert row["tracking.z1_ratio"] == pytest.approx(z[-1] / z[0], rel=1e-9)
        else:
            assert row["tracking.z1_ratio"] is None
    summary = write_results(rows, varied_columns(spec.varied, rows), out, plots=True)
    assert summary["figures"]["tracking.final_position_error_m"]["count"] == 4
    assert run_sweep(spec, out, progress=False).ran == 0  # resumable
