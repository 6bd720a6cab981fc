"""The one closed-loop step, and stretches of it: the voyage, the tuning twin and the reference.

Per step, from the state ``X`` (layout :data:`~autovoyage.symbolic.layout.STATE`):

1. path reference at s from a window of segments (eq. 8.41-8.45; ``pathgen.window_reference``);
2. control law on the feedback: backstepping (eq. 8.5-8.37) or PID (eq. 8.46-8.48);
3. actuators: the allocation QP with the azimuth-rate rule (``"allocation"``), a smooth cut of
   the demand to an ellipsoid of the thrusters' capacity (``"smooth"``, differentiable: the
   tuning twin) or the demand itself (``"ideal"``);
4. plant: CSAD's manoeuvring model with the current ``v_c`` and a NED force ``b``, or the
   design model (eq. 3.6-3.7) with the bias ``b``; one RK4 step (``symbolic.rk4``) with the
   actuator force held;
5. pose measurement y = eta + noise, and the observer's RK4 step (eq. 8.1-8.4); the
   measurement is there where ``valid`` says and the vessel is inside ``coverage``, the box
   [x_min, x_max, y_min, y_max] the position reference sees (MC-Lab's cameras lose the ship
   past about 4.5 m north, ch. 9.5);
6. s and the PID integral advance by explicit Euler; s stops at the end of the known path.

The observer is fed ``tau_produced``: the force the actuators are set to produce (after the
allocation and the azimuth-rate rule, B(alpha) f; the smooth cut for the twin; the demand for
ideal actuators), not the law's demand. Under saturation the demand is not what acts on the
hull; feeding it would make the observer's model disagree with the plant and push the
difference into b_hat. The allocation's output is known on board, so this is implementable.

``damping`` picks the vessel's damping set, the same for the plant and for the design model of
the law, the PID and the observer (each controller knows the model it is designed for):
Brørby's (2022) published set (:class:`~autovoyage.vessel.Damping`, the committed voyage) or the
linear sway-yaw terms of Clarke et al. (1983) at the transit speed :data:`CLARKE_U_REF`
(:meth:`~autovoyage.vessel.Damping.clarke_1983`), about 300 times Brørby's yaw damping.

``feedback="exact"`` replaces the observer by the true state and ``b`` (a reference for the
control laws alone); ``hold=False`` then integrates the whole closed loop [eta, nu, s, xi] as
one ODE with RK4 on the design plant, the law evaluated at every stage, so Lyapunov functions
can be checked along it without zero-order-hold errors.

The step freezes (returns its state with ``done`` = 1) once its event has happened: the
feedback pose inside the circle of acceptance of ``q_target`` (eq. 6.5). A stretch of N steps
therefore ends exactly at the event and the planner takes over there; runs without events
pass a target that is never reached.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from autovoyage.symbolic import allocation, backstepping, csad, observer, pathgen, pid
from autovoyage.symbolic.layout import GAINS, LOG, STATE
from autovoyage.symbolic.rk4 import rk4
from autovoyage.vessel import CSADParameters, Damping

__all__ = ["CLARKE_U_REF", "EVERYWHERE", "INPUT_NAMES", "K_SEGMENTS", "NO_TARGET",
           "PER_STEP_INPUTS", "LoopOptions", "step", "stretch"]

K_SEGMENTS = 3  # path segments visible to one step of the voyage
INPUT_NAMES = ("X", "noise", "valid", "in_service", "C", "i0", "s_end", "q_target", "R", "u_d",
               "v_c", "b", "dt", "gains", "coverage")  # fmt: skip
PER_STEP_INPUTS = 4  # X (the initial state of a stretch), noise, valid, in_service
NO_TARGET = (1e12, 1e12)  # q_target of runs without events: a circle nobody reaches [m]
EVERYWHERE = (-1e12, 1e12, -1e12, 1e12)  # coverage of a position reference that never drops
_LAWS = ("backstepping", "pid")
_ACTUATORS = ("allocation", "smooth", "ideal")
_PLANTS = ("maneuvering", "design")
_FEEDBACK = ("observer", "exact")
_DAMPING = ("brorby", "clarke")
_ALLOCATORS = ("daqp", "osqp")
# [m/s] the speed Clarke's linear derivatives are evaluated at and then held: the thesis'
# transit speed u_d (Damping.clarke_1983 scales them with U; they vanish in DP)
CLARKE_U_REF = 0.1


@dataclass(frozen=True)
class LoopOptions:
    """Which variant of the closed-loop step to build.

    Parameters
    ----------
    law : {"backstepping", "pid"}
        The control law.
    actuators : {"allocation", "smooth", "ideal"}
        Allocation QP with the azimuth-rate rule; the smooth capacity cut (differentiable);
        or the demand itself.
    plant : {"maneuvering", "design"}
        CSAD's nonlinear manoeuvring model (current and a NED force ``b``) or the design
        model with the bias ``b`` (it has no current: eq. 3.7).
    feedback : {"observer", "exact"}
        The observer's estimates, or the true state and ``b``.
    hold : bool
        True: the actuator force is held over the step (a sampled controller). False: RK4 of
        the whole closed-loop ODE; only with the design plant, ideal actuators and exact
        feedback.
    segments : int
        Path segments visible to the step (columns of ``C``).
    damping : {"brorby", "clarke"}
        The damping set of the plant and of the design model of the law, PID and observer:
        Brørby's (2022) published set (:class:`~autovoyage.vessel.Damping`) or
        ``Damping.clarke_1983(U=CLARKE_U_REF)``, Clarke's linear sway-yaw terms at the transit
        speed 0.1 m/s (see :attr:`params`).
    allocator : {"daqp", "osqp"}
        The QP solver of the allocation (tier 1 of
        :func:`~autovoyage.symbolic.allocation.allocation_qp`): DAQP on windows of facets (the
        default), or OSQP, set up once and updated on each call.

    Raises
    ------
    ValueError
        An option outside its choices, or ``hold=False`` with another set-up.
    """

    law: str = "backstepping"
    actuators: str = "allocation"
    plant: str = "maneuvering"
    feedback: str = "observer"
    hold: bool = True
    segments: int = K_SEGMENTS
    damping: str = "brorby"
    allocator: str = "daqp"

    def __post_init__(self) -> None:
        for name, value, choices in (("law", self.law, _LAWS), ("actuators", self.actuators,
                                      _ACTUATORS), ("plant", self.plant, _PLANTS),
                                     ("feedback", self.feedback, _FEEDBACK),
                                     ("damping", self.damping, _DAMPING),
                                     ("allocator", self.allocator, _ALLOCATORS)):  # fmt: skip
            if value not in choices:
                raise ValueError(f"`{name}` must be one of {choices}, got {value!r}")
        continuous = (self.plant, self.actuators, self.feedback) == ("design", "ideal", "exact")
        if not self.hold and not continuous:
            raise ValueError("`hold=False` needs plant='design', actuators='ideal' and "
                             "feedback='exact'")  # fmt: skip
        if int(self.segments) != self.segments or self.segments < 1:
            raise ValueError(f"`segments` must be a positive integer, got {self.segments!r}")

    @property
    def is_voyage(self) -> bool:
        """True for the voyage's set-up, whose stretches are committed in ``generated/``."""
        return self == LoopOptions(self.law)

    @property
    def name(self) -> str:
        """The step Function's name: ``voyage_step_<law>`` for the voyage's set-up.

        Other variants are named by their options; a damping or allocator other than the
        default adds ``_<damping>`` or ``_<allocator>`` (``..._k3_clarke_osqp``), so each
        variant has its own runtime C.
        """
        if self.is_voyage:
            return f"voyage_step_{self.law}"
        hold = "" if self.hold else "_continuous"
        damping = "" if self.damping == "brorby" else f"_{self.damping}"
        allocator = "" if self.allocator == "daqp" else f"_{self.allocator}"
        return (f"loop_step_{self.law}_{self.actuators}_{self.plant}_{self.feedback}{hold}"
                f"_k{self.segments}{damping}{allocator}")  # fmt: skip

    @property
    def params(self) -> CSADParameters:
        """The vessel of the plant and of every design model in the step.

        ``"brorby"``: ``CSADParameters()``; ``"clarke"``:
        ``CSADParameters(damping=Damping.clarke_1983(U=CLARKE_U_REF))``. Hull, added mass and
        thrusters are CSAD's in both.
        """
        return _params(self)


