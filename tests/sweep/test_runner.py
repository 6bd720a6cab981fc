"""Running a sweep in this process: one row per voyage, failures in their rows, resumption."""

import json

import pyarrow.parquet as pq
import pytest

from autovoyage.sweep import load_sweep, run_sweep, varied_columns, write_results

SWEEP = """\
samples = 2
seed = 3
[sweep.uniform]
"environment.current" = [[-0.01, -0.01], [0.01, 0.01]]
[sweep.grid]
"sensors.position_noise" = [0.0, 0.01]
[sweep.derived]
"sensors.seed" = "run"
"""


def _table(spec, outcome, out):
    write_results(outcome.rows, varied_columns(spec.varied, outcome.rows), out)
    return pq.read_table(out / "results.parquet").to_pylist()


def test_rows_have_a_column_per_varied_key_and_the_summary_figures(write_sweep, tmp_path):
    spec = load_sweep(write_sweep(SWEEP))
    out = tmp_path / "out"
    outcome = run_sweep(spec, out, progress=False)
    rows = _table(spec, outcome, out)
    assert len(rows) == len(spec.runs) == 4
    for row, run in zip(rows, spec.runs, strict=True):
        assert row["run"] == run.index
        assert [row["environment.current[0]"], row["environment.current[1]"]] == \
            run.values["environment.current"]
        assert row["sensors.position_noise"] == run.values["sensors.position_noise"]
        assert row["sensors.seed"] == run.index
        assert row["status"] == "ok" and row["error"] is None
        for figure in ("reached", "reason", "sim_time_s", "min_obstacle_distance_m",
                       "min_moving_obstacle_distance_m", "max_cross_track_error_m",
                       "rms_heading_error_rad", "allocation.saturated_steps",
                       "targets.time_ratio"):
            assert figure in row, figure
        assert row["reached"] is True
    csv = (out / "results.csv").read_text().splitlines()
    assert len(csv) == 1 + 4
    assert csv[0].split(",")[:7] == ['"run"', '"grid_point"', '"sample"',
                                     '"environment.current[0]"', '"environment.current[1]"',
                                     '"sensors.position_noise"', '"sensors.seed"']
    summary = json.loads((out / "summary.json").read_text())
    assert summary["voyages"] == 4 and summary["reached_rate"] == 1.0
    assert summary["figures"]["max_cross_track_error_m"]["count"] == 4
    assert (out / "parameters.png").is_file() and (out / "errors.png").is_file()


