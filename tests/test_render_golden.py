"""The default face as rendered: golden frames, determinism, an open mouth that reads open.

Re-record the control images after an intended visual change with
``python -m pytest tests/test_render_golden.py --update-golden`` and look at them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from lipscript import golden
from lipscript.render import Renderer, render_face_png
from lipscript.images import encode_png

GOLDEN_DIR = Path(__file__).resolve().parent / "golden"
VIEWS = ("front", "side", "both", "three-quarter")


@pytest.fixture(scope="module")
def rest_frames(face):
    frames = {}
    for view in VIEWS:
        with Renderer(face, size=golden.GOLDEN_SIZE, view=view) as renderer:
            frames[f"rest.{view}"] = renderer.render(face.rest_positions())
    return frames


def test_rest_pose_matches_the_golden_frames(rest_frames, request, tmp_path):
    if request.config.getoption("--update-golden"):
        golden.update_frames(rest_frames, GOLDEN_DIR)
    results = golden.check_frames(rest_frames, GOLDEN_DIR, diff_dir=tmp_path)
    assert [r.name for r in results] == sorted(rest_frames)


def test_same_face_renders_byte_identical_pngs(face, rest_frames, tmp_path):
    first = render_face_png(face, tmp_path / "a.png", view="both", size=golden.GOLDEN_SIZE)
    second = render_face_png(face, tmp_path / "b.png", view="both", size=golden.GOLDEN_SIZE)
    assert first.read_bytes() == second.read_bytes()
    assert first.read_bytes() == encode_png(rest_frames["rest.both"])


def _window(renderer, point, half=2):
    """Pixel window (rows, cols) around the projection of ``point`` (cm)."""
    camera = renderer._cameras[0]
    clip = camera.projection_matrix @ camera.view_matrix @ np.append(point, 1.0)
    ndc = clip[:2] / clip[3]
    width, height = renderer.size
    col = int(round((ndc[0] + 1) / 2 * width))
    row = int(round(height - 1 - (ndc[1] + 1) / 2 * height))
    return slice(row - half, row + half + 1), slice(col - half, col + half + 1)


def _opened(face, drop_cm):
    """The rest pose with the lower lip and everything below the mouth dropped rigidly."""
    skin = face.skin
    upper = np.unique(skin.triangles[skin.regions["lip.upper"]])
    lower = np.zeros(face.node_count, bool)
    lower[np.unique(skin.triangles[skin.regions["lip.lower"]])] = True
    lower[: skin.node_count] |= skin.vertices[:, 1] < -1.2
    lower[skin.node_count:] = True  # the tongue, whose root the lower teeth ride
    lower[upper] = False  # the mouth corners stay
    pose = face.rest_positions()
    pose[lower, 1] -= drop_cm
    return pose


def test_an_open_mouth_reads_as_open(face):
    rest = face.rest_positions()
    opened = _opened(face, 1.0)
    inner_top, inner_bottom = face.landmarks["inner.0"], face.landmarks["inner.11"]
    with Renderer(face, size=(320, 240), view="front") as renderer:
        closed_image = renderer.render(rest).astype(float)
        open_image = renderer.render(opened).astype(float)
        lower_lip = _window(renderer, rest[face.landmarks["outer.10"]] * [1, 0.5, 1])
        gap = _window(renderer, (opened[inner_top] + opened[inner_bottom]) / 2)
    closed_luma = closed_image[gap].mean()
    open_luma = open_image[gap].mean()
    assert closed_luma > 100  # the lips, together
    assert open_luma < 0.5 * closed_luma  # the dark mouth cavity (and tongue) between them
    lip = closed_image[lower_lip].mean(axis=(0, 1))
    assert lip[0] - lip[2] > 40  # lips are red
