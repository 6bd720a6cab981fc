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
# 5. That is implausible for the hull: the linear derivatives of Clarke et al. (1983) at the
#    transit speed give m33 / d33 of about 15 s, D + D^T > 0, and a 0.5 N m yaw moment turns the
#    hull at under 0.2 rad/s, where the published set spins it up to over 4 rad/s.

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
# ## Plausibility of the yaw damping: Brørby (2022) against Clarke et al. (1983)
#
# Brørby's linear yaw damping N_r = -0.0168 N m s is tiny for a 2.58 m, 128 kg hull. An
# independent estimate is the regression of Clarke, Gedling & Hine (1983, Trans. RINA 125) for
# the linear sway-yaw derivatives from L, B, T and C_B. `Damping.clarke_1983` evaluates it at
# the transit speed u_d = 0.1 m/s (the derivatives are proportional to U and vanish in DP, so
# the speed is a choice: the thesis' transit speed), removes the added-mass (Munk) part that
# the plant already carries in C_A, and keeps Brørby's nonlinear terms. M_RB is about Lpp/2:
# its yaw entry is I_z + m x_g^2 (MCSimPython's I_z = m k66^2 is about the CG).

# %%
U_REF = 0.1  # [m/s] transit speed u_d of the thesis
sets = {"Brørby 2022": p, "Clarke 1983": replace(p, damping=Damping.clarke_1983(U=U_REF))}
print(f"{'':>12} {'Y_v':>7} {'Y_r':>7} {'N_v':>7} {'N_r':>8} {'m22/d22 s':>10} {'m33/d33 s':>10}")
for label, ps in sets.items():
    d, M_s, D_s = ps.damping, ps.M(), ps.D()
    print(f"{label:>12} {d.Y_v:7.3f} {d.Y_r:7.3f} {d.N_v:7.3f} {d.N_r:8.4f} "
          f"{M_s[1, 1] / D_s[1, 1]:10.1f} {M_s[2, 2] / D_s[2, 2]:10.1f}")  # fmt: skip
print(f"L/U at {U_REF} m/s = {p.hull.length_pp / U_REF:.1f} s")

# %% [markdown]
# Spin-up from rest under a constant yaw moment of 0.5 N m (no current), manoeuvring model.

# %%
N_SPIN, DT_SPIN = 0.5, 0.1  # [N m], [s]
T_SPIN = 2000.0 if FAST else 6000.0  # [s]; the published set needs about 500 s to reach 63 %
n_spin = int(T_SPIN / DT_SPIN)
t_spin = DT_SPIN * np.arange(1, n_spin + 1)
spin = {}
for label, ps in sets.items():
    acc = csad.rk4_step_tau(ps).mapaccum(n_spin)
    X = acc(np.zeros(6), ca.repmat(ca.DM([0, 0, N_SPIN]), 1, n_spin), ca.DM.zeros(2, n_spin),
            ca.DM.zeros(3, n_spin), ca.repmat(DT_SPIN, 1, n_spin))  # fmt: skip
    r_t = np.array(X)[5]
    t63 = t_spin[np.argmax(r_t >= 0.632 * r_t[-1])]
    spin[label] = (r_t, t63)
    at = {T: r_t[int(T / DT_SPIN) - 1] for T in (10, 60, 600)}
    print(f"{label:>12}: r(10 s) {at[10]:.3f}, r(60 s) {at[60]:.3f}, r(600 s) {at[600]:.3f}, "
          f"r({T_SPIN:.0f} s) {r_t[-1]:.3f} rad/s; 63 % after {t63:.0f} s")  # fmt: skip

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
pc = sets["Clarke 1983"]
Mc, Dc = pc.M(), pc.D()
assert np.all(np.linalg.eigvalsh(Dc + Dc.T) > 0), "Clarke's linear D is not dissipative"
assert 5.0 < Mc[2, 2] / Dc[2, 2] < 30.0, f"Clarke yaw time constant {Mc[2, 2] / Dc[2, 2]:.1f} s"
r_c, t63_c = spin["Clarke 1983"]
r_b, _ = spin["Brørby 2022"]
assert r_c[-1] < 0.2 and t63_c < 60.0, f"Clarke spin-up: {r_c[-1]:.3f} rad/s, {t63_c:.0f} s"
assert r_b[-1] > 4.0, f"published set: {r_b[-1]:.2f} rad/s under 0.5 N m"
