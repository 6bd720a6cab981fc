"""Input files are read only when they are regular files of a sane size: never a hang."""

from __future__ import annotations

import os

import pytest

from autovoyage import inputs
from autovoyage.cli import main
from autovoyage.errors import InputError


@pytest.mark.parametrize("kind", ["fifo", "device", "folder"])
def test_a_file_that_is_not_regular_is_refused_at_once(kind, tmp_path, capsys):
    path = {"fifo": tmp_path / "pipe", "device": "/dev/zero", "folder": tmp_path}[kind]
    if kind == "fifo":
        os.mkfifo(path)  # reading it would block for ever
    with pytest.raises(InputError, match="cannot read scenario .*(not a regular file|folder)"):
        inputs.read_text(path, "scenario")
    for argv in (["simulate", str(path)], ["plan", str(path), "--start", "0,0", "--goal", "1,1"],
                 ["simulate", "scenarios/head_on_fig9_6.toml", "--gains", str(path)]):  # fmt: skip
        assert main([*argv, "--out", str(tmp_path / "out")]) == 1
        err = capsys.readouterr().err
        assert err.startswith("autovoyage: error: ") and err.count("\n") == 1


def test_a_file_over_the_size_limit_is_refused_before_it_is_read(tmp_path, monkeypatch):
    monkeypatch.setattr(inputs, "MAX_INPUT_BYTES", 100)
    big = tmp_path / "big.toml"
    big.write_text("# " + "x" * 200 + "\n")
    with pytest.raises(InputError, match="at most 0 MB|input files are read whole"):
        inputs.read_text(big, "scenario")
