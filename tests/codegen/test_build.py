"""Compiling generated C: strict warnings, content-hashed library names, clear errors.

One representative target, the smallest, is compiled into a fresh cache here. Every target is
compiled under the same flags where it is loaded (tests/codegen/test_generated_matches_sx.py,
tests/sim), into the user's cache, whenever its C has changed.
"""

import re
import shutil

import pytest

from autovoyage import CodegenError
from autovoyage.codegen import build
from autovoyage.codegen.build import CFLAGS, build_library
from autovoyage.codegen.generate import default_generated_dir
from autovoyage.codegen.targets import TARGETS

pytestmark = pytest.mark.needs_cc

SMALLEST = min(sorted(TARGETS), key=lambda n: (default_generated_dir() / f"{n}.c").stat().st_size)


def test_a_target_compiles_into_the_cache_under_a_content_hashed_name(tmp_path, monkeypatch):
    monkeypatch.setenv("AUTOVOYAGE_CACHE", str(tmp_path))
    lib = build_library(SMALLEST)
    assert lib.parent == tmp_path and lib.is_file()
    assert re.fullmatch(rf"autovoyage_{SMALLEST}-[0-9a-f]{{16}}\.so", lib.name), lib.name
    assert {"-Wall", "-Wextra", "-pedantic", "-Werror", "-O2", "-fPIC", "-shared"} <= set(CFLAGS)


@pytest.mark.parametrize(
    ("source", "warning"),
    [
        ("int f(void) { int unused; return 0; }\n", "unused variable"),  # -Wall
        ("int f(int a, unsigned b) { return a < b; }\n", "comparison of integer"),  # -Wextra
        ("int f(void) { return 0; };\n", "ISO C does not allow extra"),  # -pedantic
    ],
)
def test_warnings_are_errors(source, warning, tmp_path, monkeypatch):
    monkeypatch.setenv("AUTOVOYAGE_CACHE", str(tmp_path / "cache"))
    (tmp_path / "warns.c").write_text(source)
    with pytest.raises(CodegenError, match=rf"compiling warns\.c failed: .*{warning}"):
        build_library("warns", tmp_path)


def test_library_is_cached_and_rebuilt_when_the_source_changes(tmp_path, monkeypatch):
    monkeypatch.setenv("AUTOVOYAGE_CACHE", str(tmp_path / "cache"))
    gen = tmp_path / "gen"
    gen.mkdir()
    src = gen / f"{SMALLEST}.c"
    shutil.copy(default_generated_dir() / src.name, src)
    first = build_library(SMALLEST, gen)
    with monkeypatch.context() as m:  # cached: a second call compiles nothing
        m.setattr(build.subprocess, "run", lambda *a, **k: pytest.fail("compiled again"))
        assert build_library(SMALLEST, gen) == first
    src.write_text(src.read_text() + "\n/* changed */\n")
    second = build_library(SMALLEST, gen)
    assert second != first and first.exists() and second.exists()


def test_daqp_calls_link_casadis_static_daqp():
    flags = build._solver_flags(b"#include <daqp/api.h>\n")
    assert flags[0].startswith("-I") and flags[1].endswith("libdaqpstat.a")
    assert build._solver_flags(b"int f(void);\n") == []


def test_compile_error_names_file_and_first_error(tmp_path, monkeypatch):
    monkeypatch.setenv("AUTOVOYAGE_CACHE", str(tmp_path / "cache"))
    (tmp_path / "broken.c").write_text("int f(void) { return undeclared; }\n")
    with pytest.raises(CodegenError, match=r"compiling broken\.c failed: .*undeclared"):
        build_library("broken", tmp_path)


def test_missing_source_says_to_run_codegen(tmp_path):
    with pytest.raises(CodegenError, match=r"does not exist; run `autovoyage codegen`"):
        build_library("csad_rk4", tmp_path)


