"""The mouth as drawn: no tooth shows behind lips that are closed or a hair apart, in any
view; an open mouth shows a lit inside (palate, throat, lining), not a black hole.

Teeth are found by an identification pass (:class:`lipscript.render.masks.PartPixels`:
the frame drawn with the crowns in two marker colours), never by guessing from RGB."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from lipscript.measure import aperture
from lipscript.render import Renderer
from lipscript.render.masks import PartPixels, marked_face, part_pixel_count

VIEWS = ("front", "side", "three-quarter")
SIZES = ((640, 480), (1280, 720))
#: Lips no further apart than this (the front view's largest gap, cm) hide every tooth.
SEALED = 0.03


def _hairline_gap(face, gap: float) -> np.ndarray:
    """Rest positions with the lower lip (and the skin below it, fading out 1.5 cm down)
    moved down ``gap`` cm: lips a hair apart, as in a pause of speech."""
    rest = face.rest_positions()
    skin = rest[: face.skin.node_count]
    below = (skin[:, 1] < 0.0) & (np.abs(skin[:, 0]) < 3.2)
    share = np.clip(1.0 + skin[:, 1] / 1.5, 0.0, 1.0) * below
    positions = rest.copy()
    positions[: face.skin.node_count, 1] -= gap * share
    return positions


def _closed_poses(face, solved) -> dict:
    poses = {"rest": face.rest_positions(), "gap 0.3 mm": _hairline_gap(face, SEALED - 0.005)}
    for state in (None, "start"):  # "end" is the release, open
        poses[f"PP.{state}"] = solved.positions("PP", state)
    return poses


@pytest.mark.slow
def test_the_identification_pass_finds_a_part_and_nothing_else(face):
    # A marked face keeps every other part's colours; the pass finds teeth in an open mouth.
    marked = marked_face(face, ("teeth.",), np.array([0.0, 1.0, 0.0]))
    for part, original in zip(marked.parts, face.parts):
        if part.name.startswith("teeth."):
            assert np.all(part.colors == (0.0, 1.0, 0.0))
        else:
            assert part.colors is original.colors
    opened = face.rest_positions().copy()
    opened[: face.skin.node_count, 1] -= 0.6 * (face.rest_positions()[: face.skin.node_count, 1] < 0.0)
    assert part_pixel_count(face, opened, size=(320, 240), view="front") > 50


def test_teeth_hidden_behind_closed_lips_front(face, solved):
    """The quick check: rest, the p/b/m closure and lips 0.3 mm apart (the rest slit's
    0.05 mm and 0.25 mm more), front view, 640x480."""
    with PartPixels(face, ("teeth.",), size=(640, 480), view="front") as find:
        for name, positions in _closed_poses(face, solved).items():
            assert aperture(face, positions).height <= SEALED + 1e-9, name
            assert int(find(positions).sum()) == 0, name


@pytest.mark.slow
@pytest.mark.parametrize("view", VIEWS)
@pytest.mark.parametrize("size", SIZES)
def test_teeth_hidden_behind_closed_lips_every_view(face, solved, view, size):
    with PartPixels(face, ("teeth.",), size=size, view=view) as find:
        for name, positions in _closed_poses(face, solved).items():
            assert int(find(positions).sum()) == 0, (name, view, size)


@pytest.mark.slow
def test_teeth_hidden_in_every_closed_frame_of_a_sentence(face):
    """Every frame of the hello sample whose lips are at most 0.3 mm apart (its pauses and
    its /m/) shows no tooth, front and three-quarter view at 640x480."""
    from lipscript.compiler import prepare, read_script

    prepared = prepare(read_script(Path(__file__).resolve().parent.parent / "samples" / "hello.lips"))
    motion = prepared.motion
    rest, columns = motion.basis.rest, np.asarray(motion.basis.columns)
    positions = rest[None] + np.tensordot(motion.weights, columns, axes=1)
    closed = [p for p in positions if aperture(face, p).height <= SEALED]
    assert len(closed) > 20
    for view in ("front", "three-quarter"):
        with PartPixels(face, ("teeth.",), size=(640, 480), view=view) as find:
            assert [int(find(p).sum()) for p in closed] == [0] * len(closed), view


@pytest.mark.slow
def test_an_open_mouth_has_a_lit_inside(face, solved):
    """In /a/ at 1280x720, front: at most 15 % of the inside's pixels (the cavity, palate
    and lip linings, ``mouth.*``) are darker than RGB 20,20,20 (all three channels below)."""
    positions = solved.positions("aa")
    with Renderer(face, size=(1280, 720), view="front") as renderer:
        frame = renderer.render(positions)
    with PartPixels(face, ("mouth.",), size=(1280, 720), view="front") as find:
        inside = find(positions)
    assert inside.sum() > 2000
    dark = (frame[inside] < 20).all(axis=1)
    assert dark.mean() <= 0.15, dark.mean()
    # ... and it is the mouth's red, not a grey: red above green and blue on average.
    mean = frame[inside].astype(float).mean(axis=0)
    assert mean[0] > 1.5 * mean[1] and mean[0] > 1.5 * mean[2], mean


@pytest.mark.slow
def test_the_palate_and_throat_show_in_an_open_mouth(face, solved):
    positions = solved.positions("aa")
    with PartPixels(face, ("mouth.palate",), size=(640, 480), view="front") as find:
        assert int(find(positions).sum()) > 30  # the soft palate and uvula above the tongue


def test_the_lip_linings_follow_their_edges_and_reach_the_gums(face):
    """Each lining starts on its lip's inner edge and moves with it there; it bulges
    LINING_OVERLAP past the edge toward the other lip; its far side stays in front of its
    arch, on the skull (upper) or riding the jaw (lower)."""
    from lipscript.face.mouth import LINING_OVERLAP

    parts = {part.name: part for part in face.parts}
    rest = face.rest_positions()
    for side, chain, sign in (("upper", "lip.upper_inner", 1.0), ("lower", "lip.lower_inner", -1.0)):
        lining = parts[f"mouth.lining.{side}"]
        nodes = np.asarray(face.skin.chains[chain])
        count = len(nodes)
        np.testing.assert_allclose(lining.vertices[:count], face.vertices[nodes])
        binding = lining.binding.toarray()
        np.testing.assert_allclose(binding[np.arange(count), nodes], 1.0)
        if side == "lower":  # the upper lining's rest is the skull's (no column)
            np.testing.assert_allclose(binding.sum(axis=1), 1.0, atol=1e-9)
        bulge = sign * (lining.vertices[:, 1].reshape(-1, count) - face.vertices[nodes, 1]).min(axis=1)
        assert np.isclose(bulge.min(), -LINING_OVERLAP)
        # The far row: behind the edge, and bound to the skull (upper) or the jaw (lower).
        far = slice(len(lining.vertices) - count, None)
        assert (lining.vertices[far, 2] < face.vertices[nodes, 2] - 0.05).all()
        moved = np.zeros_like(rest)
        moved[face.jaw.reference] = face.jaw.motion(rest[face.jaw.reference], 8.0)
        shift = lining.binding[far] @ moved
        if side == "upper":
            assert np.abs(shift).max() == 0.0
        else:
            np.testing.assert_allclose(shift, face.jaw.motion(lining.vertices[far], 8.0), atol=1e-9)


def test_the_palate_lies_behind_the_upper_incisors_and_above_the_occlusal_plane(face):
    parts = {part.name: part for part in face.parts}
    palate, upper = parts["mouth.palate"], parts["teeth.upper"]
    assert palate.binding is None
    labial = upper.vertices[:, 2].max()
    assert palate.vertices[:, 2].max() < labial - 1.1  # behind the incisors' necks, under the gum
    occlusal = upper.vertices[:, 1].min()
    hard = palate.vertices[palate.vertices[:, 2] > palate.vertices[:, 2].min() + 1.0]
    assert hard[:, 1].min() > occlusal + 0.5
    assert palate.vertices[:, 1].max() - occlusal > 1.4  # the vault