def _params(opts: LoopOptions) -> CSADParameters:
    """The one place the damping option becomes vessel data (the plant's and the designs')."""
    if opts.damping == "clarke":
        return CSADParameters(damping=Damping.clarke_1983(U=CLARKE_U_REF))
    return CSADParameters()


def _capacity() -> np.ndarray:
    """Largest pure X, Y and N of CSAD's six azimuths [N, N, N m], from the vessel data."""
    from autovoyage.allocation import ThrustAllocator  # the LP lives with the allocator

    c = ThrustAllocator().capacity()
    return np.array([c.X_max, c.Y_max, c.N_max])


def _law(opts: LoopOptions, eta, nu, b_fb, xi, ref, g):  # noqa: ANN001, ANN202
    """Tau (body), s', xi', z1, z2 of the law at one instant."""
    eta_d, eta_d_s, eta_d_ss, v_s, v_s_t, v_s_s, moving = ref
    if opts.law == "backstepping":
        # At the end of the known path s is frozen (s' = 0): the update law is off, so the
        # law feeds forward neither v_s (zero there) nor omega (mu = 0), and alpha1' = sigma1.
        mu = ca.if_else(moving, GAINS.get(g, "mu"), 0.0)
        tau, s_dot, z1, z2 = backstepping.backstepping_law(_params(opts))(
            eta, nu, eta_d, eta_d_s, eta_d_ss, v_s, v_s_t, v_s_s, b_fb,
            *(GAINS.get(g, k) for k in ("K1", "K2", "kappa1")), mu,
        )  # fmt: skip
        xi_dot = ca.DM.zeros(3)
    else:
        tau, xi_dot, s_dot = pid.pid_law(_params(opts))(
            eta, nu, xi, eta_d, eta_d_s, v_s, *(GAINS.get(g, k) for k in ("Kp", "Ki", "Kd"))
        )
        z1 = z2 = ca.DM.zeros(3)
    return tau, ca.if_else(moving, s_dot, 0.0), xi_dot, z1, z2


