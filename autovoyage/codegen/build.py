"""Compile generated C into shared libraries in a cache folder (never in the repository)."""

from __future__ import annotations

import hashlib
import os
import shutil
import signal
import subprocess
import tempfile
import threading
from pathlib import Path

import casadi

from autovoyage.codegen.generate import default_generated_dir
from autovoyage.errors import CodegenError

__all__ = ["CASADI_FLAGS", "CFLAGS", "build_library", "cache_dir"]

# Strict warnings as errors. CasADi's fixed function signature passes work arrays (iw, w,
# mem) that simple functions never touch, so unused parameters are the one warning allowed.
# Speed without changing a result: -fno-math-errno lets sqrt be one instruction (errno is never
# read). No -march: the flags are the same on every machine. -O2, not -O3: -O3's loop
# vectorizer made the voyage's closed-loop step 1.5x slower (median 1.30 -> 0.84 us on the
# default voyage's 34,488 steps, the outputs bitwise the same; the plant rollout is unchanged).
CFLAGS = (
    "-O2",
    "-fno-math-errno",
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


# CasADi's generated C exports its API with CASADI_SYMBOL_EXPORT, which marks it visible when
# GCC_HASCLASSVISIBILITY is defined; everything else (casadi_sq, casadi_fmax, casadi_copy, ...)
# then becomes local to the library and is inlined instead of called through the PLT. About
# 1.2x on the voyage's step (benchmarks/bench_voyage.py). Other C (the BINN kernel) keeps the
# default visibility.
CASADI_FLAGS = ("-fvisibility=hidden", "-DGCC_HASCLASSVISIBILITY")


def _visibility_flags(source: bytes) -> list[str]:
    return list(CASADI_FLAGS) if b"#define CASADI_SYMBOL_EXPORT" in source else []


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
        When the source is missing or does not compile (the message holds the compiler's
        output), or the cache folder cannot be written (the message names it and
        ``AUTOVOYAGE_CACHE``).

    Notes
    -----
    Each library is stored with the SHA-256 of its bytes (``<library>.sha256``), written when
    it was built; a library that no longer matches (truncated, altered) is rebuilt. Builds
    write a temporary file and rename it, the compiler dies with this process, and temporary
    files of builds whose process is gone are removed by the next build.
    """
    gen = Path(generated_dir) if generated_dir is not None else default_generated_dir()
    src = gen / f"{name}.c"
    if not src.is_file():
        raise CodegenError(f"{src} does not exist; run `autovoyage codegen` to write it")
    cc = _compiler()
    source = src.read_bytes()
    extra = _solver_flags(source)
    visibility = _visibility_flags(source)
    digest = hashlib.sha256(
        source + " ".join((cc, *CFLAGS, *visibility, *extra)).encode()
    ).hexdigest()
    out_dir = cache_dir()
    # The prefix keeps clear of the libraries the solver wheels bundle (libosqp.so, ...).
    lib = out_dir / f"autovoyage_{name}-{digest[:16]}.so"
    if _intact(lib):
        return lib
    _writable(out_dir)
    _remove_orphans(out_dir)
    fd, tmp = tempfile.mkstemp(prefix=f"{_TMP_PREFIX}{os.getpid()}-", suffix=".so", dir=out_dir)
    os.close(fd)
    try:
        cmd = [cc, *CFLAGS, *visibility, str(src), "-o", tmp, *extra, "-lm"]
        returncode, stderr = _compile(cmd, tmp)
        if returncode != 0:
            lines = [ln for ln in stderr.splitlines() if ": error:" in ln] or [stderr.strip()]
            raise CodegenError(
                f"compiling {src.name} failed: {lines[0]}\n`{' '.join(cmd)}` said:\n{stderr}"
            )
        _write_atomic(_checksum_path(lib), _sha256(Path(tmp)))
        os.replace(tmp, lib)  # atomic: a concurrent build never sees half a library
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return lib


_TMP_PREFIX = ".building-"  # temporary libraries: .building-<pid>-<random>.so


def _checksum_path(lib: Path) -> Path:
    return lib.with_name(lib.name + ".sha256")


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _intact(lib: Path) -> bool:
    """True if ``lib`` exists and matches the checksum recorded when it was built.

    A library that is truncated or altered (or has no checksum: built by an older version)
    is removed, so that it is rebuilt; a concurrent process that rebuilt it meanwhile is
    harmless (the rename is atomic and the content the same).
    """
    if not lib.is_file():
        return False
    stamp = _checksum_path(lib)
    try:
        if stamp.read_text().strip() == _sha256(lib):
            return True
    except OSError:
        pass
    for path in (lib, stamp):
        try:
            path.unlink()
        except OSError:
            pass
    return False


def _writable(folder: Path) -> None:
    """Create ``folder`` if needed; a one-line CodegenError if it cannot hold the libraries."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = tempfile.NamedTemporaryFile(dir=folder, prefix=".probe-", delete=True)
        probe.close()
    except OSError as exc:
        raise CodegenError(
            f"the library cache {folder} cannot be written ({exc.strerror or exc}); set "
            "AUTOVOYAGE_CACHE to a writable folder"
        ) from None


def _remove_orphans(folder: Path) -> None:
    """Delete temporary libraries left by builds whose process no longer runs."""
    for path in folder.glob(f"{_TMP_PREFIX}*"):
        pid = path.name[len(_TMP_PREFIX):].split("-", 1)[0]
        if pid.isdigit() and not _running(int(pid)):
            try:
                path.unlink()
            except OSError:
                pass


def _running(pid: int) -> bool:
    """True if process ``pid`` exists and is not a zombie."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:  # a zombie (dead, not yet reaped) still answers kill(pid, 0)
        stat = Path(f"/proc/{pid}/stat").read_text()
        return stat[stat.rindex(")") + 2] != "Z"
    except (OSError, ValueError, IndexError):
        return True


def _compile(cmd: list[str], scratch: str) -> tuple[int, str]:
    """Run the compiler in its own process group, killed as a whole if this process is
    interrupted (an exception, or SIGTERM) while it runs; the driver also dies with this
    process if it is killed outright (Linux: PR_SET_PDEATHSIG). On SIGTERM the file
    ``scratch`` is removed before this process dies."""
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_die_with_parent, start_new_session=True)  # fmt: skip

    def kill_group() -> None:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except OSError:
            pass
        proc.wait()

    previous = None
    if threading.current_thread() is threading.main_thread():

        def on_term(signum: int, frame: object) -> None:
            kill_group()
            if os.path.exists(scratch):
                os.unlink(scratch)
            signal.signal(signal.SIGTERM, previous)
            os.kill(os.getpid(), signal.SIGTERM)  # then die as the previous handler says

        previous = signal.signal(signal.SIGTERM, on_term)
    try:
        _, stderr = proc.communicate()
    except BaseException:
        kill_group()
        raise
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
    return proc.returncode, stderr


def _die_with_parent() -> None:  # pragma: no cover - runs in the child
    try:
        import ctypes

        ctypes.CDLL(None).prctl(1, 9)  # PR_SET_PDEATHSIG = 1, SIGKILL = 9
    except (OSError, AttributeError):
        pass


def _write_atomic(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f"{_TMP_PREFIX}{os.getpid()}-", dir=path.parent)
    with os.fdopen(fd, "w") as fh:
        fh.write(text + "\n")
    os.replace(tmp, path)
