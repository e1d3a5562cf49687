"""The edge filter over the tiles that may hold an edge (lipscript.render.edges) gives the
frames of the filter over the whole rectangle of the drawn meshes: pixel for pixel on the
benchmark sentence (docs/render.md), all but a few faint pixels on a steep nod."""

from __future__ import annotations

import numpy as np
import pytest

from lipscript.render import Renderer
from lipscript.render.edges import MIN_PIXELS, _runs


def test_runs_cover_exactly_the_marked_tiles():
    rng = np.random.default_rng(7)
    marked = rng.random((9, 13)) < 0.4
    tile, size = 8, (100, 70)  # the last column and row of tiles are cut by the frame
    covered = np.zeros((size[1], size[0]), dtype=int)
    for x, y, width, height in _runs(marked, tile, size):
        covered[y:y + height, x:x + width] += 1
    expected = np.kron(marked, np.ones((tile, tile), dtype=int))[:size[1], :size[0]]
    np.testing.assert_array_equal(covered, expected)  # each marked pixel once, no other


def test_tiles_are_off_by_default(synthetic_face):
    # The masked filter over the whole rectangle costs less than the tiles' search at every
    # size (docs/render.md "The rasteriser's share"); the tiles stay for those who turn them on.
    face = synthetic_face
    with Renderer(face, size=(1280, 720)) as large, Renderer(face, size=(640, 480)) as small, \
            Renderer(face, size=(1280, 720), quality="draft") as draft:
        assert 1280 * 720 >= MIN_PIXELS > 640 * 480
        assert not large.edge_tiles and not small.edge_tiles and not draft.edge_tiles


@pytest.mark.slow
@pytest.mark.parametrize("view", ["front", "side", "three-quarter"])
def test_tiled_filter_gives_the_whole_rectangles_frames(face, view):
    """A still face and the head turned (nod, turn, tilt up to 8 deg, and 20 deg: beyond
    the turn the rest's candidates allow for), the eyes looking aside: the same pixels but
    for at most 0.05 % of them by at most 3 levels (a faint edge in the hair seen from
    above at 20 deg, a pixel under the chin); the tiles cover under half of the front frame."""
    from lipscript.motion.basis import PoseBasis

    rest = face.rest_positions()
    basis = PoseBasis(rest, np.zeros((1,) + rest.shape), ("still",))
    rigid = np.array([[0, 0, 0, 0, 0], [6, -8, 3, 5, -4], [-4, 7, -5, 0, 0], [20, 0, 0, 0, 0]],
                     dtype=float)
    frames = {}
    for tiles in (False, True):
        with Renderer(face, size=(480, 360), view=view) as renderer:
            renderer.edge_tiles = tiles
            renderer.use_basis(basis)
            frames[tiles] = [renderer.render_weights(np.zeros(1), rigid=row) for row in rigid]
            if tiles:
                share = sum(w * h for _, _, w, h in renderer.last_tile_rectangles) / (480 * 360)
    for whole, tiled in zip(frames[False], frames[True]):
        difference = np.abs(whole.astype(int) - tiled).max(axis=2)
        # A pinhole (a lone pixel of background through the skin: the head tilted -5 deg in
        # three-quarter view shows one in the forehead) is blurred grey by the whole
        # rectangle's filter and left black outside the tiles: a defect of the mesh, not of
        # the tiles; at most one is allowed and it must be that.
        holes = _pinholes(tiled) & (difference > 3)
        assert holes.sum() <= 1
        difference[holes] = 0
        assert difference.max() <= 3 and (difference > 0).mean() <= 5e-4
    if view == "front":
        assert share < 0.5


def _pinholes(frame: np.ndarray) -> np.ndarray:
    """(H, W) bool: pixels at least 60 levels darker than every one of their 8 neighbours."""
    grey = frame.astype(int).sum(axis=2) / 3
    padded = np.pad(grey, 1, mode="edge")
    height, width = grey.shape
    neighbours = [padded[1 + dy:1 + dy + height, 1 + dx:1 + dx + width]
                  for dy in (-1, 0, 1) for dx in (-1, 0, 1) if dy or dx]
    return grey + 60 <= np.min(neighbours, axis=0)
