"""Load a generated function and call it through ``Function.buffer()`` (no per-call copies).

A plain ``f(numpy, ...)`` call on a ``casadi.external`` costs about 25 us of Python overhead;
the buffer's trigger costs about 0.1 us, so simulations can afford it once per stretch.
"""

from __future__ import annotations

import ctypes
from functools import cache, lru_cache
from pathlib import Path

import casadi as ca
import numpy as np

from autovoyage.codegen.build import build_library, cache_dir
from autovoyage.codegen.generate import default_generated_dir, generate_function
from autovoyage.errors import CodegenError
from autovoyage.types import FloatArray

__all__ = ["GeneratedFunction", "GeneratedLoop", "call", "call_many", "load_generated",
           "load_loop", "runtime_generated", "target_function"]


class GeneratedFunction:
    """A generated C function with preallocated, bound input and output arrays.

    ``inputs[i]`` and ``outputs[i]`` are numpy views in CasADi's column-major layout with the
    shapes of the Function's I/O; write into ``inputs``, call :meth:`trigger`, read ``outputs``.
    :meth:`__call__` does the same with copies, for convenience.

    Parameters
    ----------
    name : str
        Target name, e.g. ``"csad_rollout"``.
    generated_dir : path, optional
        Folder of the generated C; default :func:`default_generated_dir`.

    Examples
    --------
    >>> f = GeneratedFunction("csad_thrust_force")
    >>> f(np.ones(6), np.zeros(6))[0].ravel().round(4).tolist()
    [6.0, 0.0, 0.0]
    """

    def __init__(self, name: str, generated_dir: Path | str | None = None) -> None:
        self.name = name
        self.library = build_library(name, generated_dir)
        self.function = ca.external(name, str(self.library))
        f = self.function
        self.name_in = [f.name_in(i) for i in range(f.n_in())]
        self.name_out = [f.name_out(i) for i in range(f.n_out())]
        # The FunctionBuffer must outlive its trigger: dropping it segfaults the next call.
        self._buffer, self._trigger = f.buffer()
        self.inputs = [self._bind(f.sparsity_in(i), i, True) for i in range(f.n_in())]
        self.outputs = [self._bind(f.sparsity_out(i), i, False) for i in range(f.n_out())]

    def _bind(self, sp: ca.Sparsity, i: int, is_input: bool) -> FloatArray:
        if not sp.is_dense():
            raise CodegenError(f"`{self.name}` has a sparse {'input' if is_input else 'output'}")
        base = np.zeros((sp.size2(), sp.size1()))  # C order of the transpose = column-major
        (self._buffer.set_arg if is_input else self._buffer.set_res)(i, memoryview(base))
        return base.T

    def trigger(self) -> None:
        """Evaluate with the current contents of ``inputs``, writing ``outputs``."""
        self._trigger()
        if self._buffer.ret() != 0:
            raise CodegenError(f"generated `{self.name}` returned status {self._buffer.ret()}")

    def __call__(self, *args: object) -> tuple[FloatArray, ...]:
        """Copy ``args`` into the inputs, evaluate, and return copies of all outputs."""
        if len(args) != len(self.inputs):
            raise TypeError(f"`{self.name}` takes {len(self.inputs)} inputs {self.name_in}")
        for dst, name, value in zip(self.inputs, self.name_in, args, strict=True):
            src = np.asarray(value, dtype=float)
            if src.size != dst.size:
                raise ValueError(f"input `{name}` needs {dst.shape}, got {src.shape}")
            dst[...] = src.reshape(dst.shape, order="F")
        self.trigger()
        return tuple(out.copy() for out in self.outputs)


_LOADED: dict[tuple[str, str], GeneratedFunction] = {}


