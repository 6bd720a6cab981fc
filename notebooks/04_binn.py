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
# # The BINN shunting equation (thesis ch. 6.1, eq. 6.1-6.4)
#
# Claims checked at the end:
#
# 1. Activity stays in [-D, B] (with D = 1: Table 6.1's -1 is the bound -D, not D).
# 2. Explicit Euler on the linear form diverges above about dt = 2 / (A + E + B sum w), and
#    the implementation refuses such steps.
# 3. Activity decays by a constant factor per cell away from the target (72 per 4 m x 1 m
#    cell along a leg): linear float64 underflows within a few hundred cells, the log form keeps
#    the gradient.

# %%
import numpy as np

from autovoyage import InputError
from autovoyage.planning.binn import BINNParameters
from autovoyage.planning.binn.dynamics import ShuntingNetwork

p = BINNParameters()
net = ShuntingNetwork((30, 30), (1.0, 1.0))
target = np.zeros((30, 30), bool)
target[15, 29] = True
obstacle = np.zeros((30, 30), bool)
obstacle[5:25, 15] = True
net.set_inputs(target, obstacle)
net.step(300)
x = net.activity()
print(f"activity in [{x.min():.4f}, {x.max():.4f}], bounds [-D, B] = [{-p.D}, {p.B}]")

# %% Claim 2: the Euler bound, in the linear form of eq. 6.1 (one target, no obstacles)
w_sum = 4 * 1.0 + 4 / np.sqrt(2)
bound = 2.0 / (p.A + p.E + p.B * w_sum)
print(f"stability bound {bound:.5f} s; the implementation's bound {net.dt_stability:.5f} s")


def linear_euler(dt, steps=400, n=12):
    z = np.zeros((n, n))
    for _ in range(steps):
        pad = np.pad(np.maximum(z, 0), 1)
        s = sum(
            pad[1 + di : 1 + di + n, 1 + dj : 1 + dj + n] / np.hypot(di, dj)
            for di in (-1, 0, 1)
            for dj in (-1, 0, 1)
            if (di, dj) != (0, 0)
        )
        e = np.zeros((n, n))
        e[6, 6] = p.E
        z = z + dt * (-p.A * z + (p.B - z) * (e + s))
        if not np.all(np.isfinite(z)) or np.max(np.abs(z)) > 1e6:
            return np.inf
    return np.max(np.abs(z))


# The bound is conservative: at the target cell the rate is A + E + sum w x_j with x_j < B,
# so Euler diverges a little above it; at 1.2 times the bound the oscillation explodes.
below, above = linear_euler(0.95 * bound), linear_euler(1.2 * bound)
print(f"max |x| after 400 steps: dt = 0.95 bound -> {below:.3g}, 1.2 bound -> {above:.3g}")
try:
    ShuntingNetwork((5, 5), (1.0, 1.0), BINNParameters(dt=1.05 * net.dt_stability))
    refused = False
except InputError as exc:
    refused = True
    print("refused:", exc)

# %% Claim 3: decay per cell along a long leg
long = ShuntingNetwork((5, 300), (4.0, 1.0))
t = np.zeros((5, 300), bool)
t[2, 299] = True
long.set_inputs(t, np.zeros((5, 300), bool))
long.step(450)
row = long.log_activity()[2][::-1]
factor = np.exp(-np.diff(row[5:60]).mean())
underflow = int(np.argmax(np.exp(row) == 0.0))
print(
    f"decay factor per cell {factor:.1f}; linear activity underflows after {underflow} cells; "
    f"log-activity at 300 cells {row[-1]:.0f}"
)

# %% [markdown]
# ## Claims

# %%
assert x.min() >= -p.D and x.max() <= p.B
assert abs(bound - net.dt_stability) < 1e-12
assert below < 1.0 and above > 1e3, (below, above)
assert refused
assert 50 < factor < 100 and 150 < underflow < 200 and np.all(np.diff(row) < 0)
