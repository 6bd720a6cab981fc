"""A C loop around a generated closed-loop step: it runs until the step's event or n steps.

The closed-loop step (:func:`autovoyage.symbolic.closed_loop.step`) is generated as one C
function per step; :func:`driver_source` writes ``<name>_run`` next to it, in the same file, so
one library holds both and the library's hash covers both. One call of ``<name>_run`` replaces
a whole stretch of Python-driven calls:

* it steps from ``X0`` until the log's ``event`` is set (that step is the last one done) or
  ``n`` steps are done, and returns how many it did (the planner takes over there);
* the per-step inputs (noise, valid, in_service) are read, and the states and logs written, in
  place through row and column strides, so any numpy array or view serves without a copy;
* the remaining inputs are held for the whole run (the per-stretch constants).

C signature::

    casadi_int <name>_run(casadi_int n, const casadi_real* X0, const casadi_real** inputs,
                          const casadi_int* strides, casadi_real* X, casadi_real* log,
                          casadi_int* iw, casadi_real* w);

``inputs[i]`` is the step's input i (``inputs[0]`` is unused: the state is ``X0``, then each
step's result); for the per-step inputs 1..3 it points at their column 0. ``strides`` holds
(row, column) strides in elements of noise, valid, in_service, X and log, in that order.
``iw`` and ``w`` are work arrays of ``<name>_work``'s sizes. It returns the number of steps
done, or -1 - k where the generated step k returned an error.
"""

from __future__ import annotations

import casadi as ca

from autovoyage.symbolic.closed_loop import INPUT_NAMES, PER_STEP_INPUTS
from autovoyage.symbolic.layout import LOG, STATE

__all__ = ["RUN_SUFFIX", "driver_prototype", "driver_source", "is_loop_step"]

RUN_SUFFIX = "_run"  # the driver's C symbol is the step's name and this


def is_loop_step(f: ca.Function) -> bool:
    """True for a closed-loop step Function (its inputs are the step's :data:`INPUT_NAMES`).

    Parameters
    ----------
    f : casadi.Function

    Returns
    -------
    bool
    """
    names = tuple(f.name_in(i) for i in range(f.n_in()))
    outs = tuple(f.name_out(i) for i in range(f.n_out()))
    return names == INPUT_NAMES and outs == ("X_next", "log")


def driver_prototype(f: ca.Function) -> str:
    """Return the C declaration of ``<name>_run`` (for the generated header).

    Parameters
    ----------
    f : casadi.Function
        A closed-loop step (:func:`is_loop_step`).

    Returns
    -------
    str
    """
    return (
        f"casadi_int {f.name()}{RUN_SUFFIX}(casadi_int n, "
        "const casadi_real* X0, const casadi_real** inputs, const casadi_int* strides, "
        "casadi_real* X, casadi_real* log, casadi_int* iw, casadi_real* w);\n"
    )


def driver_source(f: ca.Function) -> str:
    """Return the C of ``<name>_run`` for the closed-loop step ``f`` (see the module docstring).

    Parameters
    ----------
    f : casadi.Function
        A closed-loop step (:func:`is_loop_step`); its generated C precedes this text in the
        same file.

    Returns
    -------
    str
        C99 that compiles under the strict flags of :mod:`autovoyage.codegen.build`.
    """
    name = f.name()
    sizes = [f.numel_in(i) for i in range(1, PER_STEP_INPUTS)]
    nx, nlog = STATE.size, LOG.size
    event = LOG.index("event")
    per_step = max(sizes)
    gather = "\n".join(
        f"    for (i = 0; i < {sz}; ++i) ps[{j}][i] = inputs[{j + 1}][i * strides[{2 * j}] + k * "
        f"strides[{2 * j + 1}]];"
        for j, sz in enumerate(sizes)
    )  # fmt: skip
    return f"""
/* autovoyage.codegen.driver: the closed loop run until its event, in C. */
CASADI_SYMBOL_EXPORT casadi_int {name}{RUN_SUFFIX}(casadi_int n, const casadi_real* X0,
    const casadi_real** inputs, const casadi_int* strides, casadi_real* X, casadi_real* log,
    casadi_int* iw, casadi_real* w) {{
  const casadi_real* arg[{max(f.sz_arg(), f.n_in())}];
  casadi_real* res[{max(f.sz_res(), f.n_out())}];
  casadi_real x[2][{nx}], lg[{nlog}], ps[{PER_STEP_INPUTS - 1}][{per_step}];
  const casadi_real* state = X0;
  casadi_int i, k, done = n;
  const casadi_int x_r = strides[{2 * (PER_STEP_INPUTS - 1)}];
  const casadi_int x_c = strides[{2 * (PER_STEP_INPUTS - 1) + 1}];
  const casadi_int l_r = strides[{2 * PER_STEP_INPUTS}], l_c = strides[{2 * PER_STEP_INPUTS + 1}];
  for (i = {PER_STEP_INPUTS}; i < {f.n_in()}; ++i) arg[i] = inputs[i];
  for (i = 1; i < {PER_STEP_INPUTS}; ++i) arg[i] = ps[i - 1];
  for (k = 0; k < n; ++k) {{
    casadi_real* next = x[k & 1];
{gather}
    arg[0] = state;
    res[0] = next;
    res[1] = lg;
    if ({name}(arg, res, iw, w, 0)) {{
      done = -1 - k;
      break;
    }}
    for (i = 0; i < {nx}; ++i) X[i * x_r + k * x_c] = next[i];
    for (i = 0; i < {nlog}; ++i) log[i * l_r + k * l_c] = lg[i];
    state = next;
    if (lg[{event}] > 0.5) {{  /* the event: the planner takes over after this step */
      done = k + 1;
      break;
    }}
  }}
  return done;
}}
"""