class GeneratedLoop:
    """The driver ``<name>_run`` of a generated closed-loop step (:mod:`~.driver`), via ctypes.

    Parameters
    ----------
    name : str
        The step's name, e.g. ``"voyage_step_backstepping"``.
    generated_dir : path, optional
        Folder of its C; default :func:`default_generated_dir`.

    Attributes
    ----------
    sizes_in : list of int
        Elements of each of the step's inputs.
    library_dir : Path or None
        The folder of its C (None: the default).

    Notes
    -----
    Each instance has its own buffers (constants, work arrays): one instance per thread.
    """

    def __init__(self, name: str, generated_dir: Path | str | None = None) -> None:
        from autovoyage.codegen.driver import RUN_SUFFIX

        self.name = name
        self.library_dir = Path(generated_dir) if generated_dir is not None else None
        self.library = build_library(name, generated_dir)
        self._lib = ctypes.CDLL(str(self.library))  # kept: the function pointers live in it
        try:
            run = getattr(self._lib, name + RUN_SUFFIX)
            work = getattr(self._lib, name + "_work")
            n_in = getattr(self._lib, name + "_n_in")
            sparsity_in = getattr(self._lib, name + "_sparsity_in")
            incref = getattr(self._lib, name + "_incref")
        except AttributeError as exc:
            raise CodegenError(f"`{name}` has no closed-loop driver; regenerate it") from exc
        c_int, c_ptr = ctypes.c_longlong, ctypes.c_void_p
        # One reference for the life of the process: CasADi frees the memory of solvers with
        # state (OSQP) when the count drops to 0 but keeps their ids for the next checkout,
        # so an incref/decref around each run handed the next runner freed memory (SIGSEGV).
        incref()
        run.restype = c_int
        run.argtypes = [c_int, c_ptr, c_ptr, c_ptr, c_ptr, c_ptr, c_ptr, c_ptr]
        self._run = run
        sizes = [c_int() for _ in range(4)]  # sz_arg, sz_res, sz_iw, sz_w
        work.argtypes = [ctypes.POINTER(c_int)] * 4
        work(*(ctypes.byref(v) for v in sizes))
        sizes = [v.value for v in sizes]
        # work arrays of one process' runs (a runner is used by one thread at a time)
        self._iw = np.zeros(max(int(sizes[2]), 1), dtype=np.int64)
        self._w = np.zeros(max(int(sizes[3]), 1))
        n_in.restype = c_int
        sparsity_in.restype = ctypes.POINTER(c_int)
        sparsity_in.argtypes = [c_int]
        self.sizes_in = []
        for i in range(int(n_in())):
            sp = sparsity_in(i)
            self.sizes_in.append(int(sp[0]) * int(sp[1]))
        # The stretch's constants (inputs 4 on) live in one buffer whose pointers are set once;
        # a run copies them in (small) and points at the per-step inputs where they lie.
        offsets = np.cumsum([0, *self.sizes_in[4:]])
        self._consts = np.zeros(max(int(offsets[-1]), 1))
        self._const_views = [self._consts[a:b] for a, b in zip(offsets[:-1], offsets[1:],
                                                               strict=True)]  # fmt: skip
        self._x0 = np.zeros(self.sizes_in[0])
        self._ptrs = (ctypes.c_void_p * len(self.sizes_in))()
        base = self._consts.ctypes.data
        for i, a in enumerate(offsets[:-1]):
            self._ptrs[4 + i] = base + 8 * int(a)
        self._strides = np.zeros(10, dtype=np.int64)
        self._fixed = (ctypes.addressof(self._ptrs), self._strides.ctypes.data,
                       self._iw.ctypes.data, self._w.ctypes.data, self._x0.ctypes.data)  # fmt: skip

    def run(self, n: int, X0: FloatArray, per_step: tuple, consts: list, X: FloatArray,
            log: FloatArray) -> int:  # fmt: skip
        """Call ``<name>_run`` (see :mod:`autovoyage.codegen.driver`); return its count.

        Parameters
        ----------
        n : int
            Steps at most.
        X0 : array_like
            The initial state (copied).
        per_step : (noise, valid, in_service)
            2-D float64 arrays, read in place through their strides (whole elements).
        consts : list
            The remaining inputs, copied (column-major) into the loop's own buffer.
        X, log : ndarray
            2-D float64 arrays with at least ``n`` columns, written in place.

        Returns
        -------
        int
            Steps done, or -1 - k where the generated step k returned an error.

        Raises
        ------
        ValueError
            An input with the wrong number of elements.
        """
        for i, (view, c) in enumerate(zip(self._const_views, consts, strict=True)):
            a = np.asarray(c, dtype=float)
            if a.size != view.size:
                raise ValueError(f"input `{i + 4}` of `{self.name}` needs {view.size} elements, "
                                 f"got {a.size}")  # fmt: skip
            view[...] = a.reshape(-1, order="F")
        self._x0[...] = np.asarray(X0, dtype=float).reshape(-1)
        strides = self._strides
        for j, arr in enumerate((*per_step, X, log)):
            strides[2 * j], strides[2 * j + 1] = arr.strides[0] // 8, arr.strides[1] // 8
            if j < 3:
                self._ptrs[1 + j] = arr.ctypes.data
        ptrs, strides_p, iw, w, x0 = self._fixed
        return int(self._run(n, x0, ptrs, strides_p, X.ctypes.data, log.ctypes.data, iw, w))


def load_loop(f: ca.Function, generated_dir: Path | str | None = None) -> GeneratedLoop:
    """Return a :class:`GeneratedLoop` for the closed-loop step ``f``.

    Parameters
    ----------
    f : casadi.Function
        The step; when ``generated_dir`` is None and ``f`` is not committed in ``generated/``
        (a variant of the step), its C is generated into the cache as by
        :func:`runtime_generated`.
    generated_dir : path-like, optional
        The folder that holds its C (default: ``generated/`` if the target is there).

    Returns
    -------
    GeneratedLoop
    """
    gen = Path(generated_dir) if generated_dir is not None else default_generated_dir()
    if generated_dir is None and not (gen / f"{f.name()}.c").is_file():
        gen = cache_dir() / "runtime" / f.name()
        generate_function(f, gen)
    return GeneratedLoop(f.name(), gen)


