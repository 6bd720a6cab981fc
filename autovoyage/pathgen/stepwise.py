"""Stepwise (online) C^3 path generation through waypoints (thesis ch. 7.2).

A :class:`StepwisePath` starts at p0 and is extended one waypoint at a time, as the local
planner decides. Segment i joins q_0,i to q_t,i; its start slope is the previous segment's end
slope (lambda times its unit chord), so p, p', p'' and p''' are continuous at every joint
(p'' = p''' = 0 at both ends of every segment), including the joints where one global leg hands
over to the next: the path object does not know about legs at all, which is what makes the
transfer bumpless. Batch generation (:func:`generate_path`) is the same code called repeatedly.

The segment coefficients and every evaluation come from the generated C of
:mod:`autovoyage.symbolic.pathgen` (``backend="c"``) or its CasADi functions (``"casadi"``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from autovoyage.errors import InputError
from autovoyage.inputs import integer, real, show, vector
from autovoyage.pathgen.speed_profile import ProfilePlan, SpeedLimits, plan_profile, plan_profiles
from autovoyage.symbolic import pathgen as sym_pathgen
from autovoyage.types import FloatArray

__all__ = ["PathReference", "PathSegment", "StepwisePath", "generate_path"]

_ORDER = sym_pathgen.ORDER
LAMBDA_RULES = ("chord", "fixed")


def _call(name: str, backend: str, *args: object) -> list[FloatArray]:
    from autovoyage.codegen.load import call  # late: codegen's targets import symbolic

    return call(name, backend, *args)


@dataclass(frozen=True)
class PathSegment:
    """One 7th-order segment.

    Parameters
    ----------
    index : int
        i, 1-based as in the thesis: the segment active for s in [i - 1, i).
    q0, qt : ndarray, shape (2,)
        Start and end waypoints (m, NED).
    c : ndarray, shape (42,)
        [a_0..a_7, b_0..b_7, psi0, theta_s, g_0..g_11, h_0..h_11]: x and y coefficients, the
        unwrapped start heading, and the speed profile u / u_d (g before theta_s, h from it
        on; see :func:`autovoyage.symbolic.pathgen.speed_ratio`).
    lam : float
        lambda of the segment's end slope [m per unit theta] (eq. 7.5).
    slack : float
        How far the speed profile breaks the speed limits (0: within them; see
        :func:`~autovoyage.pathgen.speed_profile.plan_profile`).
    """

    index: int
    q0: FloatArray
    qt: FloatArray
    c: FloatArray
    lam: float = 0.5
    slack: float = 0.0


@dataclass(frozen=True)
class PathReference:
    """The path at one s (eq. 8.41-8.45).

    Parameters
    ----------
    s : float
        Path parameter; segment i = floor(s) + 1, theta = s - floor(s).
    eta_d, eta_d_s, eta_d_ss : ndarray, shape (3,)
        [x_d, y_d, psi_d] (m, m, rad) and its first and second s-derivatives.
    v_s, v_s_t, v_s_s : float
        Speed assignment (1/s) and its t- and s-derivatives, for the given u_d.
    """

    s: float
    eta_d: FloatArray
    eta_d_s: FloatArray
    eta_d_ss: FloatArray
    v_s: float
    v_s_t: float
    v_s_s: float


def _frozen(segment: PathSegment) -> PathSegment:
    for arr in (segment.q0, segment.qt, segment.c):
        arr.setflags(write=False)
    return segment


def _finite_point(q: object, name: str) -> FloatArray:
    """``q`` as an array (2,) of finite reals: not strings, bools, complex, NaN or ragged."""
    items = np.asarray(q).reshape(-1).tolist() if isinstance(q, np.ndarray) else q
    try:
        return np.array(vector(items, name, 2))
    except InputError:
        raise InputError(f"`{name}` must be a finite point (x, y), got {show(q)}") from None


class StepwisePath:
    """A C^3 path from p0 that grows one waypoint at a time.

    Parameters
    ----------
    p0 : array_like, shape (2,)
        Point of departure (m, NED).
    lam : float, optional
        With ``lam_rule="chord"`` (default) the factor of the rule lambda_i = lam |q_t,i -
        q_0,i|: each segment's end slope scales with its own chord, so a straight segment is
        linear in theta for lam = 1 and a turn spreads over the chord that makes it. With
        ``lam_rule="fixed"`` lambda itself [m], the same at every waypoint, as in the thesis
        (0.5 m in its results; then the turns after long chords are a few cm in radius).
    lam_cap : float, optional
        With the chord rule, lambda_i = lam min(|chord_i|, lam_cap) [m]: the shortest chord
        that may come next (a local planner's smallest cell). The end slope is the next
        segment's start slope (eq. 7.5), and a segment that starts faster than about twice
        its own chord overshoots its end and doubles back (a cusp, refused). Default: no cap.
    lam_rule : {"chord", "fixed"}, optional
        How lambda of eq. 7.5 is chosen per segment (see ``lam``). Either keeps every joint
        C^3: the slope at a joint is one segment's end slope and the next one's start slope
        (eq. 7.5), and the second and third derivatives vanish on both sides (eq. 7.6-7.7),
        whatever lambda is.
    limits : SpeedLimits, optional
        Plan each segment's speed profile within these limits (curvature-aware speed);
        default None: the thesis' constant u_d (g = 1).
    heading : float, optional
        Heading (rad) that psi_d should start closest to (e.g. the vessel's); psi_d is
        unwrapped from there. Default: in (-pi, pi].
    backend : {"c", "casadi"}, optional
        Generated C (default) or CasADi's functions.

    Examples
    --------
    A repeated waypoint is an error, not a NaN:

    >>> path = StepwisePath([0.0, 0.0])
    >>> _ = path.extend([10.0, 0.0]); _ = path.extend([10.0, 10.0])
    >>> path.reference(1.0).eta_d.round(6).tolist()   # the joint at waypoint 2, heading north
    [10.0, 0.0, 0.0]
    >>> path.extend([10.0, 10.0])
    Traceback (most recent call last):
    ...
    autovoyage.errors.InputError: waypoint 4 (10, 10) coincides with waypoint 3; ...
    """

    def __init__(
        self, p0: FloatArray, *, lam: float = 1.0, lam_rule: str = "chord",
        lam_cap: float | None = None, limits: SpeedLimits | None = None,
        heading: float | None = None, backend: str = "c",
    ) -> None:  # fmt: skip
        try:
            lam = real(lam, "lam", lo=0, lo_open=True)
        except InputError:
            raise InputError(f"`lam` must be positive, got {show(lam)}") from None
        if not isinstance(lam_rule, str) or lam_rule not in LAMBDA_RULES:
            raise InputError(f"`lam_rule` must be one of {LAMBDA_RULES}, got {show(lam_rule)}")
        if lam_cap is not None:
            try:
                lam_cap = real(lam_cap, "lam_cap", lo=0, lo_open=True)
            except InputError:
                raise InputError(f"`lam_cap` must be positive, got {show(lam_cap)}") from None
        self.lam_cap = lam_cap
        if limits is not None and not isinstance(limits, SpeedLimits):
            raise InputError(f"`limits` must be a SpeedLimits, got {type(limits).__name__}")
        if not isinstance(backend, str) or backend not in ("c", "casadi"):
            raise InputError(f"`backend` must be 'c' or 'casadi', got {show(backend)}")
        if heading is not None:
            try:
                heading = real(heading, "heading")
            except InputError:
                raise InputError(f"`heading` must be finite, got {show(heading)}") from None
        self.lam = float(lam)
        self.lam_rule = lam_rule
        self.limits = limits
        self.backend = backend
        self._heading0 = heading
        self._waypoints = [_finite_point(p0, "p0")]
        self._segments: list[PathSegment] = []
        # what _build made for each (q, replan_from) since the last extend: a planner previews
        # candidates, then extends by the one it chose; that one is not planned again (its
        # speed-profile LP is most of a decision's cost)
        self._built: dict[tuple, tuple[PathSegment, PathSegment | None]] = {}

    @property
    def waypoints(self) -> FloatArray:
        """Waypoints so far, shape (n + 1, 2)."""
        return np.array(self._waypoints)

    @property
    def segments(self) -> tuple[PathSegment, ...]:
        """Segments so far, in order."""
        return tuple(self._segments)

    @property
    def s_max(self) -> float:
        """End of the path parameter: the number of segments."""
        return float(len(self._segments))

    def window(self, i0: int, k: int) -> FloatArray:
        """Coefficients of segments i0 .. i0 + k - 1 (0-based) as columns, for a closed loop.

        Past the last segment the window repeats it (the step never selects those columns:
        ``symbolic.pathgen.window_reference`` clamps to the segments that exist).

        Parameters
        ----------
        i0 : int
            Index of the first segment of the window.
        k : int
            Columns of the window.

        Returns
        -------
        numpy.ndarray (42, k)
        """
        if not self._segments:
            raise InputError("the path has no segment yet; call `extend` first")
        last = len(self._segments) - 1
        return np.column_stack([self._segments[min(i0 + j, last)].c for j in range(k)])

    def extend(self, q: FloatArray, *, replan_from: float | None = None) -> PathSegment:
        """Append a segment from the last waypoint to ``q`` and return it.

        Parameters
        ----------
        q : (2,)
            The next waypoint [m], NED.
        replan_from : float, optional
            With speed limits: the theta of the last segment where the path point is now.
            The last segment's speed profile is then replanned from there together with the
            new segment's, so the vessel can slow down before the new segment's turn (see
            :func:`~autovoyage.pathgen.speed_profile.plan_profiles`); g and g' are kept
            where the point is, so the change is bumpless. Default: the new segment alone.

        Returns
        -------
        PathSegment
            The new segment (eq. 7.3-7.7), C^3 with the previous one.

        Raises
        ------
        InputError
            As :meth:`preview`.
        """
        segment, replanned = self._build(q, replan_from)
        if replanned is not None:
            self._segments[-1] = replanned
        self._segments.append(segment)
        self._waypoints.append(segment.qt)
        self._built.clear()  # the path changed: every build so far is of the old end
        return segment

    def preview(self, q: FloatArray, *, replan_from: float | None = None) -> PathSegment:
        """Return the segment that :meth:`extend` would append for ``q``, without appending it.

        A planner uses it to judge a candidate waypoint by the path it would make (the hull
        swept along it, its curvature, its speed profile's slack) before choosing it.

        Parameters
        ----------
        q : (2,)
            The next waypoint [m], NED.
        replan_from : float, optional
            As :meth:`extend`; the returned segment's slack then covers the replanned rest of
            the last segment too.

        Returns
        -------
        PathSegment
            The new segment (eq. 7.3-7.7), C^3 with the previous one.

        Raises
        ------
        InputError
            When ``q`` is not finite, coincides with the last waypoint, or would make the
            path stop (a cusp, |p_d^theta| = 0, as in a 180-degree reversal) or turn through
            more than pi inside one segment.
        """
        return self._build(q, replan_from)[0]

    def _build(self, q: FloatArray, replan_from: float | None
               ) -> tuple[PathSegment, PathSegment | None]:  # fmt: skip
        """The new segment, and the last one with its replanned profile (or None)."""
        qt = _finite_point(q, "q")
        if replan_from is not None:
            replan_from = real(replan_from, "replan_from")
        # everything the build reads besides the path itself (public, so it may be changed)
        key = (float(qt[0]), float(qt[1]), replan_from, self.lam, self.lam_rule, self.lam_cap,
               self.limits, self.backend)  # fmt: skip
        if key not in self._built:
            self._built[key] = self._make(qt, replan_from)
        return self._built[key]

    def _make(self, qt: FloatArray, replan_from: float | None
              ) -> tuple[PathSegment, PathSegment | None]:  # fmt: skip
        """Build the segment to ``qt`` (checked) from the path's end (see :meth:`_build`)."""
        q0 = self._waypoints[-1]
        k = len(self._waypoints) + 1  # 1-based number of the new waypoint
        chord = qt - q0
        spread = max(float(np.max(np.abs(np.array(self._waypoints + [qt])))), 1.0)
        if np.linalg.norm(chord) <= 1e-12 * spread:
            raise InputError(
                f"waypoint {k} ({qt[0]:.6g}, {qt[1]:.6g}) coincides with waypoint {k - 1}; "
                "a segment needs a nonzero chord"
            )
        length = float(np.linalg.norm(chord))
        if self.lam_rule == "chord":
            lam = self.lam * min(length, self.lam_cap or length)
        else:
            lam = self.lam
        if not self._segments:  # eq. 7.4: the first segment starts along its chord
            # the unit chord in the thesis; its own lambda with the chord rule, so that a
            # straight first segment is linear in theta for lam = 1
            slope0 = chord / length * (lam if self.lam_rule == "chord" else 1.0)
            psi0 = float(np.arctan2(chord[1], chord[0]))
            if self._heading0 is not None:
                psi0 += 2 * np.pi * np.round((self._heading0 - psi0) / (2 * np.pi))
        else:  # eq. 7.5: lambda T_0,i, the previous segment's end slope
            prev = self._segments[-1]
            prev_chord = prev.qt - prev.q0
            slope0 = prev.lam * prev_chord / np.linalg.norm(prev_chord)
            psi0 = float(_call("path_heading", self.backend, prev.c, 1.0)[0][0])
        (c,) = _call("path_segment", self.backend, q0, qt, slope0, lam, psi0)
        _check_segment(c, k, chord, lam)
        slack, replanned = 0.0, None
        if self.limits is not None:
            plan, replanned = self._plan_speed(c, replan_from)
            c = c.copy()
            c[sym_pathgen.FLOWN] = c[sym_pathgen.AHEAD] = plan.g
            slack = max(plan.slack, replanned.slack if replanned is not None else 0.0)
        segment = _frozen(PathSegment(len(self._segments) + 1, q0.copy(), qt, c, lam, slack))
        return segment, replanned

    def _plan_speed(self, c: FloatArray, replan_from: float | None
                    ) -> tuple[ProfilePlan, PathSegment | None]:  # fmt: skip
        """The new segment's profile, and the last segment replanned with it (or None)."""
        assert self.limits is not None
        if not self._segments:  # the first segment starts at u_d (the thesis)
            return plan_profile(c, self.limits), None
        last = self._segments[-1]
        # A segment is replanned at most once (theta_s > 0 after): keep that plan then.
        if replan_from is not None and last.c[sym_pathgen.THETA_S] == 0:
            # replan from where the path point is (at most 0.95: the profile needs room)
            theta0 = min(max(float(replan_from), 0.0), 0.95)
            g0, g0_t = (float(v[0])
                        for v in _call("path_speed_ratio", self.backend, last.c, theta0))
            try:
                now, new = plan_profiles([(last.c, theta0), (c, 0.0)], self.limits,
                                         start=(g0, g0_t))  # fmt: skip
            except RuntimeError:  # infeasible from this start: keep the last profile
                pass
            else:
                c_last = last.c.copy()
                c_last[sym_pathgen.THETA_S] = theta0
                c_last[sym_pathgen.AHEAD] = now.g  # g (what was flown) stays
                return new, _frozen(replace(last, c=c_last, slack=now.slack))
        end = tuple(float(v[0]) for v in _call("path_speed_ratio", self.backend, last.c, 1.0))
        return plan_profile(c, self.limits, start=end), None  # from the last segment's end

    def locate(self, s: float) -> tuple[int, float]:
        """Return segment and theta of ``s`` (hybrid parametrisation, eq. 8.41).

        Parameters
        ----------
        s : float
            Path parameter, clamped to [0, s_max].

        Returns
        -------
        i : int
            1-based segment index.
        theta : float
            Position in that segment, in [0, 1].

        Raises
        ------
        InputError
            The path has no segment, or ``s`` is not finite.
        """
        if not self._segments:
            raise InputError("the path has no segment yet; call `extend` first")
        try:
            s = real(s, "s")
        except InputError:
            raise InputError(f"`s` must be finite, got {show(s)}") from None
        s = min(max(s, 0.0), self.s_max)
        i = min(int(np.floor(s)) + 1, len(self._segments))
        return i, s - (i - 1)

    def reference(self, s: float, u_d: float = 0.1, u_d_dot: float = 0.0) -> PathReference:
        """Return eta_d, its s-derivatives and the speed assignment at ``s``.

        Parameters
        ----------
        s : float
            Path parameter.
        u_d : float
            Desired speed along the path [m/s] (eq. 7.13).
        u_d_dot : float
            Its time derivative [m/s^2].

        Returns
        -------
        PathReference
        """
        i, theta = self.locate(s)
        u_d, u_d_dot = real(u_d, "u_d"), real(u_d_dot, "u_d_dot")
        c = self._segments[i - 1].c
        eta_d, eta_s, eta_ss, v_s, v_t, v_ss = _call(
            "path_reference", self.backend, c, theta, u_d, u_d_dot
        )
        return PathReference(float(s), eta_d, eta_s, eta_ss, float(v_s[0]), float(v_t[0]),
                             float(v_ss[0]))  # fmt: skip

    def sample(self, per_segment: int = 50) -> dict[str, FloatArray]:
        """Path, heading and curvature at ``per_segment`` points of every segment (plots).

        Parameters
        ----------
        per_segment : int
            Points per segment, at least 1 (the last segment also gets its end point).

        Returns
        -------
        dict
            ``s`` (N,), ``p`` (2, N) m, ``psi`` (N,) rad, ``curvature`` (N,) 1/m.

        Raises
        ------
        InputError
            ``per_segment`` is not an integer from 1 to 100,000.
        """
        from autovoyage.codegen.load import call_many  # late, as _call

        per_segment = integer(per_segment, "per_segment", lo=1, hi=100_000)

        if not self._segments:
            return {"s": np.zeros(0), "p": np.zeros((2, 0)), "psi": np.zeros(0),
                    "curvature": np.zeros(0)}  # fmt: skip
        last = self._segments[-1]
        thetas = [np.linspace(0.0, 1.0, per_segment, endpoint=seg is last)
                  for seg in self._segments]  # fmt: skip
        p, p1, psi, psi_t = [], [], [], []
        for seg, theta in zip(self._segments, thetas, strict=True):  # a call per segment
            point = call_many("path_point", self.backend, seg.c, theta[None, :])
            heading = call_many("path_heading", self.backend, seg.c, theta[None, :])
            p.append(point[0])
            p1.append(point[1])
            psi.append(heading[0][0])
            psi_t.append(heading[1][0])
        p, p1, psi, psi_t = (np.concatenate(v, axis=-1) for v in (p, p1, psi, psi_t))
        s = np.concatenate([seg.index - 1 + t for seg, t in zip(self._segments, thetas,
                                                                strict=True)])  # fmt: skip
        return {"s": s, "p": p, "psi": psi, "curvature": psi_t / np.linalg.norm(p1, axis=0)}

    def joint_jumps(self) -> FloatArray:
        """Return the largest jump of p, p', p'', p''' and psi_d over all joints.

        Returns
        -------
        numpy.ndarray (5,)
            Jumps of p... p''' relative to the waypoint spread (max |waypoint|, at least 1 m),
            and of psi_d [rad].
        """
        jumps = np.zeros(5)
        spread = max(float(np.max(np.abs(self.waypoints))), 1.0)
        for prev, nxt in zip(self._segments, self._segments[1:], strict=False):
            end = _call("path_point", self.backend, prev.c, 1.0)
            start = _call("path_point", self.backend, nxt.c, 0.0)
            for j in range(4):
                jumps[j] = max(jumps[j], float(np.max(np.abs(end[j] - start[j]))) / spread)
            psi_end = _call("path_heading", self.backend, prev.c, 1.0)[0][0]
            psi_start = _call("path_heading", self.backend, nxt.c, 0.0)[0][0]
            jumps[4] = max(jumps[4], abs(psi_end - psi_start))
        return jumps


def _check_segment(c: FloatArray, k: int, chord: FloatArray, lam: float) -> None:
    """Reject a segment whose tangent vanishes (a cusp) or turns through more than pi."""
    a, b = c[: _ORDER + 1], c[_ORDER + 1 : 2 * _ORDER + 2]
    da = np.polynomial.polynomial.polyder(a)
    db = np.polynomial.polynomial.polyder(b)
    speed2 = np.polynomial.polynomial.polyadd(
        np.polynomial.polynomial.polymul(da, da), np.polynomial.polynomial.polymul(db, db)
    )
    crit = np.polynomial.polynomial.polyroots(np.polynomial.polynomial.polyder(speed2))
    real = crit[(np.abs(crit.imag) < 1e-9) & (crit.real > 0) & (crit.real < 1)].real
    thetas = np.concatenate([[0.0, 1.0], real])
    min_speed = float(np.sqrt(max(np.min(np.polynomial.polynomial.polyval(thetas, speed2)), 0.0)))
    length = float(np.linalg.norm(chord))
    where = f"the segment to waypoint {k} (chord {length:.3g} m, lam {lam:g})"
    if min_speed <= 1e-6 * max(length, float(np.hypot(a[1], b[1]))):
        raise InputError(
            f"{where} reverses direction: |p_d^theta| falls to {min_speed:.2e}, so the path "
            "stops and psi_d is undefined (a 180-degree turn, or a chord much shorter than "
            "lam); add a waypoint beside the turn, drop the waypoint or reduce `lam`"
        )
    grid = np.linspace(0.0, 1.0, 257)
    tx = np.polynomial.polynomial.polyval(grid, da)
    ty = np.polynomial.polynomial.polyval(grid, db)
    turn = np.arctan2(a[1] * ty - b[1] * tx, a[1] * tx + b[1] * ty)
    if np.max(np.abs(np.diff(turn))) > np.pi:
        raise InputError(
            f"{where} turns through more than 180 degrees; add a waypoint or reduce `lam`"
        )


def generate_path(
    waypoints: FloatArray, *, lam: float = 1.0, lam_rule: str = "chord",
    lam_cap: float | None = None, limits: SpeedLimits | None = None,
    heading: float | None = None, backend: str = "c",
) -> StepwisePath:  # fmt: skip
    """Return a :class:`StepwisePath` extended through all ``waypoints`` (batch generation).

    Parameters
    ----------
    waypoints : (n, 2)
        p0 and the waypoints after it [m], n >= 2.
    lam : float
        Factor of the lambda rule, or lambda [m] with ``lam_rule="fixed"`` (see
        :class:`StepwisePath`).
    lam_rule : {"chord", "fixed"}
        How lambda of eq. 7.5 is chosen per segment.
    lam_cap : float, optional
        Cap of the chord rule [m] (see :class:`StepwisePath`).
    limits : SpeedLimits, optional
        Speed limits of the curvature-aware speed profile; default the constant u_d.
    heading : float, optional
        Initial heading [rad]; unwraps the first segment's psi_d near it.
    backend : {"c", "casadi"}
        Generated C or CasADi for the segment conditions.

    Returns
    -------
    StepwisePath

    Raises
    ------
    InputError
        Bad waypoints (shape, repeated, a reversal; see :meth:`StepwisePath.extend`).
    """
    wp = np.asarray(waypoints, dtype=float)
    if wp.ndim != 2 or wp.shape[1] != 2 or len(wp) < 2:
        raise InputError(f"`waypoints` must have shape (n >= 2, 2), got {wp.shape}")
    path = StepwisePath(wp[0], lam=lam, lam_rule=lam_rule, lam_cap=lam_cap, limits=limits,
                        heading=heading, backend=backend)  # fmt: skip
    for q in wp[1:]:
        path.extend(q)
    return path
