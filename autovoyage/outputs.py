"""Results folders that are whole or absent: ``--out DIR`` checked first, swapped in last.

A command checks its folder before any work (:func:`check_out`: not a file, not under a
file, writable, and either new, empty or a results folder of an earlier run), then writes
every file into a temporary sibling folder and swaps it in as a whole when the run succeeds
(:func:`results_folder`). A reader sees the previous run's folder, for an instant none, then
the new one; never a mix. A run that fails or is killed leaves no results: the previous
run's are removed too, so that they cannot look current. A temporary folder left by a run
killed with SIGKILL is removed by the next run into the same place.
"""

from __future__ import annotations

import contextlib
import glob
import json
import math
import os
import shutil
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from autovoyage.errors import InputError

__all__ = ["MARKER", "ResultsFolder", "check_folder", "check_out", "json_safe", "results_folder"]

MARKER = ".autovoyage.json"
"""The file in every results folder that says which command wrote it."""

_TMP, _OLD = ".tmp-", ".old-"


def _pid_alive(pid: int) -> bool:
    if os.name == "nt":  # os.kill(pid, 0) would signal a console there: never assume dead
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process
        return True
    return True


def _siblings(out: Path) -> Iterator[tuple[Path, int]]:
    """Temporary and old folders of runs into ``out``: (path, pid)."""
    if not out.parent.is_dir():
        return
    for p in out.parent.glob(f".{glob.escape(out.name)}.*-*"):
        tag, _, pid = p.name[len(out.name) + 1 :].rpartition("-")  # ".tmp", "-", "123"
        if f"{tag}-" in (_TMP, _OLD) and pid.isdigit():
            yield p, int(pid)


def check_out(out: Path, option: str = "--out", owned: tuple[str, ...] = ()) -> Path:
    """Check that ``out`` can take a run's results; return it.

    Parameters
    ----------
    out : Path
        The results folder.
    option : str
        The argument's name in messages.
    owned : tuple of str
        File names a run of this command writes there: a folder holding only these (and the
        marker) is a results folder, whether or not the marker is there (runs before it).

    Returns
    -------
    Path
        ``out``, or where it points when it is a symbolic link (a dangling one included).

    Raises
    ------
    InputError
        ``out`` is a file, lies under a file, cannot be written, is the current folder or
        one above it, or is a folder holding files other than a run's (it is replaced as a
        whole).
    """
    try:
        return _check_out(Path(out), option, owned)
    except OSError as exc:  # a name too long, a folder that cannot be read, ...
        raise InputError(f"`{option}` {out}: {exc.strerror or exc}") from None
    except RuntimeError as exc:  # pathlib's "Symlink loop" (Python 3.11)
        raise InputError(f"`{option}` {out}: {exc}") from None


def check_folder(out: Path, option: str = "--out", *, writable_at: Path | None = None) -> Path:
    """Check that ``out`` is, or can become, a folder that can be written; return it.

    Parameters
    ----------
    out : Path
        The folder.
    option : str
        The argument's name in messages.
    writable_at : Path, optional
        Where writing must be allowed (default ``out``); the nearest existing folder above
        it is checked.

    Returns
    -------
    Path

    Raises
    ------
    InputError
        ``out`` is a file, lies under a file, or the folder it would be written in cannot be
        written; a name the file system refuses (too long).
    """
    try:
        out = Path(out)
        if out.exists() and not out.is_dir():
            raise InputError(f"`{option}` {out} is a file, not a folder")
        for above in (out, *out.parents):
            if above.exists():
                if not above.is_dir():
                    raise InputError(f"`{option}` {out} lies under {above}, which is a file")
                break
        at = Path(writable_at) if writable_at is not None else out
        writable = next(p for p in (at, *at.parents) if p.exists())
        if not os.access(writable, os.W_OK | os.X_OK):
            raise InputError(f"`{option}` {out}: the folder {writable} cannot be written")
    except OSError as exc:  # a name too long, a folder that cannot be read, ...
        raise InputError(f"`{option}` {out}: {exc.strerror or exc}") from None
    return out


def _check_out(out: Path, option: str, owned: tuple[str, ...]) -> Path:
    if out.is_symlink():  # the results go where the link points, and the link stays
        out = Path(os.path.realpath(out))
    resolved, here = out.resolve(), Path.cwd().resolve()
    if resolved == here or resolved in here.parents or not resolved.name:
        raise InputError(f"`{option}` {out} is the current folder or one above it; results "
                         "folders are replaced as a whole: give a folder of their own")  # fmt: skip
    check_folder(out, option, writable_at=out.parent)
    if out.is_dir():
        entries = {p.name for p in out.iterdir()}
        if not entries <= {MARKER, *owned}:
            others = ", ".join(sorted(entries - {MARKER, *owned})[:3])
            raise InputError(f"`{option}` {out} holds files of something else ({others}); "
                             "results folders are replaced as a whole: give a new or empty "
                             "folder")  # fmt: skip
    return out


