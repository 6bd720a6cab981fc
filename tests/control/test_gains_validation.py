"""Gain dataclasses and gains files: InputError for bad values and types (issue 16)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from autovoyage import InputError
from autovoyage.control import BacksteppingGains, ObserverGains, PIDGains
from autovoyage.control.gains import GAIN_MAX, read_gains, unpack_gains, write_gains

BAD_VECTORS = ["abc", {"a": 1}, (1.0, 2.0), ((0.1, 0.1), 0.1, 0.1), (1.0, True, 1.0),
               (1.0, math.nan, 1.0), (1j, 1.0, 1.0), None, 5, ("1", "2", "3")]  # fmt: skip
BAD_SCALARS = ["x", "2", [1, 2], {"a": 1}, None, 1j, True, math.nan, math.inf, -1.0, 2 * GAIN_MAX]


@pytest.mark.parametrize("value", BAD_VECTORS)
@pytest.mark.parametrize(("cls", "name"), [(BacksteppingGains, "K1"), (BacksteppingGains, "K2"),
                                           (PIDGains, "Kp"), (ObserverGains, "T")])  # fmt: skip
def test_bad_gain_vector_is_input_error_naming_the_gain(cls, name, value):
    with pytest.raises(InputError, match=rf"gain `{name}` must be 3 finite numbers"):
        cls(**{name: value})


@pytest.mark.parametrize("value", BAD_SCALARS)
@pytest.mark.parametrize(("cls", "name"), [(BacksteppingGains, "kappa1"), (BacksteppingGains, "mu"),
                                           (ObserverGains, "t_resume")])  # fmt: skip
def test_bad_scalar_gain_is_input_error_naming_the_gain(cls, name, value):
    with pytest.raises(InputError, match=rf"gain `{name}` must be"):
        cls(**{name: value})


def test_numpy_values_and_arrays_are_accepted_as_numbers():
    g = BacksteppingGains(K1=np.array([0.1, 0.2, 0.3]), mu=np.float64(0.5))
    assert g.K1 == (0.1, 0.2, 0.3) and g.mu == 0.5 and isinstance(g.mu, float)


def test_a_gain_above_the_largest_is_refused():
    with pytest.raises(InputError, match=r"gain `K2` must be at most 1e\+06"):
        BacksteppingGains(K2=(1e7, 1.0, 1.0))


@pytest.mark.parametrize("omega", ["x", None, 1j, math.nan, 0.0, -1.0, True])
def test_from_bandwidth_with_a_bad_omega_is_input_error(omega):
    with pytest.raises(InputError, match=r"`omega` must be"):
        PIDGains.from_bandwidth(omega)
    with pytest.raises(InputError, match=r"`omega` must be"):
        ObserverGains.from_bandwidth(omega)


def test_observer_from_bandwidth_with_bad_params_or_T_is_input_error():
    with pytest.raises(InputError, match=r"`params` must be CSADParameters"):
        ObserverGains.from_bandwidth(0.5, params="csad")
    with pytest.raises(InputError, match=r"`T` must be a number"):
        ObserverGains.from_bandwidth(0.5, T="1000")


@pytest.mark.parametrize("vector", ["abc", [[1, 2], 3], {"a": 1}, np.zeros(5)])
def test_unpack_gains_of_a_bad_vector_is_input_error(vector):
    with pytest.raises(InputError, match=r"gain vector"):
        unpack_gains(vector)


def test_gains_file_round_trip_and_unknown_table_hint(tmp_path):
    path = tmp_path / "g.toml"
    write_gains(path, BacksteppingGains(mu=0.5), PIDGains())
    assert BacksteppingGains.from_toml(path).mu == 0.5
    path.write_text("[backsteping]\nmu = 0.5\n")
    with pytest.raises(InputError, match=r"unknown table `\[backsteping\]`; did you mean "
                                         r"\[backstepping\]\?"):  # fmt: skip
        BacksteppingGains.from_toml(path)


def test_read_gains_with_a_bad_class_or_path_is_input_error(tmp_path):
    with pytest.raises(InputError, match=r"`cls` must be BacksteppingGains"):
        read_gains(tmp_path / "g.toml", dict)
    with pytest.raises(InputError, match=r"`path` must be a path, got 5"):
        read_gains(5, PIDGains)
    with pytest.raises(InputError, match=r"cannot read gains file .*missing\.toml"):
        read_gains(tmp_path / "missing.toml", PIDGains)


def test_a_table_that_is_not_a_table_is_input_error(tmp_path):
    path = tmp_path / "g.toml"
    path.write_text("pid = 5\n")
    with pytest.raises(InputError, match=r"\[pid\] must be a table, got `pid` = 5"):
        PIDGains.from_toml(path)
    with pytest.raises(InputError, match=r"\[pid\] must be a table, got \[1\]"):
        PIDGains.from_dict([1])
