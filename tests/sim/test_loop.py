"""Every variant of the closed-loop step: its run-time generated C equals the CasADi step.

The voyage's variant is checked against its committed C in test_voyage.py; the other
variants (design plant, exact feedback, continuous RK4) are generated at run time, so the
same agreement is asserted for them here, on seeded random paths.
"""

import numpy as np
import pytest

from autovoyage.control import ObserverGains
from autovoyage.pathgen import StepwisePath
from autovoyage.sim.loop import measurement_valid
from autovoyage.sim.tracking import TrackingConfig, simulate_tracking


def _random_path(seed: int) -> StepwisePath:
    rng = np.random.default_rng(seed)
    path = StepwisePath([0.0, 0.0], lam=0.5, heading=0.0)
    p, heading = np.zeros(2), 0.0
    for _ in range(12):  # chords of 1.2-2 m, turns of at most 45 degrees: a stretch of the
        heading += rng.uniform(-np.pi / 4, np.pi / 4)  # generated C spans several segments
        p = p + rng.uniform(1.2, 2.0) * np.array([np.cos(heading), np.sin(heading)])
        path.extend(p)
    return path


VARIANTS = [
    {"plant": "design"},  # exact feedback: the continuous closed-loop RK4
    {"plant": "design", "observer": ObserverGains(), "dropouts": ((3.0, 5.0),)},
    {"plant": "maneuvering", "current": (0.01, -0.01)},  # exact feedback behind allocation
]


@pytest.mark.parametrize("law", ["backstepping", "pid"])
@pytest.mark.parametrize("variant", range(len(VARIANTS)))
def test_generated_variant_equals_the_casadi_step(law, variant):
    path = _random_path(10 * variant + (law == "pid"))
    base = {"law": law, "duration": 40.0, "dt": 0.05, "u_d": 0.3, "bias": (0.2, -0.1, 0.05),
            **VARIANTS[variant]}  # fmt: skip
    x0 = [0.2, -0.2, 0.1, 0.0, 0.0, 0.0]
    c = simulate_tracking(path, x0, TrackingConfig(**base, backend="c"))
    ref = simulate_tracking(path, x0, TrackingConfig(**base, backend="casadi"))
    for name in ("eta", "nu", "s", "tau", "tau_produced"):
        np.testing.assert_allclose(getattr(c, name), getattr(ref, name), rtol=0, atol=1e-9)
    assert c.s[-1] > 5.0  # past five segments: the window moved along the path
    for k in range(0, c.t.size, 40):  # and the step saw the path's own point at every s
        np.testing.assert_allclose(c.eta_d[:, k], path.reference(c.s[k]).eta_d, atol=1e-12)


def test_measurement_valid_marks_dropout_windows_half_open():
    t = np.arange(10) * 0.5
    valid = measurement_valid(t, [(1.0, 2.0), (4.0, 9.0)])
    assert valid.shape == (1, 10)
    np.testing.assert_array_equal(valid[0], [1, 1, 0, 0, 1, 1, 1, 1, 0, 0])
