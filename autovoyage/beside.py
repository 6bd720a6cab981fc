"""One piece of work run in a forked child process while the caller goes on with another.

``autovoyage simulate`` spends most of its time after the voyage writing results: the summary
and the trajectory on one side, matplotlib's import and two plots on the other. On a machine
with two cores, :func:`beside` draws the plots in a child (``os.fork``: the child has the
voyage in memory already, nothing is pickled) while the caller writes the rest.

Where fork is not safe it runs the work in the caller instead, after the caller's own part:

- not on Linux (macOS frameworks are not fork-safe; Windows has no fork);
- when the process has other Python threads (a lock held by one of them at the fork stays
  locked in the child for ever: a Dask worker, a thread pool).

The child ignores SIGINT and SIGTERM: the caller decides. An interrupt it holds back while
writing results (:func:`autovoyage.interrupts.deferred`), sent to the whole process group
(Ctrl-C), does not cut a plot in half; if the caller leaves the block with an exception (a
second signal), the child is killed. A failure in the child becomes
:class:`ChildFailed` in the caller, with the child's traceback.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
import traceback
from collections.abc import Callable, Iterator

__all__ = ["ChildFailed", "beside", "can_fork"]

_MESSAGE_LIMIT = 64 * 1024  # bytes of the child's traceback passed back


class ChildFailed(RuntimeError):
    """The work run beside the caller failed: a bug, so its traceback is the message."""


def can_fork() -> bool:
    """Whether :func:`beside` runs its work in a child process here.

    Returns
    -------
    bool
        On Linux, with no Python thread but this one (the module says why).
    """
    return (sys.platform.startswith("linux") and hasattr(os, "fork")
            and threading.active_count() == 1
            and threading.current_thread() is threading.main_thread())  # fmt: skip


@contextlib.contextmanager
def beside(work: Callable[[], object], *, fork: bool | None = None) -> Iterator[bool]:
    """Run ``work()`` in a forked child while the ``with`` block runs; wait for it at the end.

    Parameters
    ----------
    work : callable
        Takes no argument; its return value is dropped. It must not touch what the block
        changes (the child sees the memory of the moment of the fork).
    fork : bool, optional
        Force a child (True) or the caller (False); default :func:`can_fork`.

    Yields
    ------
    bool
        Whether ``work`` runs in a child.

    Raises
    ------
    ChildFailed
        ``work`` raised or its child died; raised when the block ends without an exception
        of its own.
    """
    use_child = can_fork() if fork is None else bool(fork)
    if not use_child:
        yield False
        work()
        return
    read_end, write_end = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: never returns into the caller's code
        status = 0
        try:
            os.close(read_end)
            signal.signal(signal.SIGINT, signal.SIG_IGN)
            signal.signal(signal.SIGTERM, signal.SIG_IGN)
            work()
        except BaseException:  # noqa: BLE001 - everything is reported to the parent
            status = 1
            with contextlib.suppress(OSError):
                os.write(write_end, traceback.format_exc().encode()[-_MESSAGE_LIMIT:])
        finally:
            os._exit(status)  # no atexit, no buffers flushed twice, no temp folder removed
    os.close(write_end)
    try:
        yield True
        status, message = _reap(pid, read_end)
    except BaseException:  # the block failed, or a second signal while waiting
        with contextlib.suppress(OSError):
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
        with contextlib.suppress(OSError):
            os.close(read_end)
        raise
    if status != 0:
        died = (f"died of signal {-status}" if status < 0 else f"exited with status {status}")
        raise ChildFailed(message.strip() or f"the child process {died}")


def _reap(pid: int, read_end: int) -> tuple[int, str]:
    """Read the child's report to its end and wait for it: (status, message); status < 0 is
    the signal that ended it."""
    chunks = []
    while chunk := os.read(read_end, 65536):
        chunks.append(chunk)
    os.close(read_end)
    _, raw = os.waitpid(pid, 0)
    status = -os.WTERMSIG(raw) if os.WIFSIGNALED(raw) else os.WEXITSTATUS(raw)
    return status, b"".join(chunks).decode(errors="replace")