def _actuate(opts: LoopOptions, tau, X, in_service, dt) -> dict:  # noqa: ANN001
    """Return what the smooth or ideal actuators do with the demand ``tau``.

    The allocation (``"allocation"``) is assembled in :func:`step` around its QP tiers.
    """
    f_prev, alpha_prev = STATE.get(X, "f_prev"), STATE.get(X, "alpha_prev")
    zeros6 = ca.DM.zeros(6)
    if opts.actuators == "smooth":
        # The allocation keeps the demand's direction and cuts its size to the capacity; here
        # the capacity is an ellipsoid with the pure-axis extremes as semi-axes, and the cut a
        # smooth maximum (differentiable everywhere).
        ratio = ca.norm_2(tau / ca.DM(_capacity()))
        keep = 1 / (1 + ratio**8) ** (1 / 8)
        return {"tau_produced": tau * keep, "thrust": zeros6, "alpha": alpha_prev,
                "f_applied": f_prev, "unmet": 1 - keep, "tier": 0.0}  # fmt: skip
    return {"tau_produced": tau, "thrust": zeros6, "alpha": alpha_prev, "f_applied": f_prev,
            "unmet": 0.0, "tier": 0.0}  # fmt: skip


def _plant_step(opts: LoopOptions, x, act: dict, v_c, b, dt):  # noqa: ANN001, ANN202
    p = _params(opts)
    if opts.plant == "design":
        return csad.design_rk4_step(p)(x, act["tau_produced"], b, dt)
    if opts.actuators == "allocation":
        return csad.rk4_step_tau(p)(
            x, csad.thrust_force(p)(act["thrust"], act["alpha"]), v_c, b, dt
        )
    return csad.rk4_step_tau(p)(x, act["tau_produced"], v_c, b, dt)


