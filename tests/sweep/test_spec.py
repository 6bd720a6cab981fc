"""The sweep specification: runs, draws, derived keys, and one-line errors naming the key."""

import itertools
import math

import pytest

from autovoyage.errors import InputError
from autovoyage.sweep import load_sweep


def test_grid_times_samples_gives_every_combination_samples_times(write_sweep):
    spec = load_sweep(write_sweep("""\
samples = 3
seed = 4
[sweep.uniform]
"environment.current" = [[-0.02, -0.01], [0.02, 0.01]]
"voyage.speed" = [0.05, 0.1]
[sweep.grid]
"sensors.position_noise" = [0.0, 0.01]
"moving_obstacles[0].heading" = [3.0, 3.1, 3.2]
"""))
    assert len(spec.runs) == 2 * 3 * 3
    combos = [(r.values["sensors.position_noise"], r.values["moving_obstacles[0].heading"])
              for r in spec.runs]
    for combo in itertools.product([0.0, 0.01], [3.0, 3.1, 3.2]):
        assert combos.count(combo) == 3
    for run in spec.runs:
        cx, cy = run.values["environment.current"]
        assert -0.02 <= cx <= 0.02 and -0.01 <= cy <= 0.01  # element-wise bounds
        scn = spec.scenario(run)  # the values reach the scenario
        assert scn.current == (cx, cy)
        assert scn.speed == run.values["voyage.speed"]
        assert scn.position_noise == run.values["sensors.position_noise"]
        assert scn.moving_obstacles[0].heading == run.values["moving_obstacles[0].heading"]
    assert len({tuple(r.values["environment.current"]) for r in spec.runs}) == len(spec.runs)
    assert spec.varied == ("environment.current", "voyage.speed", "sensors.position_noise",
                           "moving_obstacles[0].heading")


def test_draws_keep_their_values_when_samples_grow(write_sweep):
    body = '\nseed = 2\n[sweep.uniform]\n"environment.current" = [[-0.02, -0.02], [0.02, 0.02]]\n'
    few = load_sweep(write_sweep("samples = 2" + body, "a.toml"))
    many = load_sweep(write_sweep("samples = 5" + body, "b.toml"))
    assert [r.fingerprint for r in few.runs] == [r.fingerprint for r in many.runs[:2]]


def test_derived_current_from_speed_and_direction(write_sweep):
    spec = load_sweep(write_sweep("""\
samples = 2
[sweep.uniform]
current_speed = [0.0, 0.03]
[sweep.grid]
current_direction = [0, 90]
[sweep.derived]
"environment.current" = "[current_speed * cos(radians(current_direction)), current_speed * sin(radians(current_direction))]"
"sensors.seed" = "100 + run"
"""))
    for run in spec.runs:
        v, d = run.values["current_speed"], math.radians(run.values["current_direction"])
        scn = spec.scenario(run)
        assert scn.current == pytest.approx((v * math.cos(d), v * math.sin(d)), abs=1e-15)
        assert scn.seed == 100 + run.index


def test_gains_file_per_run_from_the_grid(write_sweep, tmp_path):
    (tmp_path / "a.toml").write_text("[backstepping]\nmu = 0.5\n")
    (tmp_path / "b.toml").write_text("[backstepping]\nmu = 1.5\n")
    spec = load_sweep(write_sweep('[sweep.grid]\ngains = ["a.toml", "b.toml"]\n'))
    assert [r.gains.name for r in spec.runs] == ["a.toml", "b.toml"]
    assert spec.runs[0].fingerprint != spec.runs[1].fingerprint


@pytest.mark.parametrize(
    ("body", "names"),
    [
        ('[sweep.grid]\n"environment.flow" = [0.0]\n', "environment.flow"),
        ('[sweep.grid]\n"sensors.position_noise" = [0.0, -1.0]\n', "sensors.position_noise"),
        ('[sweep.grid]\n"moving_obstacles[3].heading" = [0.0]\n', "moving_obstacles[3].heading"),
        ('[sweep.grid]\n"environment..current" = [0.0]\n', "environment..current"),
        ('[sweep.grid]\n"sensors.seed" = []\n', "sensors.seed"),
        ('[sweep.uniform]\n"voyage.speed" = [0.2, 0.1]\n', "voyage.speed"),
        ('[sweep.uniform]\n"environment.current" = [[0.0], [0.1, 0.1]]\n',
         "environment.current"),
        ('[sweep.uniform]\n"environment.current" = [0.0, 0.1]\n', "environment.current"),
        ('[sweep.derived]\n"sensors.seed" = "runs + 1"\n', "sensors.seed"),
        ('[sweep.derived]\n"sensors.seed" = "__import__(1)"\n', "sensors.seed"),
        ("samples = 0\n", "sweep.samples"),
        ("samples = 1%s\n" % ("0" * 400), "sweep.samples"),  # too large for a float
        ("seed = 1%s\n" % ("0" * 400), "sweep.seed"),
        # values no results column can hold, refused before any voyage runs
        ("[sweep.grid]\nfoo = [1%s]\n" % ("0" * 30), "foo"),
        ('[sweep.grid]\nfoo = [{ a = 1 }]\n', "foo"),
        ("[sweep.grid]\nfoo = [1979-05-27]\n", "foo"),
        ('[sweep.derived]\n"sensors.position_noise" = "round(1e300)"\n',
         "sensors.position_noise"),
        ("repeat = 2\n", "sweep.repeat"),
        ('gains = "missing.toml"\n', "sweep.gains"),
    ],
)
def test_bad_spec_is_one_line_error_naming_the_key(write_sweep, body, names):
    with pytest.raises(InputError) as info:
        load_sweep(write_sweep(body))
    message = str(info.value)
    assert "\n" not in message
    assert names in message


def test_missing_base_scenario_names_the_key(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text('[sweep]\nscenario = "nowhere.toml"\n')
    with pytest.raises(InputError, match="sweep.scenario"):
        load_sweep(path)
