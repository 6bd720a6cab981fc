"""Encounter sweeps: the generator's cases as sweep runs, measured as `autovoyage encounters`."""

from dataclasses import replace

import pytest

from autovoyage.colregs.generator import base_scenario, encounter_set, multi_encounters, \
    sweep_encounters, with_vessels
from autovoyage.errors import InputError
from autovoyage.sweep import load_sweep, run_sweep, varied_columns, write_results


def _write(tmp_path, body):
    path = tmp_path / "enc.toml"
    path.write_text(f"[sweep]\n{body}")
    return path


def test_runs_are_the_generators_cases_with_their_variables(tmp_path):
    spec = load_sweep(_write(tmp_path, "encounters = { every = 40, seeds = 1 }\n"))
    cases = (sweep_encounters() + multi_encounters(1))[::40]
    assert [r.values["case"] for r in spec.runs] == [c.name for c in cases]
    assert spec.varied[:5] == ("case", "group", "bearing", "speed_ratio", "cpa_offset")
    for run, case in zip(spec.runs, cases, strict=True):
        assert run.values["bearing"] == case.bearing
        assert run.values["group"] == case.group
        # the run's scenario is the generator's own voyage with the case's vessels
        assert replace(spec.scenario(run), name="x") == \
            replace(with_vessels(base_scenario(), case), name="x")
    assert len({r.fingerprint for r in spec.runs}) == len(cases)


def test_a_fresh_draw_runs_that_draw_s_cases(tmp_path):
    spec = load_sweep(_write(tmp_path, "encounters = { every = 40, seeds = 1, draw = 2 }\n"))
    assert [r.values["case"] for r in spec.runs] == [c.name for c in encounter_set(2, 1)[::40]]
    assert not {r.values["case"] for r in spec.runs} & {c.name for c in encounter_set(0, 1)}
    multi = load_sweep(_write(tmp_path, "encounters = { single = false, seeds = 1, draw = 2 }\n"))
    assert [r.values["case"] for r in multi.runs] == [
        c.name for c in encounter_set(2, 1) if c.group == "multi"]


def test_grid_keys_apply_to_every_case(tmp_path):
    spec = load_sweep(_write(tmp_path, 'encounters = { every = 125 }\n[sweep.grid]\n'
                                       '"colregs.safety_distance" = [1.0, 1.5]\n'
                                       '[sweep.derived]\n"sensors.seed" = "run"\n'))
    assert len(spec.runs) == 2 * 3
    assert [spec.scenario(r).colregs.safety_distance for r in spec.runs] == [1.0] * 3 + [1.5] * 3
    assert [spec.scenario(r).seed for r in spec.runs] == list(range(6))


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ('scenario = "x.toml"\nencounters = {}\n', "`sweep.scenario` and `sweep.encounters`"),
        ("encounters = 5\n", "`sweep.encounters` must be a table"),
        ("encounters = { seed = 2 }\n", "unknown key `sweep.encounters.seed`"),
        ("encounters = { seeds = -1 }\n", "`sweep.encounters.seeds` must be a whole number in"),
        ("encounters = { seeds = 1000000000 }\n", "`sweep.encounters.seeds` must be a whole"),
        ("encounters = { every = nan }\n", "`sweep.encounters.every` must be a whole number >= 1"),
        ("encounters = { draw = inf }\n", "`sweep.encounters.draw` must be a whole number >= 0"),
        ("encounters = { every = 1%s }\n" % ("0" * 400), "`sweep.encounters.every` must be"),
        ("encounters = { duration = 1%s }\n" % ("0" * 400), "`sweep.encounters.duration` must be"),
        ("encounters = { every = 5 }\nsamples = 1%s\n" % ("0" * 400), "`sweep.samples` must be"),
        ("encounters = { every = 0 }\n", "`sweep.encounters.every` must be a whole number >= 1"),
        ("encounters = { every = 1.5 }\n", "`sweep.encounters.every` must be a whole number"),
        ("encounters = { draw = -1 }\n", "`sweep.encounters.draw` must be a whole number >= 0"),
        ("encounters = { single = 1 }\n", "`sweep.encounters.single` must be true or false"),
        ("encounters = { duration = -5 }\n", "`sweep.encounters.duration` must be a positive"),
        ("encounters = { single = false }\n", "selects no case"),
        ('encounters = {}\n[sweep.grid]\nbearing = [1, 2]\n', '"bearing" is reserved'),
        ("encounters = { every = 100 }\nsamples = 30000\n", "the sweep has 120000 runs"),
    ],
)
def test_bad_encounter_keys_are_one_line_errors(tmp_path, body, message):
    with pytest.raises(InputError) as info:
        load_sweep(_write(tmp_path, body))
    assert message in str(info.value) and "\n" not in str(info.value)


@pytest.mark.slow
def test_encounter_sweep_on_a_cluster_measures_what_the_encounters_command_does(tmp_path,
                                                                                client):
    from autovoyage.colregs.report import run_encounters, summarize_outcomes

    spec = load_sweep(_write(tmp_path, "encounters = { every = 125 }\n"))
    out = tmp_path / "out"
    outcome = run_sweep(spec, out, client=client, size=1, progress=False)
    rows = outcome.rows
    assert [r["status"] for r in rows] == ["ok"] * 3, [r.get("error") for r in rows]
    cases = sweep_encounters()[::125]
    expected, reference = run_encounters(cases, workers=1)
    for row, o in zip(rows, expected, strict=True):
        assert row["case"] == o.name
        assert row["encounter.reference_s"] == pytest.approx(reference, rel=1e-12)
        assert row["encounter.min_distance_m"] == pytest.approx(o.min_distance, rel=1e-9)
        assert row["encounter.delay"] == pytest.approx(o.delay, rel=1e-9)
        assert row["encounter.vessel[0].situation"] == o.vessels[0].situation
        assert row["encounter.vessel[0].rule"] == o.vessels[0].rule
        assert row["encounter.vessel[0].side"] == o.vessels[0].side
        assert row["encounter.vessel[0].side_ok"] == o.vessels[0].side_ok
    summary = write_results(rows, varied_columns(spec.varied, rows), out, plots=False)
    direct = summarize_outcomes(expected, reference, 1.0)
    for key in ("encounters", "contacts", "below_safety", "side_share", "situations", "met"):
        assert summary["encounters"][key] == direct[key], key
    assert summary["encounters"]["median_delay"] == pytest.approx(direct["median_delay"])
    # resumable like any sweep: nothing runs again
    assert run_sweep(spec, out, progress=False).ran == 0