def step(options: LoopOptions | None = None) -> ca.Function:
    """Build one closed-loop step (see the module docstring).

    Parameters
    ----------
    options : LoopOptions, optional
        The variant; default the voyage's (backstepping, allocation, manoeuvring plant,
        observer, Brørby's (2022) damping).

    Returns
    -------
    casadi.Function ``options.name``
        Inputs ``X`` (51, :data:`STATE`), ``noise`` (3) measurement noise [m, m, rad],
        ``valid`` (1: a pose measurement, 0: dropout), ``in_service`` (6) thrusters (1/0),
        ``C`` (42, segments) segment window, ``i0`` index of its first segment, ``s_end``
        end of the known path, ``q_target`` (2) [m] and ``R`` [m] the event's circle of
        acceptance, ``u_d`` [m/s], ``v_c`` (2) NED current [m/s], ``b`` (3) NED force or
        design-model bias [N, N, N m], ``dt`` [s], ``gains`` (30, :data:`GAINS`),
        ``coverage`` (4) [x_min, x_max, y_min, y_max] where the pose is measured [m]
        (:data:`EVERYWHERE` for a reference that never drops).
        Outputs ``X_next`` (51) and ``log`` (33, :data:`LOG`) at the step's start.

    Notes
    -----
    Everything but the allocation's QP tiers is built in SX, so the generated C of a step is
    straight-line code with the common sub-expressions shared across the path, the law, the
    allocation's closed form, the plant and the observer: ``<name>_law`` (SX: reference, law,
    tier 0), the allocation's ``conditional`` (MX; the QP only where tier 0 is not optimal)
    and ``<name>_plant`` (SX: clip, azimuths, RK4 plant, observer). Variants without the
    allocation are one SX Function.
    """
    opts = options or LoopOptions()
    sym = {name: ca.SX.sym(name, *shape) for name, shape in _input_shapes(opts).items()}
    inputs = [sym[name] for name in INPUT_NAMES]
    front = _front(opts, sym)
    if opts.actuators != "allocation":
        X_next, log = _back(opts, sym, front, _actuate(opts, front["tau"], sym["X"],
                                                        sym["in_service"], sym["dt"]))  # fmt: skip
        return ca.Function(opts.name, inputs, [X_next, log], list(INPUT_NAMES),
                           ["X_next", "log"], _SX_OPTS)  # fmt: skip
    parts = allocation.allocation_parts(opts.params.thrusters, plugin=opts.allocator)
    X = sym["X"]
    f_prev, alpha_prev = STATE.get(X, "f_prev"), STATE.get(X, "alpha_prev")
    f_cf, case = parts.tier0(front["tau"], f_prev, sym["in_service"])
    mid = ca.vertcat(*(front[k] for k in _FRONT), f_cf, case)
    law = ca.Function(f"{opts.name}_law", inputs, [mid], list(INPUT_NAMES), ["mid"], _SX_OPTS)
    mid_sym, out_sym = ca.SX.sym("mid", mid.numel()), ca.SX.sym("out", f_cf.numel() + 2)
    front_sym = _unpack_front(mid_sym, front)
    thrust, alpha, tau_prod, f_applied, unmet, tier, _, f_qp = parts.finish(
        out_sym, alpha_prev, sym["in_service"], sym["dt"])  # fmt: skip
    act = {"tau_produced": tau_prod, "thrust": thrust, "alpha": alpha, "f_applied": f_applied,
           "unmet": unmet, "tier": tier, "f_qp": f_qp}  # fmt: skip
    plant = ca.Function(f"{opts.name}_plant", [*inputs, mid_sym, out_sym],
                        list(_back(opts, sym, front_sym, act)), _SX_OPTS)  # fmt: skip
    # the MX shell: law (SX), the allocation's select (MX, the QP where needed), plant (SX)
    mx = [ca.MX.sym(name, *_input_shapes(opts)[name]) for name in INPUT_NAMES]
    mid_mx = law(*mx)
    n_f = f_cf.numel()
    k_tau = _front_slice(front, "tau")
    X_mx = mx[0]
    # DAQP's first window around the last step's answer (a warm start across steps)
    out = parts.select(mid_mx[-1], mid_mx[k_tau], STATE.get(X_mx, "f_prev"), mx[3],
                       STATE.get(X_mx, "f_qp"), mid_mx[mid.numel() - 1 - n_f: mid.numel() - 1])
    X_next, log = plant(*mx, mid_mx, out)
    return ca.Function(opts.name, mx, [X_next, log], list(INPUT_NAMES), ["X_next", "log"])


