"""Work run in a forked child process while the caller goes on with other work.

``autovoyage simulate`` spends most of its time after the voyage writing results: the summary
and the trajectory on one side, matplotlib's import and two plots on the other. On a machine
with two cores a :class:`Helper` draws the plots in a child while the caller writes the rest.
The command line forks its helper before the voyage, so that matplotlib is imported on the
other core meanwhile; the work (a module-level function and its arguments) is pickled to it
when it is wanted.

Where fork is not safe the work runs in the caller instead, after the caller's own part:

- not on Linux (macOS frameworks are not fork-safe; Windows has no fork);
- when the process has other Python threads (a lock held by one of them at the fork stays
  locked in the child for ever: a Dask worker, a thread pool).

The child ignores SIGINT and SIGTERM: the caller decides. An interrupt it holds back while
writing results (:func:`autovoyage.interrupts.deferred`), sent to the whole process group
(Ctrl-C), does not cut a plot in half; if the caller leaves the block with an exception (a
second signal), the child is killed. A child whose caller dies reads the end of its job pipe
and exits. A failure in the child becomes :class:`ChildFailed` in the caller, with the
child's traceback.
"""

from __future__ import annotations

import contextlib
import importlib
import os
import pickle
import signal
import sys
import threading
import traceback
from collections.abc import Callable, Iterator, Sequence

__all__ = ["ChildFailed", "Helper", "beside", "can_fork"]

_MESSAGE_LIMIT = 64 * 1024  # bytes of the child's traceback passed back


class ChildFailed(RuntimeError):
    """The work run beside the caller failed: a bug, so its traceback is the message."""


def can_fork() -> bool:
    """Whether a :class:`Helper` forks a child here.

    Returns
    -------
    bool
        On Linux, with no Python thread but this one (the module says why).
    """
    return (sys.platform.startswith("linux") and hasattr(os, "fork")
            and threading.active_count() == 1
            and threading.current_thread() is threading.main_thread())  # fmt: skip


def _read_all(fd: int) -> bytes:
    chunks = []
    while chunk := os.read(fd, 1 << 20):
        chunks.append(chunk)
    return b"".join(chunks)


def _child(jobs: int, report: int, imports: Sequence[str]) -> None:
    """The child's whole life: import, wait for one job, run it, report; never returns."""
    status = 0
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        received: list[bytes] = []  # drained while importing: the caller never waits on a
        reader = threading.Thread(target=lambda: received.append(_read_all(jobs)))  # full pipe
        reader.start()
        for name in imports:
            importlib.import_module(name)
        reader.join()
        job = received[0] if received else b""
        if job:  # empty: the caller closed the pipe without work (or died)
            work, args = pickle.loads(job)
            work(*args)
    except BaseException:  # noqa: BLE001 - everything is reported to the caller
        status = 1
        with contextlib.suppress(OSError):
            os.write(report, traceback.format_exc().encode()[-_MESSAGE_LIMIT:])
    finally:
        os._exit(status)  # no atexit, no buffers flushed twice, no temp folder removed