def load_generated(name: str, generated_dir: Path | str | None = None) -> GeneratedFunction:
    """Return the process-wide :class:`GeneratedFunction` for ``name`` (built and loaded once).

    Parameters
    ----------
    name : str
        A target of :data:`~autovoyage.codegen.targets.TARGETS`, e.g. ``"allocation_qp"``.
    generated_dir : path-like, optional
        Where its C lies; each folder has its own cached instance. Default
        :func:`~autovoyage.codegen.generate.default_generated_dir`.

    Returns
    -------
    GeneratedFunction
        Shared by every caller with the same ``name`` and folder: its buffers are too.
    """
    gen = str(Path(generated_dir) if generated_dir is not None else default_generated_dir())
    key = (name, gen)
    if key not in _LOADED:
        _LOADED[key] = GeneratedFunction(name, gen)
    return _LOADED[key]


def runtime_generated(f: ca.Function) -> GeneratedFunction:
    """Generate, build (once) and load a Function that is not a registered target.

    For functions whose shape depends on a run (a tuning horizon and path, a variant of the
    closed-loop step): the C goes to ``<cache>/runtime/<name>/``, not to ``generated/``, and
    is compiled under the same strict flags. The C is written anew on every call (tens of
    milliseconds); the library's name carries the source's hash, so a changed function is
    rebuilt and an unchanged one is taken from the cache.

    Parameters
    ----------
    f : casadi.Function
        Dense inputs and outputs; its name is its C symbol.

    Returns
    -------
    GeneratedFunction
    """
    folder = cache_dir() / "runtime" / f.name()
    generate_function(f, folder)
    return GeneratedFunction(f.name(), folder)


@cache
def target_function(name: str, backend: str = "c") -> GeneratedFunction | ca.Function:
    """Return target ``name``: its generated C (``"c"``) or its CasADi Function (``"casadi"``).

    Built or loaded once per process.

    Parameters
    ----------
    name : str
        Key of the target in ``TARGETS``.
    backend : {"c", "casadi"}
        The compiled C from ``generated/``, or the symbolic Function it was generated from.

    Returns
    -------
    GeneratedFunction or casadi.Function
        Callable with the target's inputs in either case.

    Raises
    ------
    ValueError
        ``backend`` is neither ``"c"`` nor ``"casadi"``.
    """
    if backend == "c":
        return load_generated(name)
    if backend != "casadi":
        raise ValueError(f"`backend` must be 'c' or 'casadi', got {backend!r}")
    from autovoyage.codegen.targets import TARGETS

    return TARGETS[name]()


def call(name: str, backend: str, *args: object) -> list[FloatArray]:
    """Evaluate target ``name`` with either backend; every output as a flat float array.

    Parameters
    ----------
    name : str
        The target, as for :func:`target_function`.
    backend : {"c", "casadi"}
        Which implementation evaluates it; the two should agree to rounding.
    *args : array_like
        The target's inputs, in the order of its Function.

    Returns
    -------
    list of ndarray
        One 1-D float array per output, a matrix flattened row by row.
    """
    out = target_function(name, backend)(*args)
    if out is None:  # CasADi caught a SIGINT during the call and returned nothing
        raise KeyboardInterrupt
    if isinstance(out, ca.DM):
        out = (out,)
    return [np.array(o, dtype=float).reshape(-1) for o in out]


def _casadi_function(name: str, backend: str) -> ca.Function:
    """Target ``name`` as a casadi.Function (the generated C's external, or the SX one)."""
    f = target_function(name, backend)
    return f.function if isinstance(f, GeneratedFunction) else f


@lru_cache(maxsize=256)  # one per (target, point count): a sweep's counts vary
def _mapped(name: str, backend: str, n: int, shared: tuple[int, ...]) -> ca.Function:
    return _casadi_function(name, backend).map(f"{name}_map{n}", "serial", n, list(shared), [])


def call_many(name: str, backend: str, *args: object) -> list[FloatArray]:
    """Evaluate target ``name`` at many points in one call (CasADi's ``Function.map``).

    Parameters
    ----------
    name : str
        The target, as for :func:`target_function`; its inputs and outputs are column vectors.
    backend : {"c", "casadi"}
        Which implementation evaluates it.
    *args : array_like
        The target's inputs: a (size, n) array holds one column per point, a (size,) array
        is the same for every point (passed once).

    Returns
    -------
    list of ndarray
        One (size, n) float array per output, column k for point k.
    """
    args = [np.asarray(a, dtype=float) for a in args]
    n = max((a.shape[1] for a in args if a.ndim == 2), default=1)
    if n == 0:  # no point: CasADi has no map of 0
        f = _casadi_function(name, backend)
        return [np.zeros((f.numel_out(i), 0)) for i in range(f.n_out())]
    shared = tuple(i for i, a in enumerate(args) if a.ndim < 2)
    out = _mapped(name, backend, n, shared)(*args)
    if out is None:  # CasADi caught a SIGINT during the call and returned nothing
        raise KeyboardInterrupt
    if isinstance(out, ca.DM):
        out = (out,)
    return [np.array(o, dtype=float).reshape(-1, n) for o in out]