# Common sub-expressions are merged when an SX Function is built (CasADi's "cse" option):
# the plant's thrust force and the azimuth rule's produced force are then one computation.
_SX_OPTS = {"cse": True}

# the law's results that the rest of the step reads, in the order ``<name>_law`` packs them
_FRONT = ("tau", "s_dot", "xi_dot", "z1", "z2", "eta_d", "v_s")


def _front_slice(front: dict, key: str) -> slice:
    start = 0
    for k in _FRONT:
        size = front[k].numel()
        if k == key:
            return slice(start, start + size)
        start += size
    raise KeyError(key)


def _unpack_front(mid: ca.SX, front: dict) -> dict:
    out = dict(front)
    for k in _FRONT:
        out[k] = mid[_front_slice(front, k)]
    return out


def _input_shapes(opts: LoopOptions) -> dict[str, tuple[int, int]]:
    return {"X": (STATE.size, 1), "noise": (3, 1), "valid": (1, 1), "in_service": (6, 1),
            "C": (pathgen.SEGMENT_SIZE, opts.segments), "i0": (1, 1), "s_end": (1, 1),
            "q_target": (2, 1), "R": (1, 1), "u_d": (1, 1), "v_c": (2, 1), "b": (3, 1),
            "dt": (1, 1), "gains": (GAINS.size, 1), "coverage": (4, 1)}  # fmt: skip


def _front(opts: LoopOptions, sym: dict) -> dict:
    """Path reference and law at the step's start (SX): everything before the actuators."""
    X, g = sym["X"], sym["gains"]
    ref = pathgen.window_reference(sym["C"], sym["i0"], STATE.get(X, "s"), sym["s_end"],
                                   sym["u_d"])  # fmt: skip
    if opts.feedback == "observer":
        eta_fb, nu_fb, b_fb = (STATE.get(X, k) for k in ("eta_hat", "nu_hat", "b_hat"))
    else:
        eta_fb, nu_fb, b_fb = STATE.get(X, "eta"), STATE.get(X, "nu"), sym["b"]
    tau, s_dot, xi_dot, z1, z2 = _law(opts, eta_fb, nu_fb, b_fb, STATE.get(X, "xi"), ref, g)
    return {"tau": tau, "s_dot": s_dot, "xi_dot": xi_dot, "z1": z1, "z2": z2,
            "eta_d": ref[0], "v_s": ref[3], "eta_fb": eta_fb}  # fmt: skip


