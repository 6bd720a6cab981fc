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
# # A path the ship can follow: the lambda rule and a curvature-aware speed assignment
#
# The thesis leaves lambda of eq. 7.5 free and uses 0.5 m at every waypoint, and its speed
# assignment (eq. 7.13-7.15) moves the path point at a constant u_d. On the waypoints of its
# Fig. 9.7 (BINN cells 4 m x 1 m) that asks CSAD for yaw rates and accelerations it cannot
# give: its six azimuths yield about 9 N m, 0.12 rad/s^2 on 74 kg m^2. This notebook shows
# what AutoVoyage does instead and checks it.
#
# **Lambda rule.** lambda_i = lam min(|chord_i|, cap): each segment's end slope scales with
# its chord, so a turn spreads over the chord that makes it (a straight segment is linear in
# theta for lam = 1). Any lambda keeps the joints C^3: the slope at a joint is one segment's
# end slope and the next one's start slope (eq. 7.5), and p'' = p''' = 0 on both sides
# (eq. 7.6-7.7). The cap (twice the smaller BINN cell side in a voyage) stops a segment from
# starting much faster than its own chord allows, which would make it overshoot and double
# back.
#
# **Speed assignment.** The path point moves at u(theta) = u_d g(theta), g a Bernstein
# polynomial per segment (eq. 7.13-7.15 with u_d g in place of u_d:
# v_s = u_d g / |p'|, v_s^t = u_d' g / |p'|, v_s^theta = u_d (g' / |p'| - g p'.p'' / |p'|^3)).
# A linear programme chooses g as fast as allowed with |kappa| u <= r_max,
# |d(kappa u)/dt| <= r_dot_max and |du/dt| <= a_max, the limits a fraction (the margin) of
# CSAD's thrust capacity. In a voyage the next waypoint is decided 1 m before the waypoint
# being approached, and the profile of the segment being flown is replanned from where the
# path point is together with the new segment's, so the ship slows down before a hard turn.
#
# Claims checked at the end:
#
# 1. With the thesis' lambda = 0.5 m the curvature on the Fig. 9.7 waypoints reaches more
#    than 20 1/m; the chord rule lowers the worst curvature of the long segments.
# 2. Flown at a constant u_d = 0.1 m/s (the thesis), the path asks for |r_d| > 2 rad/s and
#    |r_d'| > 5 rad/s^2; with the profile planned one decision ahead, flown in time,
#    |r_d| <= r_max, |r_d'| <= r_dot_max (5 % for finite differences) and |u'| <= a_max
#    wherever the plan has no slack, and the slack left elsewhere is below 0.05.
# 3. v_s^s of the generated speed assignment is CasADi's derivative of v_s, to 1e-9.
# 4. v_s and v_s^s are continuous at every joint, and replanning the flown segment keeps
#    them where the path point is (bumpless, to 1e-9).

# %%
import casadi as ca
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from autovoyage.pathgen import generate_path
from autovoyage.pathgen.speed_profile import SpeedLimits, curvature
from autovoyage.symbolic import pathgen as sym

# the local waypoints of the thesis' Fig. 9.7 voyage (as the BINN chose them in AutoVoyage)
WAYPOINTS = np.array([
    [0.0, 12.0], [0.85, 16.7], [-0.11, 16.98], [-1.07, 17.26], [-0.91, 21.38], [1.17, 24.94],
    [2.29, 28.78], [4.36, 32.34], [5.32, 32.06], [6.01, 32.64], [11.48, 32.26], [14.6, 30.37],
    [14.48, 29.38], [18.33, 27.9], [22.42, 28.41], [26.39, 27.92], [30.49, 28.43], [30.0, 30.0],
])  # fmt: skip
U_D = 0.1
LIMITS = SpeedLimits.for_vessel(U_D, margin=0.8)
print(f"limits at margin 0.8: r_max {LIMITS.r_max:.3f} rad/s, r_dot_max "
      f"{LIMITS.r_dot_max:.4f} rad/s^2, a_max {LIMITS.a_max:.4f} m/s^2")

thesis = generate_path(WAYPOINTS, lam=0.5, lam_rule="fixed")
chord = generate_path(WAYPOINTS, lam=1.0, lam_cap=2.0)


def plan_ahead(waypoints, ahead=1.0):
    """As in a voyage: each waypoint is added 1 m of arc before the path's end, and the
    profile of the segment being flown is replanned from there with the new one."""
    path = generate_path(waypoints[:2], lam=1.0, lam_cap=2.0, limits=LIMITS)
    for q in waypoints[2:]:
        last = path.segments[-1]
        theta = np.linspace(0.0, 1.0, 2001)
        arc = np.cumsum(curvature(last.c, theta)[0]) / 2000
        theta0 = theta[np.searchsorted(arc, max(arc[-1] - ahead, 0.0))]
        path.extend(q, replan_from=theta0)
    return path


planned = plan_ahead(WAYPOINTS)
print(f"segments with slack (limits not kept): {sum(s.slack > 0 for s in planned.segments)} "
      f"of {len(planned.segments)}, largest {max(s.slack for s in planned.segments):.3f}")


def worst_curvature(path, min_chord=0.0):
    out = 0.0
    for seg in path.segments:
        if np.linalg.norm(seg.qt - seg.q0) >= min_chord:
            out = max(out, np.max(np.abs(curvature(seg.c, np.linspace(0, 1, 801))[1])))
    return out


