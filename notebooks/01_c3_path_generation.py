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
# # Stepwise C^3 path generation (thesis ch. 7.2, Fig. 7.1)
#
# Claims checked at the end:
#
# 1. The 8 x 8 boundary conditions 7.3-7.7 have the solved (exact, rational) inverse used by
#    `path_segment`, and every segment meets them.
# 2. The path through the 8 waypoints of a Fig. 7.1-like example (lambda = 0.5) is C^3 at
#    every joint and psi_d is continuous.
# 3. Eq. 7.11 and the corrected eq. 7.12 equal CasADi's derivatives of psi_d; eq. 7.12 as
#    printed (denominators x'' + y'') does not. Eq. 7.4 as printed sets y'(1) from the x
#    chord; by symmetry it is y'(0) = (y_t - y_0)/|p_t - p_0|, which is what is used.
# 4. Eq. 7.10 with atan(y'/x') jumps by pi where x' changes sign; the four-quadrant form
#    does not.

# %%
import casadi as ca
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from autovoyage.pathgen import generate_path
from autovoyage.symbolic import pathgen as sym

M, M_inv = sym.boundary_matrix(), sym.boundary_inverse()
print("boundary conditions (rows: p(0), p(1), p'(0), p'(1), p''(0), p''(1), p'''(0), p'''(1))")
print(M.astype(int))
print("solved inverse, columns for p(1) and p'(1) of the coefficients a_4..a_7:")
print(M_inv[4:, [1, 3]])

# %% Fig. 7.1-like example: 8 waypoints, lambda = 0.5
waypoints = np.array(
    [[0, 0], [6, 4], [10, 12], [6, 20], [12, 27], [20, 25], [26, 16], [34, 14]], dtype=float
)
path = generate_path(waypoints, lam=0.5, lam_rule="fixed")  # the thesis: lambda = 0.5 m
samples = path.sample(200)
fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
axes[0].plot(samples["p"][1], samples["p"][0], label="p_d(s)")
axes[0].plot(waypoints[:, 1], waypoints[:, 0], "ko--", lw=0.7, label="waypoints")
axes[0].set(xlabel="East y (m)", ylabel="North x (m)", title="Path, lambda = 0.5")
axes[0].set_aspect("equal")
axes[0].legend()
axes[1].plot(samples["s"], samples["psi"])
axes[1].set(xlabel="s", ylabel="psi_d (rad)", title="Heading")
axes[2].plot(samples["s"], samples["curvature"])
axes[2].set(xlabel="s", ylabel="kappa (1/m)", title="Curvature")
fig.tight_layout()
fig.savefig("fig7_1_path.png", dpi=110)
jumps = path.joint_jumps()
print("largest jumps at joints, p p' p'' p''' (relative), psi (rad):", jumps)

# %% Eq. 7.11-7.12 against automatic differentiation
c, theta = ca.SX.sym("c", sym.SEGMENT_SIZE), ca.SX.sym("theta")
_, p1, p2, p3 = sym.path_point()(c, theta)
psi, psi_t, psi_tt = sym.heading()(c, theta)
x1, y1, x2, y2, x3, y3 = p1[0], p1[1], p2[0], p2[1], p3[0], p3[1]
cross = x1 * y2 - x2 * y1
printed_7_12 = (x1 * y3 - x3 * y1) / (x2 + y2) - 2 * cross * (x1 * x2 + y1 * y2) / (x2 + y2) ** 2
ad_t = ca.jacobian(psi, theta)
ad_tt = ca.jacobian(ad_t, theta)
check = ca.Function("check", [c, theta], [psi_t - ad_t, psi_tt - ad_tt, printed_7_12 - ad_tt])
errors = np.array(
    [[abs(float(v)) for v in check(seg.c, th)] for seg in path.segments for th in (0.2, 0.5, 0.8)]
)
print("max |7.11 - AD|, |7.12 corrected - AD|, |7.12 printed - AD|:", errors.max(axis=0))

# %% Eq. 7.10: atan(y'/x') against the four-quadrant heading
naive = []
for seg in path.segments:
    for th in np.linspace(0, 1, 50):
        d = np.array(sym.path_point()(seg.c, th)[1]).ravel()
        naive.append(np.arctan(d[1] / d[0]))
naive_jump = np.max(np.abs(np.diff(naive)))
print(f"largest step of atan(y'/x') between samples: {naive_jump:.2f} rad")

# %% [markdown]
# ## Claims

# %%
assert np.allclose(M_inv @ M, np.eye(8), atol=1e-14)
assert np.all(jumps[:4] < 1e-9) and jumps[4] < 1e-12, jumps
assert errors[:, 0].max() < 1e-9 and errors[:, 1].max() < 1e-7, errors.max(axis=0)
assert errors[:, 2].max() > 1e-3, "the printed eq. 7.12 should differ from the derivative"
assert naive_jump > 2.5, "atan(y'/x') should jump by about pi on this path"
assert np.max(np.abs(np.diff(samples["psi"]))) < 0.2
