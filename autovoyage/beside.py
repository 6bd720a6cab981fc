"""Work run in a forked child process while the caller goes on with other work.

``autovoyage simulate`` spends most of its time after the voyage writing results: the summary
and the trajectory on one side, matplotlib's import and two plots on the other. On a machine
with two cores a :class:`Helper` draws the plots in a child while the caller writes the rest.
The command line forks its helper before the voyage, so that matplotlib is imported on the
other core meanwhile, and pickles the work (a module-level function and its arguments) to it
when it is wanted; :func:`beside` forks a child that already holds its work.

Where fork is not safe or fails, the work runs in the caller instead, after the caller's own
part:

- not on Linux (macOS frameworks are not fork-safe; Windows has no fork);
- when the process has other Python threads (a lock held by one of them at the fork stays
  locked in the child for ever: a Dask worker, a notebook kernel, a thread pool). Native
  threads of the libraries used here are fork-safe: OpenBLAS registers fork handlers, and
  HiGHS runs single-threaded (:mod:`autovoyage.lp`);
- when the fork itself fails (a process limit, no memory).

Signals: SIGINT and SIGTERM are blocked across the fork, and the child ignores both: the
caller decides. An interrupt it holds back while writing results
(:func:`autovoyage.interrupts.deferred`), sent to the whole process group (Ctrl-C), does not
cut a plot in half; if the caller leaves the block with an exception (a second signal), the
child is killed. A child whose caller dies reads the end of its job pipe and exits. A failure
in the child is raised in the caller: an OSError (a full disk) as the same OSError, anything
else as :class:`ChildFailed` with the child's traceback.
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
_SIGNALS = {signal.SIGINT, signal.SIGTERM}
_LENGTH = 8  # bytes of the job's length, sent first: the child reads exactly the job
_OPEN: set[int] = set()  # the caller's ends of live helpers' pipes: a later child closes them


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


def _read_exactly(fd: int, n: int) -> bytes:
    """``n`` bytes, or fewer where the pipe ends first (the caller died)."""
    chunks, got = [], 0
    while got < n and (chunk := os.read(fd, min(n - got, 1 << 20))):
        chunks.append(chunk)
        got += len(chunk)
    return b"".join(chunks)


def _read_all(fd: int) -> bytes:
    chunks = []
    while chunk := os.read(fd, 1 << 20):
        chunks.append(chunk)
    return b"".join(chunks)


def _receive(jobs: int) -> tuple | None:
    """The job sent to the child: (work, args), or None (closed without work, or too short:
    the caller died)."""
    head = _read_exactly(jobs, _LENGTH)
    if len(head) < _LENGTH:
        return None
    n = int.from_bytes(head, "little")
    body = _read_exactly(jobs, n)
    return pickle.loads(body) if len(body) == n else None


def _report_failure(report: int) -> None:
    """Send the exception being handled to the caller: pickled, with its traceback."""
    exc = sys.exc_info()[1]
    text = traceback.format_exc()[-_MESSAGE_LIMIT:]
    try:
        blob = pickle.dumps((exc if isinstance(exc, OSError) else None, text))
    except Exception:  # noqa: BLE001 - an OSError that does not pickle: its text only
        blob = pickle.dumps((None, text))
    with contextlib.suppress(OSError):
        os.write(report, blob)


def _child(jobs: int, report: int, imports: Sequence[str], preset: tuple | None,
           mask: set) -> None:  # fmt: skip
    """The child's whole life: import, get the job (``preset`` or from the pipe), run it,
    report; never returns. ``mask``: the caller's signal mask before the fork."""
    status = 0
    try:
        for sig in _SIGNALS:
            signal.signal(sig, signal.SIG_IGN)
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)
        for fd in _OPEN:  # other helpers' pipes: holding them would keep those open
            with contextlib.suppress(OSError):
                os.close(fd)
        _OPEN.clear()
        received: list = []  # drained while importing: the caller never waits on a full pipe
        reader = None
        if preset is None:
            reader = threading.Thread(target=lambda: received.append(_receive(jobs)))
            reader.start()
        for name in imports:
            importlib.import_module(name)
        if reader is not None:
            reader.join()
        job = preset if preset is not None else received[0] if received else None
        if job is not None:
            work, args = job
            work(*args)
    except BaseException:  # noqa: BLE001 - everything is reported to the caller
        status = 1
        _report_failure(report)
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
        :func:`can_fork`. A fork that fails runs the work in the caller too.

    Attributes
    ----------
    forked : bool
        Whether there is a child.

    Notes
    -----
    Use it as a context manager: leaving the ``with`` block closes it (:meth:`close`: a
    child still without work is killed, it has nothing to lose). The child sees the caller's
    memory of the moment of the fork; the work and its arguments are pickled to it, so
    ``work`` must be a module-level function.
    """

    def __init__(self, imports: Sequence[str] = (), *, fork: bool | None = None) -> None:
        self._start(tuple(imports), None, fork)

    def _start(self, imports: tuple, preset: tuple | None, fork: bool | None) -> None:
        """Fork the child; ``preset``: the (work, args) it holds from the start (:func:`beside`)."""
        self.forked = can_fork() if fork is None else bool(fork)
        self._pid: int | None = None
        self._jobs: int | None = None
        self._report: int | None = None
        self._preset = preset is not None
        if self.forked:
            try:
                self.forked = self._fork(imports, preset)
            except BaseException:  # a signal held back across the fork lands here
                self.close()
                raise

    def _fork(self, imports: tuple, preset: tuple | None) -> bool:
        """Fork the child with SIGINT and SIGTERM held until both sides are set up.

        Held twice: blocked in this thread (the child inherits the mask, and ignores them
        before it unblocks), and their Python handlers replaced by a recorder, since another
        thread (a native one: OpenBLAS's) may take a signal for this one. A signal recorded
        is raised once the child is known (:meth:`close` can then end it).
        """
        held: list[int] = []
        main = threading.current_thread() is threading.main_thread()
        old = {s: signal.signal(s, lambda signum, frame: held.append(signum))
               for s in _SIGNALS} if main else {}  # fmt: skip
        try:
            return self._fork_held(imports, preset)
        finally:
            for s, handler in old.items():
                signal.signal(s, handler)
            for s in held[:1]:
                signal.raise_signal(s)

    def _fork_held(self, imports: tuple, preset: tuple | None) -> bool:
        mask = signal.pthread_sigmask(signal.SIG_BLOCK, _SIGNALS)
        fds: list[int] = []
        try:
            try:
                jobs_r, jobs_w = os.pipe()
                fds += [jobs_r, jobs_w]
                report_r, report_w = os.pipe()
                fds += [report_r, report_w]
                pid = os.fork()
            except OSError:  # no fork here: the work runs in the caller
                for fd in fds:
                    os.close(fd)
                return False
            if pid == 0:
                try:
                    os.close(jobs_w)
                    os.close(report_r)
                finally:
                    _child(jobs_r, report_w, imports, preset, mask)  # never returns
            os.close(jobs_r)
            os.close(report_w)
            # each descriptor is closed once and then forgotten (its number is soon reused)
            self._pid, self._jobs, self._report = pid, jobs_w, report_r
            _OPEN.update((jobs_w, report_r))
            return True
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, mask)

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
        OSError
            ``work`` raised one in the child (a full disk).
        ChildFailed
            ``work`` raised anything else, or the child died; raised when the block ends
            without an exception of its own.
        """
        if self._pid is None:
            if self.forked:
                raise RuntimeError("a Helper runs one piece of work")
            yield False
            work(*args)
            return
        try:
            self._send(work, args)
            yield True
            status, failure = self._wait()
        except BaseException:  # the block failed, or a second signal while waiting
            self.close()
            raise
        if status == 0:
            return
        exc, text = failure
        if isinstance(exc, OSError):
            raise exc
        died = f"died of signal {-status}" if status < 0 else f"exited with status {status}"
        raise ChildFailed(text.strip() or f"the child process {died}")

    def _send(self, work: Callable[..., object], args: tuple) -> None:
        """Pickle the job into the pipe (the child drains it as it is written); a broken
        pipe means the child ended before its work came (an import failed): its report
        says why."""
        jobs, self._jobs = self._jobs, None
        _OPEN.discard(jobs)
        if self._preset:  # the child has its work already
            os.close(jobs)
            return
        blob = pickle.dumps((work, args), protocol=pickle.HIGHEST_PROTOCOL)
        with contextlib.suppress(BrokenPipeError), os.fdopen(jobs, "wb") as pipe:
            pipe.write(len(blob).to_bytes(_LENGTH, "little"))
            pipe.write(blob)

    def _wait(self, *, kill: bool = False) -> tuple[int, tuple]:
        """Read the child's report to its end and reap it: (status, (exception, traceback));
        status < 0 is the signal that ended it. ``kill``, or an exception while reading (a
        second signal), SIGKILLs it first."""
        pid, self._pid = self._pid, None
        report, self._report = self._report, None
        _OPEN.discard(report)
        try:
            if kill:
                _kill(pid)
            blob = _read_all(report)
        except BaseException:
            _kill(pid)
            raise
        finally:
            os.close(report)
            _, raw = os.waitpid(pid, 0)
        status = -os.WTERMSIG(raw) if os.WIFSIGNALED(raw) else os.WEXITSTATUS(raw)
        try:
            failure = pickle.loads(blob) if blob else (None, "")
        except Exception:  # noqa: BLE001 - a report cut short (the child was killed)
            failure = (None, blob.decode(errors="replace"))
        return status, failure

    def close(self) -> None:
        """End a child that has not finished its work, or has none (SIGKILL), and reap it."""
        if self._pid is None:
            return
        if self._jobs is not None:
            jobs, self._jobs = self._jobs, None
            _OPEN.discard(jobs)
            os.close(jobs)
        self._wait(kill=True)


def _kill(pid: int) -> None:
    with contextlib.suppress(OSError):
        os.kill(pid, signal.SIGKILL)


@contextlib.contextmanager
def beside(work: Callable[..., object], *args: object, fork: bool | None = None
           ) -> Iterator[bool]:  # fmt: skip
    """Run ``work(*args)`` in a child forked now, holding its work in its memory (nothing is
    pickled), while the ``with`` block runs.

    Parameters
    ----------
    work : callable
        Its return value is dropped. It must not need what the block changes (the child
        sees the memory of the moment of the fork).
    *args : object
        Its arguments.
    fork : bool, optional
        Force a child (True) or none (False); default :func:`can_fork`.

    Yields
    ------
    bool
        Whether ``work`` runs in a child.

    Raises
    ------
    OSError
        ``work`` raised one in the child.
    ChildFailed
        ``work`` raised anything else, or the child died.
    """
    helper = Helper.__new__(Helper)
    helper._start((), (work, args), fork)
    with helper, helper.beside(work, *args) as forked:
        yield forked
