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
# # The CSAD model: mass and damping, their sources, and the linear design model
#
# Thesis ch. 3.1.2 (eq. 3.6-3.10). Claims checked at the end:
#
# 1. M = M_RB + M_A is symmetric positive definite (eq. 3.9).
# 2. The design model's D is the linearisation at nu = 0 of the manoeuvring model's damping.
# 3. Near rest the nonlinear manoeuvring model and the linear design model agree: a small
#    surge force gives the same speed to 1 %; at transit speed they part, and the table shows
#    by how much.
# 4. The yaw damping is weak: the yaw time constant (m33 / d33) is above an hour.

# %%
import os

import casadi as ca
import numpy as np

from autovoyage import CSADParameters
from autovoyage.symbolic import csad

FAST = os.environ.get("AUTOVOYAGE_FAST") == "1"
p = CSADParameters()
np.set_printoptions(precision=4, suppress=True)
print("M_RB =\n", p.M_RB())
print("M_A (symmetrised MCSimPython MA) =\n", p.M_A())
print("M =\n", p.M())
print("D (design, eq. 3.10) =\n", p.D())

# %% [markdown]
# Sources: hull and added mass from MCSimPython 0.1.6 (`vessel_json.json`,
# `vesselABC_json.json`); damping from Brørby (2022), btbrorby/csad_dp, in the structure of
# Skjetne et al. (2004). Five of Brørby's yaw-coupling terms (Y_r, Y_rr, Y_rv, Y_vr, N_vr)
# carry exactly CyberShip II's values (Skjetne et al. 2004, a 23.8 kg, 1.255 m model): they
# are borrowed, not identified on CSAD, and they make D(nu) indefinite, so the default
# `Damping()` leaves them out (the cell below shows the energy they would inject).

# %%
from dataclasses import replace

from autovoyage.vessel import Damping

nu_s = ca.SX.sym("nu", 3)
for label, damping in (("default", Damping()), ("Brørby 2022, full", Damping.brorby_2022())):
    pd = replace(p, damping=damping)
    P = ca.Function("P", [nu_s], [ca.dot(nu_s, csad._damping_force(pd, nu_s))])
    print(f"{label:>18}: nu^T D(nu) nu at (0, -0.33, 3) = {float(P([0, -0.33, 3])):8.3f} W")

# %%
nu = ca.SX.sym("nu", 3)
f = csad.maneuvering_rhs()
_, nu_dot = f(ca.DM.zeros(3), nu, ca.DM.zeros(6), ca.DM.zeros(6), ca.DM.zeros(2))
# M nu' = -D(nu) nu + ...  ->  the Jacobian of -M nu' at nu = 0 is the linear damping.
J = ca.Function("J", [nu], [-ca.mtimes(ca.DM(p.M()), ca.jacobian(nu_dot, nu))])
D_lin = np.array(J(np.zeros(3)))
print("linearised damping of the manoeuvring model =\n", D_lin)

# %%
design = csad.design_model()
step = csad.rk4_step()


def steady_surge(force, model, T=300.0 if FAST else 600.0, dt=0.1):
    x = np.zeros(6)
    for _ in range(int(T / dt)):
        if model == "nonlinear":
            u = np.r_[np.full(6, force / 6), np.zeros(6)]
            x = np.array(step(x, u, [0, 0], dt)).ravel()
        else:
            eta_dot, nu_dot = design(x[:3], x[3:], [force, 0, 0], [0, 0, 0])
            x = x + dt * np.r_[np.array(eta_dot).ravel(), np.array(nu_dot).ravel()]
    return x[3]


rows = [(F, steady_surge(F, "nonlinear"), steady_surge(F, "linear")) for F in (0.05, 1.0, 9.0)]
print(f"{'force N':>8} {'u nonlinear':>12} {'u linear':>10}")
for F, un, ul in rows:
    print(f"{F:8.2f} {un:12.4f} {ul:10.4f}")

# %%
m33, d33 = p.M()[2, 2], p.D()[2, 2]
print(f"yaw time constant m33/d33 = {m33 / d33:.0f} s")

# %% [markdown]
# ## Claims

# %%
M = p.M()
assert np.allclose(M, M.T) and np.all(np.linalg.eigvalsh(M) > 0), "M is not SPD"
assert np.allclose(D_lin, p.D(), atol=1e-12), f"linearisation differs:\n{D_lin - p.D()}"
F, un, ul = rows[0]
assert abs(un - ul) < 0.01 * ul, f"small-force speeds differ: {un} vs {ul}"
F, un, ul = rows[-1]
assert un < 0.5 * ul, "at 9 N the cubic surge damping should halve the linear model's speed"
assert m33 / d33 > 3600, "yaw damping is no longer weak: update the README's model notes"
