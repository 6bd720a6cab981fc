"""autovoyage.beside: work in a forked child beside the caller, its failures reported."""

from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path

import pytest

from autovoyage.beside import ChildFailed, Helper, beside, can_fork

pytestmark = pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")


def _write_pid(path: Path) -> None:
    path.write_text(str(os.getpid()))


def _fail(text: str) -> None:
    raise ValueError(text)


def _kill_self() -> None:
    os.kill(os.getpid(), signal.SIGKILL)


def _sleep_then_write(path: Path) -> None:
    time.sleep(30)
    path.write_text("too late")


def _signal_self_then_write(path: Path) -> None:
    os.kill(os.getpid(), signal.SIGINT)
    os.kill(os.getpid(), signal.SIGTERM)
    path.write_text("done")


def _modules_then_write(path: Path, names: list[str]) -> None:
    import sys

    path.write_text(",".join(n for n in names if n in sys.modules))


def test_work_runs_in_a_child_while_the_block_runs(tmp_path: Path) -> None:
    """The child writes its pid while the block, in the caller, writes its own."""
    mark = tmp_path / "child"
    with beside(_write_pid, mark, fork=True) as forked:
        (tmp_path / "caller").write_text(str(os.getpid()))
    assert forked
    assert int(mark.read_text()) != os.getpid() == int((tmp_path / "caller").read_text())


def test_a_failure_in_the_child_is_raised_with_its_traceback() -> None:
    """An exception in the child becomes ChildFailed naming it, after the block has run."""
    ran = []
    with pytest.raises(ChildFailed, match=r"(?s)Traceback.*ValueError: no such figure"):
        with beside(_fail, "no such figure", fork=True):
            ran.append(True)
    assert ran == [True]


def test_the_child_ignores_sigint_and_sigterm(tmp_path: Path) -> None:
    """Signals to the whole group (Ctrl-C) do not cut the child's work short: the caller
    decides."""
    mark = tmp_path / "done"
    with beside(_signal_self_then_write, mark, fork=True):
        pass
    assert mark.read_text() == "done"


def test_a_child_killed_by_a_signal_is_a_failure() -> None:
    """A child that dies of SIGKILL is reported as such, not taken for success."""
    with pytest.raises(ChildFailed, match="died of signal 9"):
        with beside(_kill_self, fork=True):
            pass


def test_the_child_is_killed_when_the_block_fails(tmp_path: Path) -> None:
    """A block that raises does not wait for the child: it is killed and reaped at once."""
    mark = tmp_path / "late"
    t0 = time.monotonic()
    with pytest.raises(KeyError), beside(_sleep_then_write, mark, fork=True):
        raise KeyError("the caller's own error")
    assert time.monotonic() - t0 < 10 and not mark.exists()


def test_without_fork_the_work_runs_in_the_caller_after_the_block() -> None:
    """fork=False: the same work, in this process, after the block."""
    order = []
    with beside(order.append, ("work", os.getpid()), fork=False) as forked:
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


def test_a_helper_imports_first_and_runs_the_work_sent_later(tmp_path: Path) -> None:
    """A Helper forked before its work is known imports its modules, then runs the pickled
    work with the arguments it was sent (here: which of the modules it had loaded)."""
    import sys

    mark = tmp_path / "modules"
    names = ["tabnanny", "mailbox"]  # modules this process has not loaded
    assert not any(n in sys.modules for n in names)
    with Helper(names, fork=True) as helper:
        time.sleep(0.05)
        with helper.beside(_modules_then_write, mark, names) as forked:
            pass
    assert forked and mark.read_text() == "tabnanny,mailbox"
    assert not any(n in sys.modules for n in names)  # imported there, not here


def test_a_helper_without_work_is_ended_and_reaped() -> None:
    """Closing a Helper that never got work kills its child at once and reaps it."""
    helper = Helper(fork=True)
    pid = helper._pid
    t0 = time.monotonic()
    helper.close()
    assert time.monotonic() - t0 < 5
    with pytest.raises(ChildProcessError):
        os.waitpid(pid, os.WNOHANG)  # reaped already: no such child


