import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from autovoyage.colregs.cpa import cpa_tcpa, outline_cpa

coord = st.floats(-30, 30)
vel = st.floats(-0.3, 0.3)


@given(coord, coord, vel, vel, coord, coord, vel, vel)
def test_cpa_is_the_least_centre_distance_over_time(x0, y0, u0, v0, x1, y1, u1, v1):
    d_cpa, t_cpa = cpa_tcpa([x0, y0], [u0, v0], [x1, y1], [u1, v1])
    t = np.linspace(-2000, 2000, 40001)
    rel = np.array([x1 - x0, y1 - y0])[:, None] + np.array([u1 - u0, v1 - v0])[:, None] * t
    dist = np.linalg.norm(rel, axis=0)
    # a relative speed below 1e-9 m/s counts as none (cpa_tcpa): over the 2000 s sampled
    # that is at most 2e-6 m of closing it leaves out
    assert d_cpa <= dist.min() + 1e-9 + 1e-9 * 2000
    if abs(t_cpa) < 1900:  # inside the sampled span: the distance there is the least
        k = np.argmin(np.abs(t - t_cpa))
        assert abs(dist[k] - d_cpa) < 0.05 + 1e-3 * abs(t_cpa) * 0


@given(coord, coord, st.floats(-np.pi, np.pi), st.floats(0.0, 0.2))
def test_outline_distance_never_exceeds_the_centre_distance(x, y, psi, speed):
    v = speed * np.array([np.cos(psi), np.sin(psi)])
    d_out, t = outline_cpa([0, 0], 0.0, [0.1, 0.0], [x, y], psi, v, (2.5, 0.4), horizon=200.0)
    centre = np.linalg.norm(np.array([x, y]) + (v - [0.1, 0.0]) * t)
    assert 0.0 <= d_out <= centre + 1e-9
