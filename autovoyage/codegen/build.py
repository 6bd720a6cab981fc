"""Compile generated C into shared libraries in a cache folder (never in the repository)."""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import casadi

from autovoyage.codegen.generate import default_generated_dir
from autovoyage.errors import CodegenError

__all__ = ["CFLAGS", "build_library", "cache_dir"]

# Strict warnings as errors. CasADi's fixed function signature passes work arrays (iw, w,
# mem) that simple functions never touch, so unused parameters are the one warning allowed.
CFLAGS = (
    "-O3",
    "-fPIC",
    "-shared",
    "-std=c99",
    "-pedantic",
    "-Wall",
    "-Wextra",
    "-Wno-unused-parameter",
    "-Werror",
)


def cache_dir() -> Path:
    """Return the folder of built libraries.

    Returns
    -------
    Path
        ``$AUTOVOYAGE_CACHE`` if set, else ``$XDG_CACHE_HOME/autovoyage`` (``~/.cache`` when
        ``XDG_CACHE_HOME`` is unset); not created here.
    """
    env = os.environ.get("AUTOVOYAGE_CACHE")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "autovoyage"


def _solver_flags(source: bytes) -> list[str]:
    """Include and link flags for solvers that generated code calls (CasADi's own copies).

    ``casadi.conic('daqp')`` and ``casadi.conic('osqp')`` generate calls into DAQP and OSQP;
    CasADi's wheel ships their headers and static libraries, so the built library is
    self-contained and nothing is downloaded.
    """
    root = Path(casadi.__file__).parent
    flags: list[str] = []
    for header, archive in ((b"#include <daqp/", "libdaqpstat.a"),
                            (b"#include <osqp/", "libosqpstatic.a")):  # fmt: skip
        if header not in source:
            continue
        static = root / archive
        if not static.is_file():
            raise CodegenError(f"generated code calls a solver but {static} is missing")
        flags.append(str(static))
    return [f"-I{root / 'include'}", *flags] if flags else []


def _compiler() -> str:
    cc = os.environ.get("CC", "gcc")
    if shutil.which(cc) is None:
        raise CodegenError(f"C compiler `{cc}` not found; install gcc or set CC")
    return cc


def build_library(name: str, generated_dir: Path | str | None = None) -> Path:
    """Compile ``generated/<name>.c`` once and return the path of the shared library.

    The library's file name carries a hash of the source and the flags, so a rebuilt library
    never shares a path with a stale one that a running process has already loaded.

    Parameters
    ----------
    name : str
        Target name: the C file ``<name>.c`` and its symbol.
    generated_dir : path-like, optional
        Folder holding the C; default :func:`~autovoyage.codegen.generate.default_generated_dir`.

    Returns
    -------
    Path
        ``autovoyage_<name>-<hash>.so`` in :func:`cache_dir`, built now or found there.

    Raises
    ------
    CodegenError
        When the source is missing or does not compile; the message holds the compiler's output.
    """
    gen = Path(generated_dir) if generated_dir is not None else default_generated_dir()
    src = gen / f"{name}.c"
    if not src.is_file():
        raise CodegenError(f"{src} does not exist; run `autovoyage codegen` to write it")
    cc = _compiler()
    source = src.read_bytes()
    extra = _solver_flags(source)
    digest = hashlib.sha256(source + " ".join((cc, *CFLAGS, *extra)).encode()).hexdigest()
    out_dir = cache_dir()
    # The prefix keeps clear of the libraries the solver wheels bundle (libosqp.so, ...).
    lib = out_dir / f"autovoyage_{name}-{digest[:16]}.so"
    if lib.is_file():
        return lib
    out_dir.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=".so", dir=out_dir)
    os.close(fd)
    cmd = [cc, *CFLAGS, str(src), "-o", tmp, *extra, "-lm"]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        os.unlink(tmp)
        lines = [ln for ln in proc.stderr.splitlines() if ": error:" in ln] or [proc.stderr.strip()]
        raise CodegenError(
            f"compiling {src.name} failed: {lines[0]}\n`{' '.join(cmd)}` said:\n{proc.stderr}"
        )
    os.replace(tmp, lib)  # atomic: a concurrent build never sees half a library
    return lib
