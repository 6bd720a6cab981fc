"""`autovoyage tune` refuses bad arguments before any voyage runs: exit 1, one line, no traceback.

Each case goes through ``autovoyage.cli.main`` (as a user's command line does) and must give
exit status 1 and exactly one stderr line ``autovoyage: error: ...`` naming the argument and
echoing the bad value (issue 16); none may start the tuning (a tuner that ran would take
seconds and write files: the output folder stays absent or empty).
"""

import os

import pytest

from autovoyage.cli import main

SHORT = """\
[voyage]
start = [0.0, 0.0]
goal = [12.0, 4.0]
[planner]
global = false
cell = [2.0, 1.0]
[simulation]
duration = 60.0
"""


@pytest.fixture
def files(tmp_path):
    a = tmp_path / "a.toml"
    a.write_text(SHORT)
    b = tmp_path / "pid.toml"
    b.write_text(SHORT + '[control]\nlaw = "pid"\n')
    (tmp_path / "afile").write_text("x")
    return tmp_path


CASES = [  # (extra arguments, text the message must hold)
    (["--horizon", "-10"], "`--horizon` must be a positive, finite number of seconds, got -10"),
    (["--horizon", "nan"], "`--horizon` must be a positive, finite number of seconds, got nan"),
    (["--horizon", "inf"], "`--horizon` must be a positive, finite number of seconds, got inf"),
    (["--horizon", "0"], "`--horizon` must be a positive, finite number of seconds, got 0"),
    (["--maxiter", "0"], "`--maxiter` must be an iteration count >= 1, got 0"),
    (["--maxiter", "-5"], "`--maxiter` must be an iteration count >= 1, got -5"),
    (["--method", "gradient", "--horizon", "0.01"],
     "`--horizon` 0.01 s is shorter than two steps of the scenarios (dt = 0.02 s)"),
    (["--random-seed", "-1", "--random", "1"], "`--random-seed` must be a seed >= 0, got -1"),
    (["--random", "-2"], "`--random` must be a count from 0 to 10000, got -2"),
    (["--weights", "nan", "1", "1"], "`--weights` must be three finite numbers >= 0, got nan 1 1"),
    (["--weights", "1", "-1", "1"], "`--weights` must be three finite numbers >= 0, got 1 -1 1"),
    (["--weights", "1", "1", "inf"], "`--weights` must be three finite numbers >= 0, got 1 1 inf"),
    (["--weights", "0", "0", "0"], "`--weights` 0 0 0 make every cost 0"),
    (["--weights", "1e308", "1", "1"], "`--weights` must be at most 1e+12 each, got 1e+308 1 1"),
    (["{d}/pid.toml"], "`--law`: the scenarios' laws differ ({d}/a.toml: backstepping, "
                       "{d}/pid.toml: pid)"),
    (["--out", "{d}/afile"], "`--out` {d}/afile is a file, not a folder"),
    (["--out", "{d}/afile/sub/dir"], "`--out` {d}/afile/sub/dir lies under {d}/afile, which is "
                                     "a file"),
]  # fmt: skip


@pytest.mark.parametrize(("extra", "message"), CASES, ids=[" ".join(c[0]) for c in CASES])
def test_bad_argument_is_one_line_naming_it_and_nothing_runs(files, capsys, extra, message):
    d = str(files)
    extra = [e.format(d=d) for e in extra]
    out = [] if "--out" in extra else ["--out", f"{d}/out"]
    code = main(["tune", f"{d}/a.toml", *extra, *out])
    captured = capsys.readouterr()
    assert code == 1
    assert captured.err.startswith("autovoyage: error: ") and captured.err.count("\n") == 1
    assert message.format(d=d) in captured.err
    assert "Traceback" not in captured.err and captured.out == ""
    assert not (files / "out").exists() or not any((files / "out").iterdir())


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a read-only folder")
def test_read_only_out_folder_is_refused_before_tuning(files, capsys):
    ro = files / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        code = main(["tune", str(files / "a.toml"), "--out", str(ro / "tune")])
    finally:
        ro.chmod(0o755)
    err = capsys.readouterr().err
    assert code == 1 and err.count("\n") == 1
    assert f"`--out` {ro / 'tune'}: cannot write into the folder {ro}" in err


def test_an_unwritable_out_folder_is_refused_naming_it(files, capsys, monkeypatch):
    """Where the folder cannot be written (as a read-only one), one line names it, before
    any tuning (access() is faked: root may write into a read-only folder)."""
    real = os.access
    monkeypatch.setattr(os, "access", lambda p, mode, **kw: False if str(p) == str(files)
                        else real(p, mode, **kw))  # fmt: skip
    code = main(["tune", str(files / "a.toml"), "--out", str(files / "ro")])
    err = capsys.readouterr().err
    assert code == 1 and err.count("\n") == 1
    assert f"`--out` {files / 'ro'}: the folder {files} cannot be written" in err


def test_results_are_written_whole_and_an_earlier_folder_of_other_files_is_refused(files,
                                                                                   capsys):
    """The tuning's files are swapped in as one folder; a folder of other files is left
    alone (it would be replaced), in one line, before any tuning."""
    other = files / "other"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    code = main(["tune", str(files / "a.toml"), "--out", str(other), "--maxiter", "0"])
    assert code == 1  # argument checks come first
    code = main(["tune", str(files / "a.toml"), "--out", str(other), "--horizon", "1",
                 "--maxiter", "1", "--method", "nelder-mead"])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 1 and "holds files of something else (notes.txt)" in err
    assert (other / "notes.txt").read_text() == "mine"
    out = files / "tuned"
    assert main(["tune", str(files / "a.toml"), "--out", str(out), "--horizon", "1",
                 "--maxiter", "1", "--method", "nelder-mead"]) == 0  # fmt: skip
    assert {p.name for p in out.iterdir()} >= {"gains.toml", "tuning.json", "convergence.png"}
    assert not [p for p in files.iterdir() if p.name.startswith(".tuned.")]  # no temporaries


def test_tune_is_the_function_after_its_submodule_is_imported():
    """``autovoyage.tuning.tune`` (and ``autovoyage.tune``) stay the function once the
    submodule of that name has been imported (as the tune command and report.py import it)."""
    import subprocess
    import sys

    code = ("import autovoyage.tuning.report, autovoyage.tuning.tune\n"
            "from autovoyage.tuning import tune\n"
            "import autovoyage\n"
            "assert callable(tune) and tune.__name__ == 'tune', tune\n"
            "assert autovoyage.tune is tune, autovoyage.tune\n")  # fmt: skip
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