def _back(opts: LoopOptions, sym: dict, front: dict, act: dict) -> tuple:
    """Plant, observer, s and xi updates, the event and the log (SX), from the law's results."""
    X, g, dt, b = sym["X"], sym["gains"], sym["dt"], sym["b"]
    x, x_hat, xi, s = (STATE.get(X, k) for k in ("x", "x_hat", "xi", "s"))
    s_end = sym["s_end"]
    if opts.hold:
        x_next = _plant_step(opts, x, act, sym["v_c"], b, dt)
        s_next, xi_next = s + dt * front["s_dot"], xi + dt * front["xi_dot"]
    else:  # RK4 of the closed loop [x; s; xi] on the design plant, the law at every stage

        def closed_loop_rhs(z):  # noqa: ANN001, ANN202
            ref_z = pathgen.window_reference(sym["C"], sym["i0"], z[6], s_end, sym["u_d"])
            tau_k, s_dot_k, xi_dot_k, _, _ = _law(opts, z[0:3], z[3:6], b, z[7:10], ref_z, g)
            eta_dot, nu_dot = csad.design_model(_params(opts))(z[0:3], z[3:6], tau_k, b)
            return ca.vertcat(eta_dot, nu_dot, s_dot_k, xi_dot_k)

        z_next = rk4(closed_loop_rhs, ca.vertcat(x, s, xi), dt)
        x_next, s_next, xi_next = z_next[0:6], z_next[6], z_next[7:10]
    s_next = ca.fmin(s_next, s_end)
    if opts.feedback == "observer":
        eta, coverage = STATE.get(X, "eta"), sym["coverage"]
        y = eta + sym["noise"]
        seen = ca.logic_and(ca.logic_and(eta[0] >= coverage[0], eta[0] <= coverage[1]),
                            ca.logic_and(eta[1] >= coverage[2], eta[1] <= coverage[3]))
        x_hat_next, dropout = observer.observer_step(_params(opts))(
            x_hat, y, sym["valid"] * seen, act["tau_produced"],
            *(GAINS.get(g, k) for k in ("obs_K2", "obs_K3", "obs_K4", "obs_T", "obs_t_resume")), dt,
        )  # fmt: skip
    else:  # the "estimate" is the truth
        x_hat_next, dropout = ca.vertcat(x_next, b, 1.0), 0.0
    eta_fb = front["eta_fb"]
    event = ca.norm_2(eta_fb[0:2] - sym["q_target"]) <= sym["R"]  # eq. 6.5, on what it knows
    X_new = STATE.pack(x=x_next, x_hat=x_hat_next, s=s_next, xi=xi_next,
                       f_prev=act["f_applied"], alpha_prev=act["alpha"],
                       f_qp=act.get("f_qp", STATE.get(X, "f_qp")))  # fmt: skip
    done = STATE.get(X, "done")
    frozen = ca.logic_or(done > 0.5, event)
    X_frozen = X + ca.DM(STATE.pack(done=1.0)) * (1.0 - done)
    X_next = ca.if_else(frozen, X_frozen, X_new)
    log = LOG.pack(
        tau_commanded=front["tau"], tau_produced=act["tau_produced"], thrust=act["thrust"],
        alpha=act["alpha"], eta_d=front["eta_d"], v_s=front["v_s"], s_dot=front["s_dot"],
        z1=front["z1"], z2=front["z2"], unmet=act["unmet"], tier=act["tier"], dropout=dropout,
        event=frozen,
    )  # fmt: skip
    return X_next, log


def stretch(options: LoopOptions | None = None, steps: int = 250, name: str | None = None
            ) -> ca.Function:  # fmt: skip
    """Run ``steps`` closed-loop steps in one call (``mapaccum``), with per-step noise and flags.

    Parameters
    ----------
    options : LoopOptions, optional
        The variant of :func:`step`.
    steps : int
        Steps per call.
    name : str, optional
        The Function's name; default ``voyage_stretch_<law>`` for the voyage's set-up, else
        the step's name with ``_stretch<steps>``.

    Returns
    -------
    casadi.Function
        Inputs as :func:`step`, with ``X0`` the initial state and ``noise`` (3, N), ``valid``
        (1, N), ``in_service`` (6, N) per step. Outputs ``X`` (51, N) the state after each
        step and ``log`` (33, N).
    """
    opts = options or LoopOptions()
    f = step(opts)
    if name is None:
        name = (f"voyage_stretch_{opts.law}" if opts.is_voyage
                else f"{f.name()}_stretch{steps}")  # fmt: skip
    acc = f.mapaccum(f"{name}_acc", steps)
    X0 = ca.MX.sym("X0", STATE.size)
    per_step = [ca.MX.sym(f.name_in(i), f.size1_in(i), steps) for i in range(1, PER_STEP_INPUTS)]
    consts = [ca.MX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(PER_STEP_INPUTS, f.n_in())]
    X, log = acc(X0, *per_step, *[ca.repmat(v, 1, steps) for v in consts])
    return ca.Function(name, [X0, *per_step, *consts], [X, log],
                       ["X0", *INPUT_NAMES[1:]], ["X", "log"])  # fmt: skip
