# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Backstepping maneuvering control (thesis ch. 8.2, eq. 8.5-8.39)
#
# Claims checked at the end:
#
# 1. alpha1 = -K~1 R'(eta - eta_d) + R' eta_d^s v_s (eq. 8.15, minus sign; eq. 8.21 drops it).
# 2. The chain-rule derivative of alpha1 splits into sigma1 and alpha1^s exactly as
#    eq. 8.28-8.29 state (CasADi's jacobians against the closed forms).
# 3. Along the closed loop with the design model and the exact bias, M z2' = -(D + K2) z2
#    (eq. 8.39) holds identically, and V2' <= -z1'K1 z1 - z2'(K2 - I/(4 kappa1)) z2 (eq. 8.35)
#    for kappa1 > 0.
# 4. kappa1 = 0 (the thesis' results): 8.35 is undefined, but without Young's inequality
#    V2' <= -[z1; z2]' Q [z1; z2], Q = [[K1, -I/2], [-I/2, sym(D) + K2]], and Q > 0 for the
#    thesis' gains, so V2 decreases strictly: the cascade 8.38-8.39 is stable.

# %%
import os

import numpy as np

from autovoyage.control import BacksteppingGains
from autovoyage.symbolic import backstepping as bs

FAST = os.environ.get("AUTOVOYAGE_FAST") == "1"
rng = np.random.default_rng(0)
gains = BacksteppingGains()
alpha1_dot = bs.alpha1_derivative()
closed_loop = bs.closed_loop_check()
print(alpha1_dot)


def sample():
    eta, nu = rng.normal(size=3) * [5, 5, 2], rng.normal(size=3) * [0.2, 0.1, 0.05]
    path = [
        rng.normal(size=3) * 5,
        rng.normal(size=3) * 3,
        rng.normal(size=3) * 3,
        rng.uniform(0, 0.2),
        rng.normal() * 0.01,
        rng.normal() * 0.1,
    ]
    return eta, nu, path


# %% Claim 2: chain rule against the closed forms
n = 100 if FAST else 1000
err_sigma = err_alpha = 0.0
for _ in range(n):
    eta, nu, path = sample()
    out = [np.array(v).ravel() for v in alpha1_dot(eta, nu, *path, gains.K1, 0.3, gains.mu)]
    err_sigma = max(err_sigma, np.max(np.abs(out[0] - out[2])) / (1 + np.max(np.abs(out[2]))))
    err_alpha = max(err_alpha, np.max(np.abs(out[1] - out[3])) / (1 + np.max(np.abs(out[3]))))
print(
    f"max relative |sigma1 derived - 8.28| = {err_sigma:.1e}, |alpha1^s - 8.29| = {err_alpha:.1e}"
)

# %% Claim 3: closed loop and the bound 8.35 (kappa1 = 0.5)
worst_residual, worst_gap = 0.0, -np.inf
for _ in range(n):
    eta, nu, path = sample()
    b = rng.normal(size=3)
    res, v2dot, bound, _ = (
        np.array(v).ravel()
        for v in closed_loop(eta, nu, *path, b, gains.K1, gains.K2, 0.5, gains.mu)
    )
    worst_residual = max(worst_residual, np.max(np.abs(res)))
    worst_gap = max(worst_gap, v2dot[0] - bound[0])
print(
    f"max |M z2' + (D + K2) z2| = {worst_residual:.1e};  max (V2' - bound 8.35) = {worst_gap:.3e}"
)

# %% Claim 4: kappa1 = 0
margin = bs.kappa0_margin(np.array(gains.K1), np.array(gains.K2))
worst0 = -np.inf
for _ in range(n):
    eta, nu, path = sample()
    _, v2dot, _, bound0 = (
        np.array(v).ravel()
        for v in closed_loop(eta, nu, *path, rng.normal(size=3), gains.K1, gains.K2, 0.0, gains.mu)
    )
    worst0 = max(worst0, v2dot[0] - bound0[0])
print(f"smallest eigenvalue of Q = {margin:.4f};  max (V2' + z'Qz) = {worst0:.3e}")

# %% [markdown]
# ## Claims

# %%
assert err_sigma < 1e-12 and err_alpha < 1e-12
assert worst_residual < 1e-9, "eq. 8.39 does not hold"
assert worst_gap <= 1e-9, "V2' exceeds the bound 8.35"
assert margin > 0 and worst0 <= 1e-9, "kappa1 = 0: V2 is not strictly decreasing"