def test_a_helper_runs_one_piece_of_work() -> None:
    """A second piece of work is refused (the child is gone after the first)."""
    with Helper(fork=True) as helper:
        with helper.beside(os.getpid):
            pass
        with pytest.raises(RuntimeError, match="one piece of work"), helper.beside(os.getpid):
            pass


def test_a_failed_import_in_the_helper_is_reported_after_the_block(tmp_path: Path) -> None:
    """A module the child cannot import: the block still runs, then ChildFailed names it."""
    ran = []
    with Helper(["autovoyage_no_such_module"], fork=True) as helper:
        time.sleep(0.1)  # the child has failed and exited before the work is sent
        with pytest.raises(ChildFailed, match="autovoyage_no_such_module"):
            with helper.beside(_write_pid, tmp_path / "never"):
                ran.append(True)
    assert ran == [True] and not (tmp_path / "never").exists()


def _fork_then_signal(real_fork, where: str, pids: list):
    """os.fork that signals the child or the caller the instant it returns (where a signal
    lands in the worst moment)."""
    def fork() -> int:
        pid = real_fork()
        if pid:
            pids.append(pid)
        if pid == 0 and where == "child":
            os.kill(os.getpid(), signal.SIGINT)
            os.kill(os.getpid(), signal.SIGTERM)
        if pid and where == "caller":  # SIGINT only: SIGTERM would end the test run
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)  # where another thread takes it, its handler has time to run
        return pid
    return fork


def test_a_signal_at_the_fork_never_runs_the_callers_code_in_the_child(tmp_path, monkeypatch):
    """Signals landing in the child right after the fork are ignored there: the child does
    its work and nothing else (it never unwinds into the caller's code)."""
    pids: list = []
    monkeypatch.setattr(os, "fork", _fork_then_signal(os.fork, "child", pids))
    mark = tmp_path / "child"
    with Helper(fork=True) as helper, helper.beside(_write_pid, mark) as forked:
        pass
    assert forked and int(mark.read_text()) == pids[0]


@pytest.mark.parametrize("threads", [0, 1])
def test_a_signal_to_the_caller_at_the_fork_ends_the_helper_cleanly(monkeypatch, threads):
    """A signal held back across the fork is raised in the caller once the helper is set
    up, and its child is killed and reaped, not left behind; also where another thread
    (which blocks nothing) takes the signal for the caller."""
    stop = threading.Event()
    others = [threading.Thread(target=stop.wait) for _ in range(threads)]
    for t in others:
        t.start()
    pids: list = []
    monkeypatch.setattr(os, "fork", _fork_then_signal(os.fork, "caller", pids))
    try:
        with pytest.raises(KeyboardInterrupt):
            Helper(fork=True)
    finally:
        stop.set()
        for t in others:
            t.join()
    with pytest.raises(ChildProcessError):
        os.waitpid(pids[0], os.WNOHANG)  # reaped already: no such child


def test_a_second_helper_does_not_keep_the_first_ones_pipe_open(tmp_path) -> None:
    """Two helpers at once: the first runs its work and ends although the second child was
    forked while the first's pipe was open."""
    mark = tmp_path / "first"
    with Helper(fork=True) as first, Helper(fork=True) as second:
        t0 = time.monotonic()
        with first.beside(_write_pid, mark):
            pass
        assert time.monotonic() - t0 < 10 and mark.exists()
        assert second.forked


def test_a_failed_fork_runs_the_work_in_the_caller(monkeypatch) -> None:
    """No fork to be had (a process limit): the work runs here, after the block."""
    def no_fork() -> int:
        raise BlockingIOError(11, "Resource temporarily unavailable")

    monkeypatch.setattr(os, "fork", no_fork)
    order = []
    with Helper(fork=True) as helper, helper.beside(order.append, "work") as forked:
        order.append("block")
    assert not forked and not helper.forked and order == ["block", "work"]


def _disk_full(path: Path) -> None:
    raise OSError(28, "No space left on device", str(path))


def test_an_oserror_in_the_child_is_the_same_oserror_in_the_caller(tmp_path) -> None:
    """A full disk in the child is an OSError here, with its errno and file (the command
    line reports it in one line), not a ChildFailed traceback."""
    with pytest.raises(OSError) as info, beside(_disk_full, tmp_path / "map.png", fork=True):
        pass
    assert info.value.errno == 28 and info.value.filename == str(tmp_path / "map.png")
