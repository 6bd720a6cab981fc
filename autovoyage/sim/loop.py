"""Runs the closed-loop step (:mod:`autovoyage.symbolic.closed_loop`) from Python.

The one driver of the step for the voyage and the path-following reference: a stretch runs
until the step's event (the last step returned) or its n steps, in one call of the generated
C loop (``backend="c"``, :mod:`autovoyage.codegen.driver`, which reads the per-step inputs and
writes the results in place through strides), or step by step through the CasADi Function
(``backend="casadi"``, the reference the C is checked against). The step itself, its
integrators and its laws are never re-implemented here.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

import casadi as ca
import numpy as np

from autovoyage.codegen.generate import default_generated_dir
from autovoyage.codegen.load import GeneratedLoop, load_loop
from autovoyage.codegen.targets import STRETCH_STEPS
from autovoyage.errors import CodegenError, InputError
from autovoyage.symbolic import closed_loop
from autovoyage.symbolic.closed_loop import LoopOptions
from autovoyage.symbolic.layout import LOG, STATE
from autovoyage.types import FloatArray

__all__ = ["LoopRunner", "measurement_valid"]


@cache
def _step(options: LoopOptions) -> ca.Function:
    return closed_loop.step(options)


@cache
def _loop(options: LoopOptions) -> tuple[str, Path]:
    """The C loop's library, built and loaded once per process: its name and folder.

    The voyage's steps are committed in generated/; other variants are generated at run time.
    Each runner then opens its own :class:`GeneratedLoop` on it, whose buffers (the stretch's
    constants, work arrays) are the runner's own, so runners in other threads share none.
    """
    committed = default_generated_dir()
    if (committed / f"{options.name}.c").is_file():  # its C is committed: no need to build
        return options.name, committed  # the step (0.1 s) just for its name
    loop = load_loop(_step(options))
    return loop.name, loop.library_dir


_MAX_STEPS = 2**62  # a stretch's length has no limit of its own
_NX, _NLOG = STATE.size, LOG.size


def measurement_valid(t: FloatArray, dropouts: object) -> FloatArray:
    """Return the per-step ``valid`` input: 0 inside a dropout window, 1 elsewhere.

    Parameters
    ----------
    t : (n,)
        Times of the steps [s].
    dropouts : sequence of (t_start, t_end)
        Windows without pose measurements [s], each [t_start, t_end).

    Returns
    -------
    numpy.ndarray (1, n)
    """
    valid = np.ones((1, np.size(t)))
    for a, b in dropouts:
        valid[0, (t >= a) & (t < b)] = 0.0
    return valid


class LoopRunner:
    """Runs stretches of one variant of the closed-loop step with one backend.

    Parameters
    ----------
    options : LoopOptions
        The variant of the step.
    backend : {"c", "casadi"}
        The generated C loop (:mod:`autovoyage.codegen.driver`), one call per stretch; or the
        CasADi Function step by step.

    Raises
    ------
    InputError
        An unknown backend.

    Attributes
    ----------
    steps : int
        The length of a stretch that looks again without an event (a vessel holding): 250.
    max_steps : int
        The most steps one :meth:`run` takes (no limit: a stretch runs to its event).
    """

    steps = STRETCH_STEPS
    max_steps = _MAX_STEPS

    def __init__(self, options: LoopOptions, backend: str = "c") -> None:
        if backend not in ("c", "casadi"):
            raise InputError(f"`backend` must be 'c' or 'casadi', got {backend!r}")
        self.options, self.backend = options, backend
        # the generated loop (its .name is the step's C symbol) or the CasADi step
        self._f: GeneratedLoop | ca.Function = (GeneratedLoop(*_loop(options)) if backend == "c"
                                                else _step(options))  # fmt: skip

    def run(self, X0: FloatArray, noise: FloatArray, valid: FloatArray, in_service: FloatArray,
            consts: list, *, out: tuple[FloatArray, FloatArray] | None = None
            ) -> tuple[FloatArray, FloatArray]:  # fmt: skip
        """Run from ``X0`` until the event or ``n = noise.shape[1]`` steps.

        Parameters
        ----------
        X0 : (51,)
            Closed-loop state (layout ``STATE``).
        noise : (3, n)
            Measurement noise per step [m, m, rad].
        valid : (1, n)
            1 where a pose measurement arrives, 0 in a dropout.
        in_service : (6, n)
            1 for a thruster in service, 0 for a failed one.
        consts : list
            The step's remaining inputs, in order (``C`` ... ``coverage``).
        out : (X, log), optional
            float64 arrays (or views) of shapes (51, >= n) and (33, >= n) that receive the
            results in place (the C backend writes them directly; no copy is made).

        Returns
        -------
        X : (51, m)
            The state after each step; m <= n, and where m < n step m - 1 is the event's.
        log : (33, m)
            The per-step outputs (layout ``LOG``).

        Raises
        ------
        ValueError
            Inputs of the wrong shape.
        CodegenError
            The generated step returned an error.

        Notes
        -----
        Per-step inputs and ``out`` are read and written through their strides: views of
        arrays preallocated per voyage cost nothing per stretch.
        """
        n = noise.shape[1]
        if n > self.max_steps:
            raise ValueError(f"a stretch has at most {self.max_steps} steps, got {n}")
        per_step = (noise, valid, in_service)
        for arr, rows, label in zip(per_step, (3, 1, 6), ("noise", "valid", "in_service"),
                                    strict=True):  # fmt: skip
            if np.shape(arr) != (rows, n):
                raise ValueError(f"`{label}` must have shape ({rows}, {n}), got {np.shape(arr)}")
        if out is None:
            X = np.empty((_NX, n), order="F")
            log = np.empty((_NLOG, n), order="F")
        else:
            X, log = out
            if X.shape[0] != _NX or log.shape[0] != _NLOG or min(X.shape[1], log.shape[1]) < n:
                raise ValueError(f"`out` must hold ({_NX}, {n}) and ({_NLOG}, {n})")
        if self.backend == "c":
            m = self._run_c(n, X0, per_step, consts, X, log)
        else:
            m = self._run_casadi(n, X0, per_step, consts, X, log)
        return X[:, :m], log[:, :m]

    def _run_c(self, n: int, X0: FloatArray, per_step: tuple, consts: list, X: FloatArray,
               log: FloatArray) -> int:  # fmt: skip
        loop = self._f
        if len(consts) != len(loop.sizes_in) - 4:
            raise ValueError(f"`consts` must hold {len(loop.sizes_in) - 4} inputs, "
                             f"got {len(consts)}")  # fmt: skip
        if np.size(X0) != loop.sizes_in[0]:
            raise ValueError(f"`X0` needs {loop.sizes_in[0]} elements, got {np.size(X0)}")
        if not (_strided_f64(X) and _strided_f64(log)):
            raise ValueError("`out` arrays must be float64 with element strides")
        # per-step inputs as they are where possible (strides, no copy)
        steps = tuple(a if _strided_f64(a) else np.array(a, dtype=float) for a in per_step)
        k = loop.run(n, X0, steps, consts, X, log)
        if k < 0:
            raise CodegenError(f"generated `{loop.name}` failed at step {-1 - k}")
        return k

    def _run_casadi(self, n: int, X0: FloatArray, per_step: tuple, consts: list, X: FloatArray,
                    log: FloatArray) -> int:  # fmt: skip
        noise, valid, in_service = per_step
        x = ca.DM(np.asarray(X0, dtype=float))
        dms = [ca.DM(np.asarray(c, dtype=float)) for c in consts]
        event = LOG.index("event")
        for k in range(n):
            out = self._f(x, noise[:, k], valid[0, k], in_service[:, k], *dms)
            if out is None:  # CasADi caught a SIGINT during the call and returned nothing
                raise KeyboardInterrupt
            x, lg = out
            X[:, k], log[:, k] = x.full().ravel(), lg.full().ravel()
            if log[event, k] > 0.5:  # the planner takes over after the event's step
                return k + 1
        return n


def _strided_f64(a: object) -> bool:
    """True for a 2-D float64 ndarray whose strides are whole elements (any order, views)."""
    return (isinstance(a, np.ndarray) and a.dtype == np.float64 and a.ndim == 2
            and a.strides[0] % 8 == 0 and a.strides[1] % 8 == 0)  # fmt: skip
