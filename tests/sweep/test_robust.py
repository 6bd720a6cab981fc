"""Robust tuning over a sweep: on a Dask client it returns what the serial tuner returns."""

import numpy as np
import pytest

from autovoyage.control.gains import pack_gains
from autovoyage.errors import InputError
from autovoyage.sweep import load_sweep
from autovoyage.sweep.robust import client_map, tune_over_sweep

SWEEP = """\
samples = 3
seed = 4
[sweep.uniform]
"environment.current" = [[-0.01, -0.01], [0.01, 0.01]]
"""


def _same(a, b):
    """Gains, costs, per-run shares and history agree to 1e-9 (relative)."""
    ra, rb = a.result, b.result
    assert np.allclose(pack_gains(ra.backstepping, ra.pid), pack_gains(rb.backstepping, rb.pid),
                       rtol=1e-9, atol=0)  # fmt: skip
    assert ra.cost_before == pytest.approx(rb.cost_before, rel=1e-9)
    assert ra.cost_after == pytest.approx(rb.cost_after, rel=1e-9)
    assert ra.history == pytest.approx(rb.history, rel=1e-9)
    assert (ra.iterations, ra.evaluations) == (rb.iterations, rb.evaluations)
    assert [s.cost_after for s in ra.scenarios] == pytest.approx(
        [s.cost_after for s in rb.scenarios], rel=1e-9)  # fmt: skip
    if ra.surrogate_before is not None:
        assert ra.surrogate_after == pytest.approx(rb.surrogate_after, rel=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("method", ["nelder-mead", "gradient"])
def test_tuning_on_the_cluster_equals_the_serial_tuning(write_sweep, client, method):
    spec = load_sweep(write_sweep(SWEEP))
    kw = {"method": method, "horizon": 3.0, "maxiter": 2}
    serial = tune_over_sweep(spec, **kw)
    parallel = tune_over_sweep(spec, client=client, task_size=1, **kw)
    assert parallel.workers == 2 and serial.workers == 1
    assert serial.result.cost_after <= serial.result.cost_before
    assert serial.result.cost_after < serial.result.cost_before or method == "nelder-mead"
    _same(serial, parallel)
    assert parallel.mean_before == pytest.approx(parallel.result.cost_before / 3, rel=1e-12)


@pytest.mark.slow
def test_client_map_keeps_the_order_and_raises_what_func_raises(client):
    fmap = client_map(client, size=2)
    assert fmap(abs, [-3, 1, -4, 1, -5]) == [3, 1, 4, 1, 5]
    assert fmap(abs, []) == []
    with pytest.raises(TypeError):
        fmap(abs, [1, "x"])


def test_a_sweep_varying_gains_cannot_be_tuned(write_sweep, tmp_path):
    (tmp_path / "g.toml").write_text("[backstepping]\nmu = 0.1\n")
    spec = load_sweep(write_sweep('[sweep.grid]\ngains = ["g.toml"]\n'))
    with pytest.raises(InputError, match="varies `gains` cannot be tuned"):
        tune_over_sweep(spec, horizon=2.0)


def test_an_unknown_law_is_refused_before_any_worker_is_asked(write_sweep):
    spec = load_sweep(write_sweep(""))
    with pytest.raises(InputError, match=r"`law` must be .* got 'lqr'"):
        tune_over_sweep(spec, law="lqr", client=object())  # never touched


def test_lost_workers_are_one_autovoyage_error_line():
    """A cluster that loses its workers mid-tuning is one line, not a distributed traceback."""
    import types

    from distributed import KilledWorker

    from autovoyage.errors import AutoVoyageError

    class LostCluster:  # the few Client methods client_map uses
        def scheduler_info(self):
            return {"workers": {"a": {}, "b": {}}}

        def map(self, func, *args, pure=True):
            return ["f1", "f2"]

        def gather(self, futures):
            raise KilledWorker("run-abc", types.SimpleNamespace(address="tcp://10.0.0.5:4242"), 3)

        def cancel(self, futures):
            self.cancelled = futures

    cluster = LostCluster()
    with pytest.raises(AutoVoyageError) as info:
        client_map(cluster)(abs, [1, 2, 3])
    assert str(info.value).startswith("robust tuning lost its workers (KilledWorker: ")
    assert "\n" not in str(info.value) and len(str(info.value)) < 300
    assert cluster.cancelled == ["f1", "f2"]