class Helper:
    """A child process forked now, which imports ``imports`` and then runs one piece of work.

    Parameters
    ----------
    imports : sequence of str
        Modules the child imports at once, while the caller goes on (``"matplotlib.figure"``).
    fork : bool, optional
        Force a child (True) or none (False: the work runs in the caller); default
        :func:`can_fork`.

    Attributes
    ----------
    forked : bool
        Whether there is a child.

    Notes
    -----
    Use it as a context manager: leaving the ``with`` block closes it (:meth:`close`: a
    child still without work is killed, it has nothing to lose). The
    child sees the caller's memory of the moment of the fork; the work and its arguments are
    pickled to it, so ``work`` must be a module-level function.
    """

    def __init__(self, imports: Sequence[str] = (), *, fork: bool | None = None) -> None:
        self.forked = can_fork() if fork is None else bool(fork)
        self._pid: int | None = None
        self._jobs: int | None = None
        self._report: int | None = None
        if not self.forked:
            return
        jobs_r, jobs_w = os.pipe()
        report_r, report_w = os.pipe()
        pid = os.fork()
        if pid == 0:
            os.close(jobs_w)
            os.close(report_r)
            _child(jobs_r, report_w, tuple(imports))
        os.close(jobs_r)
        os.close(report_w)
        # each descriptor is closed once and then forgotten (its number is soon another file's)
        self._pid, self._jobs, self._report = pid, jobs_w, report_r

    def __enter__(self) -> Helper:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @contextlib.contextmanager
    def beside(self, work: Callable[..., object], *args: object) -> Iterator[bool]:
        """Run ``work(*args)`` in the child while the ``with`` block runs; wait for it after.

        Parameters
        ----------
        work : callable
            A module-level function; its return value is dropped.
        *args : object
            Its arguments (pickled to the child).

        Yields
        ------
        bool
            Whether ``work`` runs in a child (else it runs here, after the block).

        Raises
        ------
        ChildFailed
            ``work`` raised or the child died; raised when the block ends without an
            exception of its own.
        """
        if self._pid is None:
            if self.forked:
                raise RuntimeError("a Helper runs one piece of work")
            yield False
            work(*args)
            return
        try:
            jobs, self._jobs = self._jobs, None
            # the child drains the pipe as it is written; a broken pipe means it ended before
            # its work came (an import failed), and its report says why
            with contextlib.suppress(BrokenPipeError), os.fdopen(jobs, "wb") as pipe:
                pickle.dump((work, args), pipe, protocol=pickle.HIGHEST_PROTOCOL)
            yield True
            status, message = self._wait()
        except BaseException:  # the block failed, or a second signal while waiting
            self.close()
            raise
        if status != 0:
            died = (f"died of signal {-status}" if status < 0 else f"exited with status {status}")
            raise ChildFailed(message.strip() or f"the child process {died}")

    def _wait(self, *, kill: bool = False) -> tuple[int, str]:
        """Read the child's report to its end and reap it: (status, message); status < 0
        is the signal that ended it. ``kill``, or an exception while reading (a second
        signal), SIGKILLs it first."""
        pid, self._pid = self._pid, None
        report, self._report = self._report, None
        try:
            if kill:
                _kill(pid)
            message = _read_all(report).decode(errors="replace")
        except BaseException:
            _kill(pid)
            raise
        finally:
            os.close(report)
            _, raw = os.waitpid(pid, 0)
        status = -os.WTERMSIG(raw) if os.WIFSIGNALED(raw) else os.WEXITSTATUS(raw)
        return status, message

    def close(self) -> None:
        """End a child that has not finished its work, or has none (SIGKILL), and reap it."""
        if self._pid is None:
            return
        if self._jobs is not None:
            jobs, self._jobs = self._jobs, None
            os.close(jobs)
        self._wait(kill=True)


def _kill(pid: int) -> None:
    with contextlib.suppress(OSError):
        os.kill(pid, signal.SIGKILL)


@contextlib.contextmanager
def beside(work: Callable[..., object], *args: object, fork: bool | None = None
           ) -> Iterator[bool]:  # fmt: skip
    """Run ``work(*args)`` in a child forked now while the ``with`` block runs.

    The same as ``with Helper(fork=fork) as h, h.beside(work, *args)``.

    Parameters
    ----------
    work : callable
        A module-level function; its return value is dropped.
    *args : object
        Its arguments (pickled to the child).
    fork : bool, optional
        Force a child (True) or none (False); default :func:`can_fork`.

    Yields
    ------
    bool
        Whether ``work`` runs in a child.

    Raises
    ------
    ChildFailed
        ``work`` raised or the child died.
    """
    with Helper(fork=fork) as helper, helper.beside(work, *args) as forked:
        yield forked
