"""Results folders: checked before work, swapped in whole, absent after a failure."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from autovoyage.errors import InputError
from autovoyage.outputs import MARKER, check_out, results_folder


def test_a_file_a_path_under_a_file_and_a_foreign_folder_are_refused(tmp_path):
    f = tmp_path / "f"
    f.write_text("x")
    with pytest.raises(InputError, match="is a file"):
        check_out(f)
    with pytest.raises(InputError, match="lies under .* which is a file"):
        check_out(f / "a" / "b")
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("keep me")
    with pytest.raises(InputError, match="notes.txt"):
        check_out(foreign, owned=("summary.json",))
    assert (foreign / "notes.txt").read_text() == "keep me"  # untouched


def test_a_folder_that_cannot_be_written_is_refused_before_work(tmp_path, monkeypatch):
    # os.access decides (root may write anywhere, so the refusal is staged through it)
    monkeypatch.setattr("autovoyage.outputs.os.access", lambda path, mode: False)
    with pytest.raises(InputError, match=f"the folder {tmp_path} cannot be written"):
        check_out(tmp_path / "out")


def test_success_replaces_the_folder_as_a_whole(tmp_path):
    out, owned = tmp_path / "out", ("a.txt", "stale.txt")
    with results_folder(out, "test", owned) as f:
        (f.path / "a.txt").write_text("1")
        (f.path / "stale.txt").write_text("old")
        assert not out.exists()  # nothing is visible before the end
    with results_folder(out, "test", owned) as f:
        (f.path / "a.txt").write_text("2")
        assert (out / "a.txt").read_text() == "1"  # the previous run stays until the swap
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "a.txt"]  # no stale file
    assert (out / "a.txt").read_text() == "2"
    assert json.loads((out / MARKER).read_text())["written_by"] == "autovoyage test"
    assert [p.name for p in tmp_path.iterdir()] == ["out"]  # no temporary folder left


@pytest.mark.parametrize("error", [InputError("bad"), KeyboardInterrupt()])
def test_a_failed_run_leaves_no_results_not_even_the_previous_ones(tmp_path, error):
    out = tmp_path / "out"
    with results_folder(out, "test", ("summary.json",)) as f:
        (f.path / "summary.json").write_text("{}")
    with pytest.raises(type(error)), results_folder(out, "test", ("summary.json",)) as f:
        (f.path / "summary.json").write_text('{"half": ')
        raise error
    assert list(tmp_path.iterdir()) == []


def test_a_signal_after_the_commit_keeps_the_results(tmp_path):
    out = tmp_path / "out"
    with pytest.raises(KeyboardInterrupt), results_folder(out, "test") as f:
        (f.path / "summary.json").write_text("{}")
        f.commit()
        raise KeyboardInterrupt
    assert (out / "summary.json").read_text() == "{}"


def test_the_temporary_folder_of_a_killed_run_is_removed_by_the_next(tmp_path):
    out = tmp_path / "out"
    dead = 2**22 + 12345  # above the kernel's pid_max default: no such process
    left = tmp_path / f".out.tmp-{dead}"
    left.mkdir()
    (left / "trajectory.csv").write_text("t,x\n0,")
    with results_folder(out, "test") as f:
        (f.path / "summary.json").write_text("{}")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_a_folder_of_an_earlier_run_without_the_marker_is_still_a_results_folder(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "summary.json").write_text("{}")
    (out / "map.png").write_bytes(b"")
    assert check_out(out, owned=("summary.json", "map.png")) == out


def test_a_cache_path_that_is_a_file_is_one_line_naming_autovoyage_cache(tmp_path):
    # a fresh process: this one may hold the generated libraries loaded already
    import os
    import subprocess
    import sys

    blocker = tmp_path / "cache"
    blocker.write_text("not a folder")
    scenario = Path(__file__).parents[1] / "scenarios" / "complete_fig9_7.toml"
    proc = subprocess.run(
        [sys.executable, "-m", "autovoyage.cli", "simulate", str(scenario), "--out",
         str(tmp_path / "out"), "--no-plots"],
        capture_output=True, text=True, env={**os.environ, "AUTOVOYAGE_CACHE": str(blocker)},
    )  # fmt: skip
    assert proc.returncode == 1 and proc.stderr.startswith("autovoyage: error: ")
    assert proc.stderr.count("\n") == 1 and "AUTOVOYAGE_CACHE" in proc.stderr
    assert not (tmp_path / "out").exists()


def test_files_a_user_put_into_a_results_folder_survive_every_run(tmp_path):
    out, owned = tmp_path / "out", ("summary.json",)
    with results_folder(out, "test", owned) as f:
        (f.path / "summary.json").write_text("{}")
    with results_folder(out, "test", owned) as f:
        (out / "during.txt").write_text("added while the run ran")
        (f.path / "summary.json").write_text('{"run": 2}')
    assert (out / "during.txt").read_text() == "added while the run ran"  # moved across
    assert (out / "summary.json").read_text() == '{"run": 2}'
    with pytest.raises(InputError, match="during.txt"):  # now a folder of other files too
        check_out(out, owned=owned)
    (out / "during.txt").unlink()
    with pytest.raises(KeyboardInterrupt), results_folder(out, "test", owned):
        (out / "late.txt").write_text("mine too")
        raise KeyboardInterrupt
    assert sorted(p.name for p in out.iterdir()) == ["late.txt"]  # the results gone, not it


@pytest.mark.parametrize("where", [".", "..", "sub/.."])
def test_the_current_folder_and_those_above_it_are_refused(where, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub").mkdir()
    with pytest.raises(InputError, match="current folder or one above it"):
        check_out(Path(where))


def test_the_temporary_folder_of_a_live_run_is_kept(tmp_path):
    import os

    out = tmp_path / "out"
    live = tmp_path / f".out.tmp-{os.getppid()}"  # the parent process: alive
    live.mkdir()
    with results_folder(out, "test") as f:
        (f.path / "a.txt").write_text("1")
    assert live.is_dir()


@pytest.mark.parametrize("name", ["a**b", "[x]", "*"])
def test_folder_names_with_glob_characters_are_folders_like_any_other(name, tmp_path):
    other = tmp_path / ".other.tmp-1"  # another folder's leftovers: a '*' must not match it
    other.mkdir()
    with results_folder(tmp_path / name, "test") as f:
        (f.path / "a.txt").write_text("1")
    assert (tmp_path / name / "a.txt").read_text() == "1" and other.is_dir()


@pytest.mark.parametrize("dangling", [False, True])
def test_a_link_as_the_results_folder_gets_the_results_where_it_points(tmp_path, dangling):
    """``--out LINK``: the results are written into the link's target (made when the link
    dangles), the link itself stays a link, and nothing is left beside it."""
    target, link = tmp_path / "target", tmp_path / "link"
    if not dangling:
        target.mkdir()
    link.symlink_to(target)
    for run in ("1", "2"):  # the second run replaces the first in the target
        with results_folder(link, "test", ("a.txt",)) as f:
            (f.path / "a.txt").write_text(run)
        assert link.is_symlink() and (target / "a.txt").read_text() == run
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link", "target"]


def test_a_link_to_itself_is_refused_in_one_line(tmp_path):
    loop = tmp_path / "loop"
    loop.symlink_to(loop)
    with pytest.raises(InputError, match=r"`--out` .*loop.*[Ss]ymlink loop|Too many levels"):
        check_out(loop)
