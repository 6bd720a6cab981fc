"""Time a generated function call by call in C (``benchmarks/c/time_generated.c``).

Python's per-call overhead (about 2-25 us) hides what the generated code itself costs; this
harness calls the built library from C with one ``clock_gettime`` pair around each call, so
the percentiles are those of single calls.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from autovoyage.codegen.build import build_library, cache_dir

HARNESS = Path(__file__).with_name("c") / "time_generated.c"


def harness() -> Path:
    """Compile the harness once per version of its source (into the cache folder)."""
    digest = hashlib.sha256(HARNESS.read_bytes()).hexdigest()[:12]
    exe = cache_dir() / f"time_generated-{digest}"
    if not exe.is_file():
        exe.parent.mkdir(parents=True, exist_ok=True)
        subprocess.run(
            ["gcc", "-O2", "-std=c99", str(HARNESS), "-o", str(exe), "-ldl"], check=True
        )
    return exe


def time_in_c(
    name: str, rows: np.ndarray, n_out: int, generated_dir: Path | str | None = None,
    feedback: tuple[int, int, int] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Call generated ``name`` once per row of ``rows`` from C.

    Parameters
    ----------
    name : str
        The generated function (``generated/<name>.c``, or in ``generated_dir``).
    rows : ndarray, shape (N, total input length)
        Each row: the dense inputs one after another (column-major within an input).
    n_out : int
        Total length of the dense outputs.
    generated_dir : path, optional
        Folder of the generated C, when not the repository's ``generated/``.
    feedback : (out_offset, in_offset, length), optional
        Copy that part of each call's outputs into the next row's inputs (for example the
        forces into ``f_prev``), as a simulation does.

    Returns
    -------
    outputs : ndarray, shape (N, n_out)
    times : ndarray, shape (N,)
        Wall time of each call [us].
    """
    lib = build_library(name, generated_dir)
    with tempfile.TemporaryDirectory() as tmp:
        fin, fout, ftimes = (Path(tmp) / s for s in ("in", "out", "times"))
        np.ascontiguousarray(rows, dtype=float).tofile(fin)
        env = dict(os.environ)
        if feedback is not None:
            env["FEEDBACK"] = ":".join(str(int(v)) for v in feedback)
        subprocess.run([str(harness()), str(lib), name, str(fin), str(fout), str(ftimes)],
                       check=True, env=env)  # fmt: skip
        out = np.fromfile(fout).reshape(len(rows), n_out)
        times = np.fromfile(ftimes) / 1e3
    return out, times