def test_failed_voyage_is_a_row_with_its_reason_and_the_batch_goes_on(write_sweep, tmp_path):
    # [11, 0] lies inside the base's obstacle: that voyage raises, the others run.
    spec = load_sweep(write_sweep('[sweep.grid]\n"voyage.goal" = [[3.0, 0.0], [11.0, 0.0], '
                                  "[3.0, 1.0]]\n"))
    out = tmp_path / "out"
    outcome = run_sweep(spec, out, size=3, progress=False)  # all three in one task
    rows = _table(spec, outcome, out)
    assert [r["status"] for r in rows] == ["ok", "failed", "ok"]
    assert rows[1]["error"].startswith("InputError: goal `pt` = (11, 0) lies inside obstacle")
    assert rows[1]["reached"] is False and rows[1]["reason"] == "error"
    assert rows[0]["reached"] and rows[2]["reached"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["failed"] == 1 and summary["errors"][0]["run"] == 1
    assert outcome.failed == 1


def test_second_run_skips_finished_rows(write_sweep, tmp_path):
    spec = load_sweep(write_sweep(SWEEP))
    out = tmp_path / "out"
    first = run_sweep(spec, out, size=1, progress=False)
    assert (first.ran, first.reused) == (4, 0)
    second = run_sweep(spec, out, progress=False)
    assert (second.ran, second.reused, second.tasks) == (0, 4, 0)
    assert second.rows == first.rows


def test_interrupted_sweep_reruns_only_the_unfinished_runs(write_sweep, tmp_path):
    spec = load_sweep(write_sweep(SWEEP))
    out = tmp_path / "out"
    first = run_sweep(spec, out, size=1, progress=False)
    lines = (out / "rows.jsonl").read_text().splitlines()
    # as if killed while writing the third row: two whole rows and half a line
    (out / "rows.jsonl").write_text("\n".join(lines[:2]) + "\n" + lines[2][:40])
    again = run_sweep(spec, out, size=1, progress=False)
    assert (again.ran, again.reused) == (2, 2)
    assert [r["run"] for r in again.rows] == [0, 1, 2, 3]
    assert [r["fingerprint"] for r in again.rows] == [r["fingerprint"] for r in first.rows]


def test_changed_runs_are_run_again_and_unchanged_ones_reused(write_sweep, tmp_path):
    out = tmp_path / "out"
    run_sweep(load_sweep(write_sweep(SWEEP)), out, progress=False)
    changed = load_sweep(write_sweep(SWEEP.replace("[0.0, 0.01]", "[0.0, 0.02]")))
    outcome = run_sweep(changed, out, progress=False)
    assert (outcome.ran, outcome.reused) == (2, 2)  # the noise 0 runs are unchanged
    assert [r["sensors.position_noise"] for r in outcome.rows] == [0.0, 0.0, 0.02, 0.02]


def test_failed_rows_are_kept_unless_retried(write_sweep, tmp_path):
    spec = load_sweep(write_sweep('[sweep.grid]\n"voyage.goal" = [[11.0, 0.0]]\n'))
    out = tmp_path / "out"
    run_sweep(spec, out, progress=False)
    assert run_sweep(spec, out, progress=False).ran == 0
    assert run_sweep(spec, out, retry_failed=True, progress=False).ran == 1


def test_trajectories_only_when_asked(write_sweep, tmp_path):
    spec = load_sweep(write_sweep('[sweep.grid]\n"voyage.goal" = [[3.0, 0.0], [3.0, 1.0]]\n'))
    run_sweep(spec, tmp_path / "plain", progress=False)
    assert not (tmp_path / "plain" / "trajectories").exists()
    run_sweep(spec, tmp_path / "kept", keep_trajectories=True, progress=False)
    files = sorted(p.name for p in (tmp_path / "kept" / "trajectories").iterdir())
    assert files == ["run-00000.csv", "run-00001.csv"]
    header = (tmp_path / "kept" / "trajectories" / files[0]).read_text().splitlines()[0]
    assert header.startswith("t,")


@pytest.mark.parametrize(("pending", "workers", "size"), [(200, 2, 16), (7, 2, 1), (40, 1, 10)])
def test_tasks_group_voyages(pending, workers, size):
    from autovoyage.sweep.runner import task_size

    assert task_size(pending, workers) == size


def test_results_files_are_replaced_whole_or_not_at_all(write_sweep, tmp_path, monkeypatch):
    """A write that fails half-way leaves the previous file and no temporary beside it."""
    from autovoyage.sweep import results

    spec = load_sweep(write_sweep('[sweep.grid]\n"voyage.goal" = [[3.0, 0.0], [3.0, 1.0]]\n'))
    out = tmp_path / "out"
    outcome = run_sweep(spec, out, progress=False)
    varied = varied_columns(spec.varied, outcome.rows)
    write_results(outcome.rows, varied, out)
    before = (out / "parameters.png").read_bytes()

    def broken(rows, varied, path):
        path.write_bytes(b"half a png")
        raise OSError("disk full")

    monkeypatch.setattr(results, "_plot_parameters", broken)
    with pytest.raises(OSError, match="disk full"):
        write_results(outcome.rows[:1], varied, out)
    assert (out / "parameters.png").read_bytes() == before
    assert sorted(p.name for p in out.iterdir() if p.name.startswith(".")) == []
    assert len(pq.read_table(out / "results.parquet")) == 1  # written before the failure
    json.loads((out / "summary.json").read_text())  # strict JSON, whole


def test_runs_that_share_a_voyage_keep_their_own_values(write_sweep, tmp_path):
    """A variable the scenario does not read (``foo``) makes every run the same voyage: it is
    simulated once, and each row still shows its own run's value of ``foo``."""
    spec = load_sweep(write_sweep("samples = 3\nseed = 1\n[sweep.uniform]\nfoo = [0.0, 1.0]\n"))
    assert len({r.fingerprint for r in spec.runs}) == 1 < len(spec.runs) == 3
    out = tmp_path / "out"
    outcome = run_sweep(spec, out, progress=False)
    rows = _table(spec, outcome, out)
    assert [row["foo"] for row in rows] == [run.values["foo"] for run in spec.runs]
    assert len({row["foo"] for row in rows}) == 3