k_thesis, k_chord = worst_curvature(thesis), worst_curvature(chord)
k_thesis_long, k_chord_long = worst_curvature(thesis, 3.0), worst_curvature(chord, 3.0)
print(f"worst curvature: thesis {k_thesis:.1f} 1/m, chord rule {k_chord:.1f} 1/m; on chords "
      f">= 3 m: {k_thesis_long:.1f} vs {k_chord_long:.1f} 1/m")


# %% Fly the path point in time: s' = v_s (RK2), then r_d = d psi_d / dt by differences
def fly(path, dt=0.05):
    s, t, rows = 0.0, 0.0, []
    while s < path.s_max - 1e-9:
        ref = path.reference(s, U_D)
        mid = path.reference(min(s + 0.5 * dt * ref.v_s, path.s_max), U_D)
        i, _ = path.locate(s)
        rows.append((t, s, ref.eta_d[2], ref.v_s * np.linalg.norm(ref.eta_d_s[:2]),
                     path.segments[i - 1].slack))  # fmt: skip
        s, t = s + dt * mid.v_s, t + dt
    t, s, psi, u, slack = np.array(rows).T
    r = np.gradient(psi, t)
    return {"t": t, "s": s, "u": u, "r": r, "r_dot": np.gradient(r, t),
            "u_dot": np.gradient(u, t), "slack": slack}  # fmt: skip


const = fly(thesis)
prof = fly(planned)
fig, axes = plt.subplots(3, 1, figsize=(10, 8), sharex=False)
axes[0].plot(const["s"], const["r"], lw=0.8, label="thesis: lambda 0.5 m, constant u_d")
axes[0].plot(prof["s"], prof["r"], label="chord rule + planned speed")
axes[0].axhline(LIMITS.r_max, color="k", ls=":")
axes[0].axhline(-LIMITS.r_max, color="k", ls=":")
axes[0].set(ylabel="r_d (rad/s)", ylim=(-1, 1))
axes[0].legend()
axes[1].plot(prof["s"], prof["r_dot"])
axes[1].axhline(LIMITS.r_dot_max, color="k", ls=":")
axes[1].axhline(-LIMITS.r_dot_max, color="k", ls=":")
axes[1].set(ylabel="r_d' (rad/s^2)")
axes[2].plot(prof["s"], prof["u"])
axes[2].set(xlabel="s", ylabel="u (m/s)")
fig.tight_layout()
fig.savefig("speed_assignment.png", dpi=110)
print(f"constant u_d: max |r_d| {np.max(np.abs(const['r'])):.2f} rad/s, max |r_d'| "
      f"{np.max(np.abs(const['r_dot'])):.1f} rad/s^2, time {const['t'][-1]:.0f} s")
print(f"planned: max |r_d| {np.max(np.abs(prof['r'])):.3f} rad/s, time {prof['t'][-1]:.0f} s")

# %% Claim 3: the theta-derivative of the generated speed assignment
c, theta = ca.SX.sym("c", sym.SEGMENT_SIZE), ca.SX.sym("theta")
v_s, _, v_s_theta = sym.speed()(c, theta, U_D, 0.0)
check = ca.Function("check", [c, theta], [v_s_theta - ca.jacobian(v_s, theta)])
err3 = max(abs(float(check(seg.c, th))) for seg in planned.segments
           for th in np.linspace(0.0, 1.0, 21))  # fmt: skip
print(f"v_s^s - d v_s/d theta: {err3:.1e}")

# %% Claim 4: continuity at joints; a replan of the flown segment is bumpless
speed = sym.speed()
jump = max(np.max(np.abs(np.array([float(v) for v in speed(a.c, 1.0, U_D, 0.0)])
                         - np.array([float(v) for v in speed(b.c, 0.0, U_D, 0.0)])))
           for a, b in zip(planned.segments, planned.segments[1:], strict=False))  # fmt: skip
before = generate_path(WAYPOINTS[:2], limits=LIMITS)
after = generate_path(WAYPOINTS[:2], limits=LIMITS)
after.extend(WAYPOINTS[2], replan_from=0.8)  # decided 1 m before the first waypoint
r0, r1 = before.reference(0.8, U_D), after.reference(0.8, U_D)
bump = max(abs(r1.v_s - r0.v_s), abs(r1.v_s_s - r0.v_s_s))
print(f"largest jump of v_s, v_s^t, v_s^s at a joint: {jump:.1e}; at the replan: {bump:.1e}")

# %% Claims
assert k_thesis > 20.0 and k_chord_long < k_thesis_long  # 1
assert np.max(np.abs(const["r"])) > 2.0 and np.max(np.abs(const["r_dot"])) > 5.0  # 2
ok = prof["slack"] == 0.0
assert np.max(np.abs(prof["r"][ok])) <= 1.05 * LIMITS.r_max
assert np.max(np.abs(prof["r_dot"][ok])) <= 1.05 * LIMITS.r_dot_max + 2e-3
assert np.max(np.abs(prof["u_dot"][ok])) <= 1.05 * LIMITS.a_max + 2e-3
assert max(seg.slack for seg in planned.segments) < 0.05
assert err3 < 1e-9  # 3
assert jump < 1e-9 and bump < 1e-9  # 4