def test_a_truncated_library_in_the_cache_is_rebuilt(tmp_path, monkeypatch):
    monkeypatch.setenv("AUTOVOYAGE_CACHE", str(tmp_path))
    lib = build_library(SMALLEST)
    good = lib.read_bytes()
    lib.write_bytes(good[: len(good) // 3])  # a crash or a full disk mid-copy
    again = build_library(SMALLEST)
    assert again == lib and again.read_bytes() == good


def test_a_library_without_its_checksum_is_rebuilt(tmp_path, monkeypatch):
    monkeypatch.setenv("AUTOVOYAGE_CACHE", str(tmp_path))
    lib = build_library(SMALLEST)
    stamp = lib.with_name(lib.name + ".sha256")
    stamp.unlink()
    lib.write_bytes(b"not a library")
    assert build_library(SMALLEST).read_bytes() != b"not a library" and stamp.is_file()


def test_a_cache_that_is_a_file_is_a_one_line_error_naming_the_variable(tmp_path, monkeypatch):
    cache = tmp_path / "cache"
    cache.write_text("a file, not a folder")
    monkeypatch.setenv("AUTOVOYAGE_CACHE", str(cache))
    with pytest.raises(CodegenError, match=r"library cache .*cache cannot be written.*"
                                           r"AUTOVOYAGE_CACHE") as info:  # fmt: skip
        build_library(SMALLEST)
    assert "\n" not in str(info.value)


def test_temporary_files_of_dead_builds_are_removed_and_none_are_left(tmp_path, monkeypatch):
    monkeypatch.setenv("AUTOVOYAGE_CACHE", str(tmp_path))
    tmp_path.mkdir(exist_ok=True)
    orphan = tmp_path / f"{build._TMP_PREFIX}999999999-abc.so"  # no such process
    orphan.write_bytes(b"half a library")
    build_library(SMALLEST)
    assert not orphan.exists()
    assert not list(tmp_path.glob(f"{build._TMP_PREFIX}*"))  # the build's own are gone too


def test_a_failed_compile_leaves_no_temporary_file(tmp_path, monkeypatch):
    monkeypatch.setenv("AUTOVOYAGE_CACHE", str(tmp_path / "cache"))
    (tmp_path / "broken.c").write_text("int f(void) { return }\n")
    with pytest.raises(CodegenError, match="compiling broken.c failed"):
        build_library("broken", tmp_path)
    assert not list((tmp_path / "cache").glob(f"{build._TMP_PREFIX}*"))


def test_sigterm_during_a_build_kills_the_compiler_and_leaves_no_temporary_file(tmp_path):
    import os
    import signal
    import subprocess
    import sys
    import time

    env = dict(os.environ, AUTOVOYAGE_CACHE=str(tmp_path))
    size = {n: (default_generated_dir() / f"{n}.c").stat().st_size for n in TARGETS}
    largest = max(sorted(size), key=size.get)
    code = f"from autovoyage.codegen.build import build_library; build_library({largest!r})"
    proc = subprocess.Popen([sys.executable, "-c", code], env=env)
    deadline = time.monotonic() + 60
    while not list(tmp_path.glob(f"{build._TMP_PREFIX}*")) and time.monotonic() < deadline:
        time.sleep(0.05)
    scratch = list(tmp_path.glob(f"{build._TMP_PREFIX}*"))
    assert scratch, "the build never started"
    time.sleep(0.5)  # the compiler is running
    assert subprocess.run(["pgrep", "-f", scratch[0].name], capture_output=True).returncode == 0
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=30) in (-signal.SIGTERM, 128 + signal.SIGTERM)
    time.sleep(0.2)
    left = subprocess.run(["pgrep", "-f", scratch[0].name], capture_output=True, text=True)
    assert left.stdout.strip() == "", "a compiler outlived the build"
    assert not list(tmp_path.glob(f"{build._TMP_PREFIX}*")) and not list(tmp_path.glob("*.so"))
