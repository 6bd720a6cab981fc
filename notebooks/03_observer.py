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
# # Nonlinear passive observer with bias estimation (thesis ch. 8.1, Fossen and Strand 1999)
#
# Error dynamics. With eta~ = eta - eta_hat, nu~ = nu - nu_hat, b~ = b - b_hat and the design
# model as the plant, eq. 8.1-8.3 give (R = R(psi), psi measured)
#
#     eta~' = R nu~ - K2 eta~,   b~' = -T^-1 b~ - K3 eta~ (+ b' = 0),
#     M nu~' = -D nu~ + R' b~ - R' K4 eta~.
#
# In the frame rotated with the ship (psi held, the linear analysis of Fossen and Strand),
# this is linear and time invariant. Claims checked at the end:
#
# 1. The chosen gains (triple pole of each axis at 0.5 rad/s, `ObserverGains.from_bandwidth`)
#    make the error dynamics exponentially stable: every pole in the left half-plane, none
#    slower than 0.3 rad/s.
# 2. Fossen and Strand's passivity conditions hold: 1/T << K3/K4 < K2 on every axis.
# 3. The position loop's transfer (measurement to estimate) is a low-pass filter with unit
#    gain at low frequency; its Bode plot and margins are computed with python-control: phase
#    margin above 30 degrees, and stable for loop gains from 0.2 to 5 times the design.

# %%
import control as ct
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from autovoyage import CSADParameters
from autovoyage.control import ObserverGains

p = CSADParameters()
g = ObserverGains()
M, D = p.M(), p.D()
K2, K3, K4, T = (np.diag(v) for v in (g.K2, g.K3, g.K4, g.T))
Minv = np.linalg.inv(M)
Z, I = np.zeros((3, 3)), np.eye(3)
# state [eta~, nu~, b~] with psi = 0 (R = I)
A = np.block([[-K2, I, Z], [-Minv @ K4, -Minv @ D, Minv], [-K3, Z, -np.linalg.inv(T)]])
error_dynamics = ct.ss(A, np.zeros((9, 1)), np.eye(9), np.zeros((9, 1)))
poles = ct.poles(error_dynamics)
print("poles (rad/s):", np.sort_complex(poles).round(4))

# %% Position loop (north axis): the observer's model, closed by the injection of y~
# Open loop around the innovation: L(s) = C (sI - A0)^-1 B_inj, with the observer's own model
# A0 (no injection) and B_inj = [k2, k4/m, k3]'; from y to eta_hat: L / (1 + L).
m, d = np.diag(M)[0], np.diag(D)[0]
k2, k3, k4, t = g.K2[0], g.K3[0], g.K4[0], g.T[0]
A0 = np.array([[0.0, 1.0, 0.0], [0.0, -d / m, 1.0 / m], [0.0, 0.0, -1.0 / t]])
B_inj = np.array([[k2], [k4 / m], [k3]])
L = ct.ss(A0, B_inj, np.array([[1.0, 0.0, 0.0]]), 0.0)
loop = ct.feedback(L, 1)
gm, pm, wcg, wcp = ct.margin(L)
print(
    f"y -> eta_hat DC gain {float(ct.dcgain(loop)):.4f}; margins of L: gain {gm}, "
    f"phase {pm:.1f} deg at {wcp:.3f} rad/s"
)
omega = np.logspace(-3, 2, 400)
response = ct.frequency_response(loop, omega)
fig, ax = plt.subplots(figsize=(7, 4))
ax.semilogx(omega, 20 * np.log10(np.abs(np.asarray(response.magnitude).ravel())))
ax.set(xlabel="omega (rad/s)", ylabel="|eta_hat / y| (dB)", title="Observer position loop (north)")
ax.grid(True, which="both")
fig.savefig("observer_bode.png", dpi=100)

# %% [markdown]
# ## Claims

# %%
assert np.all(poles.real < 0), "the observer error dynamics are not stable"
rates = np.sort(-poles.real)
assert np.all(rates > 0.3), f"estimation slower than the design (0.5 rad/s): {rates}"
assert np.all(1 / np.diag(T) < 0.1 * np.diag(K3) / np.diag(K4))
assert np.all(np.diag(K3) / np.diag(K4) < np.diag(K2))
assert abs(float(ct.dcgain(loop)) - 1.0) < 0.01
assert pm > 30, f"phase margin {pm:.1f} deg"
# The loop holds integral (bias) action, so it is conditionally stable: the gain margin of L is
# a lower one (stable while the loop gain stays above gm times its design value). Check the
# closed loop for loop gains from a fifth to five times the design.
for k in (0.2, 0.5, 2.0, 5.0):
    assert np.all(ct.poles(ct.feedback(k * L, 1)).real < 0), f"unstable at loop gain x{k}"
assert gm < 0.2
