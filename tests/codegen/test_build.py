"""Compiling generated C: strict warnings, content-hashed library names, clear errors."""

import shutil

import pytest

from autovoyage import CodegenError
from autovoyage.codegen.build import CFLAGS, build_library
from autovoyage.codegen.generate import default_generated_dir
from autovoyage.codegen.targets import TARGETS

pytestmark = pytest.mark.needs_cc


@pytest.mark.parametrize("name", sorted(TARGETS))
def test_every_target_compiles_with_strict_warnings_as_errors(name, tmp_path, monkeypatch):
    monkeypatch.setenv("AUTOVOYAGE_CACHE", str(tmp_path))
    lib = build_library(name)
    assert lib.parent == tmp_path and lib.name.startswith(f"autovoyage_{name}-")
    assert {"-Wall", "-Wextra", "-pedantic", "-Werror", "-O3", "-fPIC", "-shared"} <= set(CFLAGS)


def test_library_name_changes_with_source(tmp_path, monkeypatch):
    monkeypatch.setenv("AUTOVOYAGE_CACHE", str(tmp_path / "cache"))
    gen = tmp_path / "gen"
    shutil.copytree(default_generated_dir(), gen)
    first = build_library("csad_thrust_force", gen)
    assert build_library("csad_thrust_force", gen) == first  # cached, not rebuilt
    src = gen / "csad_thrust_force.c"
    src.write_text(src.read_text() + "\n/* changed */\n")
    second = build_library("csad_thrust_force", gen)
    assert second != first and first.exists() and second.exists()


def test_compile_error_names_file_and_first_error(tmp_path, monkeypatch):
    monkeypatch.setenv("AUTOVOYAGE_CACHE", str(tmp_path / "cache"))
    (tmp_path / "broken.c").write_text("int f(void) { return undeclared; }\n")
    with pytest.raises(CodegenError, match=r"compiling broken\.c failed: .*undeclared"):
        build_library("broken", tmp_path)


def test_missing_source_says_to_run_codegen(tmp_path):
    with pytest.raises(CodegenError, match=r"does not exist; run `autovoyage codegen`"):
        build_library("csad_rk4", tmp_path)
