"""Animation of a voyage: hulls, the path, the other vessels and the BINN landscape.

:func:`write_animation` draws the map of :mod:`autovoyage.sim.report` (east ``y`` on the
horizontal axis, north ``x`` on the vertical) once per frame: the global route and the local
waypoints, the path p_d(s), the track sailed so far, the own hull outline, each other
vessel's L x B rectangle with its track so far, and, where the voyage recorded it, the BINN
landscape of the latest decision (log activity of every cell, obstacle neurons grey).

Frames are decimated: at most ``max_frames`` evenly spaced states (the first and the last
included), so an 800 s voyage of 40,000 steps renders as fast as a short one. A path ending
in ``.gif`` is written by matplotlib's PillowWriter (pillow comes with matplotlib); ``.mp4``
by FFMpegWriter where ffmpeg is installed.

The landscape is read from ``result.landscapes`` when the result carries it: a list of
:func:`landscape_record` tuples, one per decision, in time order.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from autovoyage.colregs.cpa import rectangle_outline
from autovoyage.errors import InputError
from autovoyage.types import FloatArray
from autovoyage.vessel.outline import hull_outline

__all__ = ["ANIMATION_SUFFIXES", "check_format", "landscape_record", "write_animation"]

ANIMATION_SUFFIXES = (".gif", ".mp4")
"""File types :func:`write_animation` writes."""


def landscape_record(local: object, t: float) -> tuple[float, FloatArray, FloatArray]:
    """Return the BINN landscape of a local planner now, as the animation draws it.

    Parameters
    ----------
    local : LocalPlanner
        The planner (:class:`~autovoyage.planning.binn.LocalPlanner`) after a decision.
    t : float
        The decision's time [s].

    Returns
    -------
    t : float
        The same time [s].
    corners : ndarray, shape (n_across + 1, n_along + 1, 2)
        The cells' corners (north, east) [m], NED.
    log_activity : ndarray, shape (n_across, n_along)
        log x of each cell (float32), -inf at obstacle neurons (static and moving).
    """
    grid = local.grid  # type: ignore[attr-defined]
    n_across, n_along = grid.shape
    along, across = grid.cell
    c0 = grid.centres()[0, 0] - 0.5 * across * grid.e_x - 0.5 * along * grid.e_y
    i = np.arange(n_across + 1)[:, None, None]
    j = np.arange(n_along + 1)[None, :, None]
    corners = c0 + i * across * grid.e_x + j * along * grid.e_y
    z = np.asarray(local.net.z, dtype=np.float32).copy()  # type: ignore[attr-defined]
    z[np.asarray(local.obstacle, bool)] = -np.inf  # type: ignore[attr-defined]
    return float(t), corners, z


def _frames(n: int, max_frames: int) -> FloatArray:
    """Evenly spaced state indices, the first and the last included, at most ``max_frames``."""
    if n <= max_frames:
        return np.arange(n)
    return np.unique(np.round(np.linspace(0, n - 1, max_frames)).astype(int))


def check_format(kind: str) -> None:
    """Refuse an animation format this machine cannot write, before any work.

    Parameters
    ----------
    kind : {"gif", "mp4"}
        The format of ``autovoyage simulate --animate``.

    Raises
    ------
    InputError
        ``mp4`` without ffmpeg, or another format.
    """
    _writer(Path(f"animation.{kind}"), 10.0)


def _writer(path: Path, fps: float) -> object:
    from matplotlib import animation

    suffix = path.suffix.lower()
    if suffix == ".gif":
        return animation.PillowWriter(fps=fps)
    if suffix == ".mp4":
        if not animation.FFMpegWriter.isAvailable():
            raise InputError(f"cannot write {path}: ffmpeg is not installed; write a .gif "
                             "instead")  # fmt: skip
        return animation.FFMpegWriter(fps=fps)
    raise InputError(f"the animation must be a .gif or .mp4 file, got {str(path)!r}")


def write_animation(result: object, path: Path | str, *, fps: float = 10.0,
                    max_frames: int = 60, dpi: int = 80) -> int:  # fmt: skip
    """Write an animation of a voyage to a GIF (pillow) or MP4 (ffmpeg) file.

    Parameters
    ----------
    result : VoyageResult
        The voyage (:func:`~autovoyage.sim.voyage.simulate_voyage`). Used: ``t``, ``eta``,
        ``moving``, ``scenario.moving_obstacles`` (sizes and headings), and where present
        ``route``, ``waypoints``, ``eta_d``, ``world``, ``local_obstacles`` and
        ``landscapes`` (:func:`landscape_record` per decision).
    path : path-like
        Output file, ``.gif`` or ``.mp4``; its folder must exist.
    fps : float, optional
        Frames per second of the animation.
    max_frames : int, optional
        Most frames: the states drawn are evenly spaced over the voyage.
    dpi : int, optional
        Resolution of the frames.

    Returns
    -------
    int
        Frames written.

    Raises
    ------
    InputError
        A suffix other than ``.gif`` or ``.mp4``, ``.mp4`` without ffmpeg, a folder that does
        not exist, ``fps`` not positive, ``max_frames`` < 1, or a result without states.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> t = np.arange(0.0, 11.0)
    >>> r = SimpleNamespace(t=t, eta=np.stack([0.1 * t, 0 * t, 0 * t]),
    ...                     moving=np.zeros((0, 11, 2)),
    ...                     scenario=SimpleNamespace(moving_obstacles=()))
    >>> write_animation(r, "voyage.txt")
    Traceback (most recent call last):
    ...
    autovoyage.errors.InputError: the animation must be a .gif or .mp4 file, got 'voyage.txt'
    """
    path = Path(path)
    if not (np.isfinite(fps) and fps > 0):
        raise InputError(f"`fps` must be positive, got {fps!r}")
    if int(max_frames) != max_frames or max_frames < 1:
        raise InputError(f"`max_frames` must be a whole number >= 1, got {max_frames!r}")
    writer = _writer(path, fps)
    if not path.parent.is_dir():
        raise InputError(f"cannot write {path}: the folder {path.parent} does not exist")
    r = result
    eta = np.asarray(r.eta, float)  # type: ignore[attr-defined]
    if eta.ndim != 2 or eta.shape[1] == 0:
        raise InputError("the voyage has no states to animate")
    t = np.asarray(r.t, float)  # type: ignore[attr-defined]
    moving = np.asarray(r.moving, float)  # type: ignore[attr-defined]
    specs = list(r.scenario.moving_obstacles)  # type: ignore[attr-defined]
    landscapes = list(getattr(r, "landscapes", None) or [])
    frames = _frames(eta.shape[1], int(max_frames))

    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 7))
    # the extent of everything that moves, so that the axes stay put
    pts = [eta[:2].T, *(moving[j] for j in range(moving.shape[0]))]
    route = getattr(r, "route", None)
    if route is not None and np.size(route):
        pts.append(np.asarray(route, float).reshape(-1, 2))
    allp = np.concatenate(pts)
    lo, hi = allp.min(axis=0) - 3.0, allp.max(axis=0) + 3.0
    ax.set_xlim(lo[1], hi[1])
    ax.set_ylim(lo[0], hi[0])
    ax.set_aspect("equal")
    ax.set(xlabel="East y (m)", ylabel="North x (m)")
    world = getattr(r, "world", None)
    if world is not None:
        bx, by = world.boundary.exterior.xy
        ax.plot(by, bx, "k-", lw=1)
        for o in world.obstacles:
            ox, oy = o.exterior.xy
            ax.fill(oy, ox, fc="0.6", ec="0.3")
    for o in getattr(r, "local_obstacles", None) or []:
        ox, oy = o.exterior.xy
        ax.fill(oy, ox, fc="tab:orange", ec="k", alpha=0.6)
    if route is not None and np.size(route):
        ax.plot(route[:, 1], route[:, 0], "k--o", lw=0.8, ms=4, label="global route")
    waypoints = getattr(r, "waypoints", None)
    if waypoints is not None and np.size(waypoints):
        ax.plot(waypoints[:, 1], waypoints[:, 0], "g.", ms=5, label="local waypoints")
    eta_d = getattr(r, "eta_d", None)
    if eta_d is not None and np.size(eta_d):
        every = max(1, eta_d.shape[1] // 2000)
        ax.plot(eta_d[1, ::every], eta_d[0, ::every], "c-", lw=0.8, label="path p_d(s)")
    (track,) = ax.plot([], [], "b-", lw=1.2, label="CSAD")
    (hull,) = ax.fill([], [], fc="tab:blue", ec="k", lw=0.8, alpha=0.6)
    rings = [rectangle_outline((0.0, 0.0), s.heading, s.size) for s in specs]
    others = [ax.fill([], [], fc="tab:red", ec="k", lw=0.8, alpha=0.6,
                      label="other vessels" if j == 0 else None)[0]
              for j in range(len(specs))]  # fmt: skip
    trails = [ax.plot([], [], "r:", lw=1)[0] for _ in specs]
    title = ax.set_title("")
    ax.legend(fontsize=7, loc="upper right")
    times = np.array([rec[0] for rec in landscapes])
    mesh: list = [None, -1]  # the drawn QuadMesh and the record it shows
    cmap = plt.get_cmap("viridis").with_extremes(bad="0.55")

    thin = max(1, eta.shape[1] // 2000)  # the tracks drawn: at most about 2000 points

    def draw(k: int) -> None:
        track.set_data(np.r_[eta[1, :k:thin], eta[1, k]], np.r_[eta[0, :k:thin], eta[0, k]])
        h = hull_outline(eta[:, k])
        hull.set_xy(np.column_stack([h[1], h[0]]))
        for j, ring in enumerate(rings):
            c = ring + moving[j, k]
            others[j].set_xy(np.column_stack([c[:, 1], c[:, 0]]))
            trails[j].set_data(np.r_[moving[j, :k:thin, 1], moving[j, k, 1]],
                               np.r_[moving[j, :k:thin, 0], moving[j, k, 0]])  # fmt: skip
        text = f"t = {t[k]:.0f} s"
        if landscapes:
            q = int(np.searchsorted(times, t[k], side="right")) - 1
            if q >= 0 and q != mesh[1]:
                if mesh[0] is not None:
                    mesh[0].remove()
                _, corners, z = landscapes[q]
                zz = np.ma.masked_invalid(np.where(np.isfinite(z), z, np.nan))
                mesh[0] = ax.pcolormesh(corners[..., 1], corners[..., 0], zz, cmap=cmap,
                                        alpha=0.45, shading="flat", zorder=0)  # fmt: skip
                mesh[1] = q
            if q >= 0:
                text += f"; BINN landscape of the decision at {times[q]:.0f} s"
        title.set_text(text)

    writer.setup(fig, str(path), dpi=dpi)  # type: ignore[attr-defined]
    try:
        for k in frames:
            draw(int(k))
            writer.grab_frame()  # type: ignore[attr-defined]
    finally:
        writer.finish()  # type: ignore[attr-defined]
        plt.close(fig)
    return int(len(frames))
