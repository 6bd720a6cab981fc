"""Runs the closed-loop step (:mod:`autovoyage.symbolic.closed_loop`) from Python.

The one driver of the step for the voyage and the path-following reference: stretches of up
to ``steps`` steps in one call of the generated C (``backend="c"``), or step by step through
the CasADi Function (``backend="casadi"``, the reference the C is checked against). The step
itself, its integrators and its laws are never re-implemented here.
"""

from __future__ import annotations

from functools import cache

import casadi as ca
import numpy as np

from autovoyage.codegen.load import GeneratedFunction, load_generated, runtime_generated
from autovoyage.codegen.targets import STRETCH_STEPS
from autovoyage.errors import InputError
from autovoyage.symbolic import closed_loop
from autovoyage.symbolic.closed_loop import LoopOptions
from autovoyage.symbolic.layout import LOG, STATE
from autovoyage.types import FloatArray

__all__ = ["LoopRunner", "measurement_valid"]


@cache
def _step(options: LoopOptions) -> ca.Function:
    return closed_loop.step(options)


@cache
def _stretch(options: LoopOptions) -> GeneratedFunction:
    if options.is_voyage:  # committed in generated/
        return load_generated(f"voyage_stretch_{options.law}")
    return runtime_generated(closed_loop.stretch(options, STRETCH_STEPS))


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
        Generated C, ``STRETCH_STEPS`` steps per call; or the CasADi Function step by step.

    Raises
    ------
    InputError
        An unknown backend.
    """

    steps = STRETCH_STEPS

    def __init__(self, options: LoopOptions, backend: str = "c") -> None:
        if backend not in ("c", "casadi"):
            raise InputError(f"`backend` must be 'c' or 'casadi', got {backend!r}")
        self.options, self.backend = options, backend
        self._f = _stretch(options) if backend == "c" else _step(options)

    def run(self, X0: FloatArray, noise: FloatArray, valid: FloatArray, in_service: FloatArray,
            consts: list) -> tuple[FloatArray, FloatArray]:  # fmt: skip
        """Run ``n = noise.shape[1]`` steps (at most :attr:`steps`) from ``X0``.

        Parameters
        ----------
        X0 : (39,)
            Closed-loop state (layout ``STATE``).
        noise : (3, n)
            Measurement noise per step [m, m, rad].
        valid : (1, n)
            1 where a pose measurement arrives, 0 in a dropout.
        in_service : (6, n)
            1 for a thruster in service, 0 for a failed one.
        consts : list
            The step's remaining inputs, in order (``C`` ... ``gains``).

        Returns
        -------
        X : (39, n)
            The state after each step.
        log : (33, n)
            The per-step outputs (layout ``LOG``).
        """
        n = noise.shape[1]
        if n > self.steps:
            raise ValueError(f"a stretch has at most {self.steps} steps, got {n}")
        if self.backend == "c":
            f = self._f
            pad = self.steps - n
            args = [X0, np.pad(noise, ((0, 0), (0, pad))), np.pad(valid, ((0, 0), (0, pad))),
                    np.pad(in_service, ((0, 0), (0, pad)), constant_values=1.0),
                    *consts]  # fmt: skip
            for dst, src in zip(f.inputs, args, strict=True):
                dst[...] = np.asarray(src, dtype=float).reshape(dst.shape, order="F")
            f.trigger()
            return f.outputs[0][:, :n].copy(), f.outputs[1][:, :n].copy()
        X = np.empty((STATE.size, n))
        log = np.empty((LOG.size, n))
        x = ca.DM(X0)
        dms = [ca.DM(np.asarray(c, dtype=float)) for c in consts]
        for k in range(n):
            x, lg = self._f(x, noise[:, k], valid[0, k], in_service[:, k], *dms)
            X[:, k], log[:, k] = x.full().ravel(), lg.full().ravel()
        return X, log
