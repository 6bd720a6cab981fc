"""autovoyage.beside: work in a forked child beside the caller, its failures reported."""

from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path

import pytest

from autovoyage.beside import ChildFailed, beside, can_fork

pytestmark = pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")


def test_work_runs_in_a_child_while_the_block_runs(tmp_path: Path) -> None:
    """The child writes its pid while the block, in the caller, writes its own."""
    mark = tmp_path / "child"
    with beside(lambda: mark.write_text(str(os.getpid())), fork=True) as forked:
        (tmp_path / "caller").write_text(str(os.getpid()))
    assert forked
    assert int(mark.read_text()) != os.getpid() == int((tmp_path / "caller").read_text())


def test_a_failure_in_the_child_is_raised_with_its_traceback() -> None:
    """An exception in the child becomes ChildFailed naming it, after the block has run."""
    def work() -> None:
        raise ValueError("no such figure")

    ran = []
    with pytest.raises(ChildFailed, match=r"(?s)Traceback.*ValueError: no such figure"):
        with beside(work, fork=True):
            ran.append(True)
    assert ran == [True]


def test_the_child_ignores_sigint_and_sigterm(tmp_path: Path) -> None:
    """Signals to the whole group (Ctrl-C) do not cut the child's work short: the caller
    decides."""
    mark = tmp_path / "done"

    def work() -> None:
        os.kill(os.getpid(), signal.SIGINT)
        os.kill(os.getpid(), signal.SIGTERM)
        mark.write_text("done")

    with beside(work, fork=True):
        pass
    assert mark.read_text() == "done"


def test_a_child_killed_by_a_signal_is_a_failure() -> None:
    """A child that dies of SIGKILL is reported as such, not taken for success."""
    with pytest.raises(ChildFailed, match="died of signal 9"):
        with beside(lambda: os.kill(os.getpid(), 9), fork=True):
            pass


def test_the_child_is_killed_when_the_block_fails(tmp_path: Path) -> None:
    """A block that raises does not wait for the child: it is killed and reaped at once."""
    mark = tmp_path / "late"

    def slow() -> None:
        time.sleep(30)
        mark.write_text("too late")

    t0 = time.monotonic()
    with pytest.raises(KeyError), beside(slow, fork=True):
        raise KeyError("the caller's own error")
    assert time.monotonic() - t0 < 10 and not mark.exists()


def test_without_fork_the_work_runs_in_the_caller_after_the_block() -> None:
    """fork=False: the same work, in this process, after the block."""
    order = []
    with beside(lambda: order.append(("work", os.getpid())), fork=False) as forked:
        order.append(("block", os.getpid()))
    assert not forked and order == [("block", os.getpid()), ("work", os.getpid())]


def test_no_fork_beside_other_threads() -> None:
    """A process with another Python thread is never forked (its locks could stay held)."""
    stop = threading.Event()
    thread = threading.Thread(target=stop.wait)
    thread.start()
    try:
        assert not can_fork()
    finally:
        stop.set()
        thread.join()
