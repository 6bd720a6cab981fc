"""generated/ is in sync with autovoyage/symbolic, and the check names what is stale."""

import json
import shutil

import casadi as ca
import pytest

from autovoyage import CodegenError, check_generated
from autovoyage.cli import main
from autovoyage.codegen.generate import MANIFEST, default_generated_dir
from autovoyage.codegen.targets import TARGETS


def test_committed_generated_c_is_in_sync():
    assert check_generated() == []


def test_cli_codegen_check_exits_zero_when_in_sync(capsys):
    assert main(["codegen", "--check"]) == 0
    assert "in sync" in capsys.readouterr().out


@pytest.fixture
def generated_copy(tmp_path):
    dst = tmp_path / "generated"
    shutil.copytree(default_generated_dir(), dst)
    return dst


def test_check_names_edited_missing_and_extra_files(generated_copy, capsys):
    (generated_copy / "csad_rk4.c").write_text("/* edited */\n")
    (generated_copy / "csad_rhs.h").unlink()
    (generated_copy / "old_function.c").write_text("int x;\n")
    assert check_generated(generated_copy) == ["csad_rhs.h", "csad_rk4.c", "old_function.c"]
    assert main(["codegen", "--check", "--out", str(generated_copy)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("autovoyage: error: 3 stale file(s)")
    assert "csad_rk4.c" in err and err.count("\n") == 1


def test_check_reports_other_casadi_version_instead_of_a_diff(generated_copy):
    manifest = json.loads((generated_copy / MANIFEST).read_text())
    manifest["casadi_version"] = "3.1.0"
    (generated_copy / MANIFEST).write_text(json.dumps(manifest))
    with pytest.raises(CodegenError, match=rf"CasADi 3\.1\.0 but CasADi {ca.__version__}"):
        check_generated(generated_copy)


def test_manifest_lists_every_target_with_io_shapes_and_hashes():
    manifest = json.loads((default_generated_dir() / MANIFEST).read_text())
    assert manifest["casadi_version"] == ca.__version__
    assert set(manifest["functions"]) == set(TARGETS)
    rollout = manifest["functions"]["csad_rollout"]
    assert [io["name"] for io in rollout["inputs"]] == ["x0", "U", "v_c", "dt"]
    assert rollout["outputs"][0]["shape"] == [6, 1000]
    assert set(rollout["files"]) == {"csad_rollout.c", "csad_rollout.h"}


def test_codegen_writes_into_out_folder_not_cwd(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["codegen", "--out", str(tmp_path / "gen")]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["gen"]
    assert check_generated(tmp_path / "gen") == []
