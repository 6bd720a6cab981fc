"""Tiny voyages for the sweep tests: 3 m on a small map, 60 s at most (about 0.2 s each)."""

from pathlib import Path

import pytest

BASE = """\
[map]
boundary = [[-5.0, -5.0], [-5.0, 5.0], [15.0, 5.0], [15.0, -5.0]]
obstacles = [[[10.0, -1.0], [10.0, 1.0], [12.0, 1.0], [12.0, -1.0]]]
[voyage]
start = [0.0, 0.0]
goal = [3.0, 0.0]
[planner]
cell = [1.0, 1.0]
[[moving_obstacles]]
start = [14.0, 4.0]
heading = 3.14159
speed = 0.05
[simulation]
duration = 60
"""


@pytest.fixture
def base(tmp_path: Path) -> Path:
    path = tmp_path / "base.toml"
    path.write_text(BASE)
    return path


@pytest.fixture(scope="module")
def base_folder(tmp_path_factory) -> Path:
    """A folder with the base scenario, shared by a module (hypothesis tests reuse it)."""
    path = tmp_path_factory.mktemp("sweep")
    (path / "base.toml").write_text(BASE)
    return path


@pytest.fixture
def write_sweep(tmp_path: Path, base: Path):
    """Write a sweep file over the base (its [sweep] header added) and return its path."""

    def write(body: str, name: str = "sweep.toml") -> Path:
        path = tmp_path / name
        path.write_text(f'[sweep]\nscenario = "{base.name}"\n{body}')
        return path

    return write


@pytest.fixture(scope="session")
def client():
    """A LocalCluster of 2 worker processes (one thread each) and its client, for the session."""
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address="127.0.0.1:0")  # fmt: skip
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()