class ResultsFolder:
    """A run's results on their way into ``out``: written into :attr:`path`, then committed.

    Parameters
    ----------
    out : Path
        The results folder (checked with :func:`check_out` first).
    command : str
        The command that writes it (recorded in the marker file).
    owned : tuple of str
        As in :func:`check_out`.

    Attributes
    ----------
    path : Path
        The temporary folder beside ``out`` to write into.
    """

    def __init__(self, out: Path, command: str, owned: tuple[str, ...] = ()) -> None:
        self.out, self.command, self.owned = check_out(out, owned=owned), command, owned
        try:
            self.out.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:  # os.access said yes (root), the file system says no
            raise InputError(f"`--out` {out}: cannot create {self.out.parent}: "
                             f"{exc.strerror or exc}") from None  # fmt: skip
        for p, pid in _siblings(self.out):  # left by a run that was killed outright
            if not _pid_alive(pid):
                shutil.rmtree(p, ignore_errors=True)
        self.path = self.out.parent / f".{self.out.name}{_TMP}{os.getpid()}"
        shutil.rmtree(self.path, ignore_errors=True)
        try:
            self.path.mkdir()
        except OSError as exc:
            raise InputError(f"`--out` {out}: cannot write beside it ({self.path.name}): "
                             f"{exc.strerror or exc}") from None  # fmt: skip
        self.committed = False

    def commit(self) -> None:
        """Swap the written folder in as ``out`` (the previous results go)."""
        marker = {"written_by": f"autovoyage {self.command}"}
        (self.path / MARKER).write_text(json.dumps(marker) + "\n")
        for p in _foreign(self.out, self.owned):  # put there by someone during the run: kept
            os.replace(p, self.path / p.name)
        _remove(self.out, self.owned)
        os.rename(self.path, self.out)
        self.committed = True

    def abandon(self) -> None:
        """Remove what was written, and the previous results (they would look current)."""
        if not self.committed:
            shutil.rmtree(self.path, ignore_errors=True)
            _remove(self.out, self.owned)


@contextlib.contextmanager
def results_folder(out: Path, command: str, owned: tuple[str, ...] = ()) -> Iterator[ResultsFolder]:
    """Check ``out``, yield a :class:`ResultsFolder`, commit it when the block ends.

    Parameters
    ----------
    out : Path
        The results folder.
    command : str
        The command that writes it.
    owned : tuple of str
        As in :func:`check_out`.

    Yields
    ------
    ResultsFolder
        Write into its ``path``; the block may ``commit()`` early (to swap before a
        signal held back is raised).

    Notes
    -----
    An exception (or interrupt) before the commit removes the temporary folder and the
    previous results in ``out``, then goes on; one after the commit leaves the results. Files
    that a run does not write are never removed. One run at a time per results folder.
    """
    folder = ResultsFolder(out, command, owned)
    try:
        yield folder
        if not folder.committed:
            folder.commit()
    except BaseException:
        folder.abandon()
        raise


def _foreign(out: Path, owned: tuple[str, ...]) -> list[Path]:
    """Entries of ``out`` that no run of the command writes (a user's files)."""
    if not out.is_dir():
        return []
    return [p for p in out.iterdir() if p.name not in {MARKER, *owned}]


def _remove(out: Path, owned: tuple[str, ...]) -> None:
    """Remove the results in ``out``, never a file a run did not write.

    A folder of results only is renamed first, so that it vanishes at once; one that also
    holds other files (put there during the run) loses the results' files and keeps the rest.
    """
    if not out.is_dir():
        return
    if _foreign(out, owned):
        for name in (MARKER, *owned):
            p = out / name
            if p.is_dir() and not p.is_symlink():
                shutil.rmtree(p, ignore_errors=True)
            else:
                p.unlink(missing_ok=True)
        return
    old = out.parent / f".{out.name}{_OLD}{os.getpid()}"
    shutil.rmtree(old, ignore_errors=True)
    os.rename(out, old)
    shutil.rmtree(old, ignore_errors=True)


def json_safe(value: object) -> object:
    """Return ``value`` with every non-finite float replaced by None (strict JSON).

    Parameters
    ----------
    value : object
        Nested dicts, lists and tuples of JSON-able values, numpy scalars included.

    Returns
    -------
    object
        The same structure; numpy scalars as Python numbers, NaN and infinities as None.
    """
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
