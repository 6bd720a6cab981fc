"""SIGINT and SIGTERM: a clean end with what was done kept, and exit status 128 + signal.

Ctrl-C raises :class:`KeyboardInterrupt` as always; :func:`terminate_as_interrupt` makes a
SIGTERM raise :class:`Terminated` (a ``KeyboardInterrupt``) the same way, so one ``except``
ends a run cleanly on both. A long computation that can keep what it did raises
:class:`Interrupted` carrying it (``simulate_voyage`` does, with the voyage so far).
:func:`deferred` holds signals back while results are written, so that they are whole.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator

__all__ = ["Interrupted", "Terminated", "deferred", "exit_status", "signal_name", "signal_of",
           "terminate_as_interrupt"]  # fmt: skip


class Terminated(KeyboardInterrupt):
    """Raised by SIGTERM inside :func:`terminate_as_interrupt`."""


class Interrupted(KeyboardInterrupt):
    """A run ended by SIGINT or SIGTERM, with what it did so far.

    Parameters
    ----------
    signum : int
        ``signal.SIGINT`` or ``signal.SIGTERM``.
    partial : object
        What was done before the signal (for a voyage: its :class:`VoyageResult`).
    """

    def __init__(self, signum: int, partial: object = None) -> None:
        super().__init__(signal_name(signum))
        self.signum, self.partial = int(signum), partial


def signal_of(exc: BaseException) -> int:
    """Return the signal behind an interrupt: SIGTERM for :class:`Terminated`, else SIGINT.

    Parameters
    ----------
    exc : BaseException
        A ``KeyboardInterrupt`` (plain, :class:`Terminated` or :class:`Interrupted`).

    Returns
    -------
    int
        ``signal.SIGINT`` or ``signal.SIGTERM``.
    """
    if isinstance(exc, Interrupted):
        return exc.signum
    return int(signal.SIGTERM if isinstance(exc, Terminated) else signal.SIGINT)


def exit_status(exc: BaseException) -> int:
    """Return the shell's exit status of a run ended by ``exc``: 130 (SIGINT), 143 (SIGTERM).

    Parameters
    ----------
    exc : BaseException
        The interrupt (as :func:`signal_of`).

    Returns
    -------
    int
        128 plus the signal's number.
    """
    return 128 + signal_of(exc)


def _raise_terminated(signum: int, frame: object) -> None:
    raise Terminated(signal_name(signum))


def _main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


def signal_name(signum: int) -> str:
    """Return ``"SIGINT"``, ``"SIGTERM"``, ... for a signal number.

    Parameters
    ----------
    signum : int

    Returns
    -------
    str
    """
    return signal.Signals(signum).name


@contextlib.contextmanager
def terminate_as_interrupt() -> Iterator[None]:
    """Within the block, SIGTERM raises :class:`Terminated` (main thread only)."""
    if not _main_thread():  # handlers belong to the main thread: leave them as they are
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


@contextlib.contextmanager
def deferred() -> Iterator[None]:
    """Hold SIGINT and SIGTERM back until the block ends, then raise the first one.

    A second signal while one is held raises at once: a user who insists is not ignored.
    A signal held while the block raises is dropped (the block's exception goes on).
    """
    if not _main_thread():
        yield
        return
    held: list[int] = []

    def hold(signum: int, frame: object) -> None:
        if held:
            raise (Terminated if signum == signal.SIGTERM else KeyboardInterrupt)()
        held.append(signum)

    previous: dict[int, object] = {}
    try:
        for s in (signal.SIGINT, signal.SIGTERM):  # one at a time: each is restored below
            previous[s] = signal.getsignal(s)
            signal.signal(s, hold)
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
    if held:
        raise Terminated() if held[0] == signal.SIGTERM else KeyboardInterrupt()
