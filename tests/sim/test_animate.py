"""write_animation: a GIF with the frames asked for, the landscape's geometry, its errors."""

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from PIL import Image

from autovoyage.errors import InputError
from autovoyage.planning.binn import LocalPlanner
from autovoyage.sim.animate import landscape_record, write_animation
from autovoyage.sim.scenario import MovingObstacleSpec


def _result(n=400, dt=0.5, landscapes=None):
    t = np.arange(n) * dt
    eta = np.stack([0.1 * t, 0.5 * np.sin(t / 50), 0 * t])
    spec = MovingObstacleSpec(start=(30.0, 3.0), heading=np.pi, speed=0.1)
    moving = np.stack([30 - 0.1 * t, 3 + 0 * t], axis=-1)[None]
    r = SimpleNamespace(t=t, eta=eta, moving=moving, route=np.array([[0.0, 0.0], [20.0, 0.0]]),
                        scenario=SimpleNamespace(moving_obstacles=(spec,)))
    if landscapes is not None:
        r.landscapes = landscapes
    return r


@pytest.mark.parametrize(("n", "max_frames", "frames"), [(400, 7, 7), (5, 60, 5)])
def test_gif_has_the_decimated_number_of_frames(tmp_path, n, max_frames, frames):
    out = tmp_path / "voyage.gif"
    assert write_animation(_result(n), out, max_frames=max_frames) == frames
    with Image.open(out) as im:  # a valid GIF, read back
        assert im.format == "GIF"
        assert im.n_frames == frames


def test_landscape_record_covers_the_cells_and_marks_obstacles(tmp_path):
    local = LocalPlanner(np.zeros(2), np.array([12.0, 4.0]), cell=(2.0, 1.0), width=8.0,
                         extension=2.0)
    t, corners, z = landscape_record(local, 12.5)
    n_a, n_l = local.grid.shape
    assert t == 12.5 and corners.shape == (n_a + 1, n_l + 1, 2) and z.shape == (n_a, n_l)
    boxes = local.grid.cell_boxes()
    for i, j in ((0, 0), (n_a - 1, n_l - 1), (n_a // 2, 1)):  # each cell is its corners' quad
        quad = corners[i : i + 2, j : j + 2].reshape(4, 2)
        assert np.allclose(sorted(map(tuple, quad.round(9))),
                           sorted(set(boxes[i, j].exterior.coords[:-1])), atol=1e-9)  # fmt: skip
    assert np.all(np.isfinite(z[~local.obstacle]))
    # a landscape in the result is drawn: the animation still has its frames
    out = tmp_path / "with_landscape.gif"
    assert write_animation(_result(landscapes=[(0.0, corners, z)]), out, max_frames=4) == 4
    with Image.open(out) as im:
        assert im.n_frames == 4


def test_bad_arguments_are_input_errors(tmp_path, monkeypatch):
    r = _result(10)
    with pytest.raises(InputError, match=r"\.gif or \.mp4"):
        write_animation(r, tmp_path / "a.png")
    with pytest.raises(InputError, match="does not exist"):
        write_animation(r, tmp_path / "missing" / "a.gif")
    with pytest.raises(InputError, match="fps"):
        write_animation(r, tmp_path / "a.gif", fps=0)
    with pytest.raises(InputError, match="max_frames"):
        write_animation(r, tmp_path / "a.gif", max_frames=0)
    from matplotlib import animation

    monkeypatch.setattr(animation.FFMpegWriter, "isAvailable", classmethod(lambda cls: False))
    with pytest.raises(InputError, match="ffmpeg"):
        write_animation(r, tmp_path / "a.mp4")


def test_a_short_voyage_animates(tmp_path):
    from dataclasses import replace

    from autovoyage.colregs.generator import base_scenario
    from autovoyage.sim.voyage import simulate_voyage

    scn = replace(base_scenario(duration=40.0), moving_obstacles=(
        MovingObstacleSpec(start=(20.0, 1.0), heading=np.pi, speed=0.1),))
    r = simulate_voyage(scn, progress=False)
    out = tmp_path / "voyage.gif"
    assert write_animation(r, out, max_frames=6) == 6
    with Image.open(out) as im:
        assert im.n_frames == 6


def test_mp4_without_ffmpeg_is_refused_before_the_voyage(tmp_path, monkeypatch, capsys):
    """``simulate --animate mp4`` on a machine without ffmpeg: one line, exit 1, before any
    voyage runs (the results folder is never made)."""
    from matplotlib import animation

    from autovoyage.cli import main
    from autovoyage.sim import voyage

    monkeypatch.setattr(animation.FFMpegWriter, "isAvailable", classmethod(lambda cls: False))
    ran = []
    monkeypatch.setattr(voyage, "simulate_voyage", lambda *a, **k: ran.append(1))
    out = tmp_path / "out"
    scenario = Path(__file__).resolve().parents[2] / "scenarios" / "head_on_fig9_6.toml"
    assert main(["simulate", str(scenario), "--out", str(out), "--animate", "mp4"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "ffmpeg" in err[0] and not ran and not out.exists()
