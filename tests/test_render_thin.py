"""Thin strands: ribbons thinner than a pixel drawn with their coverage (docs/render.md
"Thin strands"): the ink they leave, steadiness as they move, depth, errors, both paths."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.sparse as sp

from lipscript.errors import RenderError
from lipscript.face.model import RenderPart
from lipscript.motion.basis import PoseBasis
from lipscript.render import Renderer
from lipscript.render.scene import build_scene

SIZE = (160, 120)
BACKGROUND = "#c8c8c8"
#: Strand width, cm: about a quarter of a pixel at SIZE (a pixel is ~0.16 cm there).
WIDTH = 0.04
STRAND_COLOR = (0.05, 0.04, 0.03)


def _strands(face, z=4.6, shift=0.0, count=9, segments=6, partner=True, slant=0.6):
    """``count`` straight ribbons, leaning ``slant`` cm over their 4 cm, over the synthetic face's forehead, in
    front of the skin (``z``, cm), moved ``shift`` cm along x; each ribbon is its left edge
    then its right edge (``segments`` + 1 points each), bound to the nearest skin node."""
    x = np.linspace(-3.5, 3.5, count)[:, None] + shift
    u = np.linspace(0.0, 1.0, segments + 1)[None]
    grid = x + 0.0 * u
    spine = np.stack([grid + slant * u, 2.5 + 4.0 * u + 0.0 * x, np.full_like(grid, z)], axis=-1)  # (c, s, 3)
    across = np.array([WIDTH / 2, 0.0, 0.0])
    vertices = np.concatenate([spine - across, spine + across], axis=1).reshape(-1, 3)
    per = 2 * (segments + 1)
    i = np.arange(segments)
    l, r = i, segments + 1 + i
    local = np.vstack([np.column_stack([l, r, r + 1]), np.column_stack([l, r + 1, l + 1])])
    triangles = (local[None] + per * np.arange(count)[:, None, None]).reshape(-1, 3)
    pair = np.r_[segments + 1 + np.arange(segments + 1), np.arange(segments + 1)]
    partners = (per * np.arange(count)[:, None] + pair[None]).ravel()
    rest = face.rest_positions()
    nearest = np.argmin(np.linalg.norm(rest[None, :, :2] - vertices[:, None, :2], axis=2), axis=1)
    binding = sp.csr_matrix((np.ones(len(vertices)), (np.arange(len(vertices)), nearest)),
                            shape=(len(vertices), face.node_count))
    part = RenderPart("strands", vertices, triangles, np.tile(STRAND_COLOR, (len(vertices), 1)),
                      "lash", binding, partner=partners if partner else None)
    return dataclasses.replace(face, parts=face.parts + (part,))


def _render(face, quality="draft", size=SIZE, view="front"):
    with Renderer(face, size=size, view=view, background=BACKGROUND, quality=quality) as r:
        return r.render(face.rest_positions()).astype(float)


def _reference(face, factor=8):
    width, height = SIZE
    big = _render(face, size=(width * factor, height * factor))
    return big.reshape(height, factor, width, factor, 3).mean(axis=(1, 3))


def _ink(image, bare):
    """How much the strands darken the frame: the sum over pixels and channels."""
    return float((bare - image).sum())


def _psnr(image, reference):
    return 10 * np.log10(255.0 ** 2 / np.mean((image - reference) ** 2))


@pytest.fixture(scope="module")
def bare(synthetic_face):
    return _render(synthetic_face)


def test_thin_strands_leave_the_ink_of_their_true_width(synthetic_face, bare):
    face = _strands(synthetic_face)
    reference = _reference(face)
    truth = _ink(reference, _reference(synthetic_face))
    assert truth > 0
    thin = _render(face)
    solid = _render(_strands(synthetic_face, partner=False))
    # Measured on llvmpipe: draft 0.995 of the reference's ink at 41.2 dB, drawn solid (a
    # pixel wherever the strand covers a pixel's centre) 30.9 dB; normal 0.995, 43.4 dB
    # (solid: 36.6 dB, the edge filter fading most of them: 0.38 of the ink); best 0.92,
    # 53.5 dB (4x multisampling of the drawn ribbon and its coverage: a little under).
    assert abs(_ink(thin, bare) / truth - 1.0) < 0.03
    assert _psnr(thin, reference) > _psnr(solid, reference) + 8.0
    for quality, tolerance, floor in (("normal", 0.03, 42.0), ("best", 0.12, 50.0)):
        image = _render(face, quality)
        assert abs(_ink(image, _render(synthetic_face, quality)) / truth - 1.0) < tolerance, quality
        assert _psnr(image, reference) > floor, quality


def test_thin_strands_keep_their_ink_as_they_move_by_fractions_of_a_pixel(synthetic_face, bare):
    shifts = np.linspace(0.0, 0.16, 9)  # about one pixel in steps of an eighth
    # Upright strands: drawn solid, each is a whole column of pixels or nothing.
    thin = [_ink(_render(_strands(synthetic_face, shift=s, slant=0.0)), bare) for s in shifts]
    solid = [_ink(_render(_strands(synthetic_face, shift=s, slant=0.0, partner=False)), bare)
             for s in shifts]
    spread = lambda values: (max(values) - min(values)) / np.mean(values)  # noqa: E731
    # Measured on llvmpipe: thin 1.1 %, solid 128 % (whole strands appear and vanish: the
    # shimmer of video).
    assert spread(thin) < 0.03, thin
    assert spread(solid) > 0.5, solid


def test_strands_behind_the_skin_change_no_pixel(synthetic_face):
    hidden = _strands(synthetic_face, z=-1.0)
    for quality in ("draft", "normal", "best"):
        assert np.array_equal(_render(hidden, quality), _render(synthetic_face, quality)), quality


def test_a_face_without_thin_parts_has_no_partners_and_strands_are_never_static(synthetic_face):
    assert build_scene(synthetic_face).partners is None
    face = _strands(synthetic_face)
    scene = build_scene(face)
    thin = [b for b in scene.blocks if b.thin]
    assert [b.name for b in thin] == ["strands"] and not thin[0].culled
    start = thin[0].vertices.start
    np.testing.assert_array_equal(scene.partners[:start], np.arange(start))
    np.testing.assert_array_equal(scene.partners[scene.partners], np.arange(scene.vertex_count))
    # Fixed to the skull, the strands still are not drawn into the static layer: whatever
    # moves behind them must show through.
    fixed = dataclasses.replace(face.parts[-1], binding=None)
    face = dataclasses.replace(face, parts=face.parts[:-1] + (fixed,))
    with Renderer(face, size=SIZE) as r:
        assert "strands" not in r.static_meshes and "eye.left" in r.static_meshes


def test_thin_strands_draw_alike_from_weights_positions_and_with_occlusion_tests(synthetic_face):
    face = _strands(synthetic_face)
    rest = face.rest_positions()
    rng = np.random.default_rng(5)
    columns = np.exp(-np.sum((rest - [0.0, 4.0, 4.0]) ** 2, axis=1) / 8.0)[None, :, None] \
        * rng.normal(0.0, 0.3, (2, 1, 3))
    basis = PoseBasis(rest, columns, ("a", "b"))
    weights = np.array([0.8, -0.5])
    for quality in ("draft", "normal"):
        with Renderer(face, size=SIZE, view="both", quality=quality) as r:
            by_positions = r.render(basis.positions(weights)[0])
            r.use_basis(basis)
            by_weights = r.render_weights(weights)
            r.occlusion_culling = True
            tested = r.render_weights(weights)
        with Renderer(face, size=SIZE, view="both", quality=quality) as again:
            again.use_basis(basis)
            repeated = again.render_weights(weights)
        difference = np.abs(by_positions.astype(int) - by_weights).max(axis=2)
        assert difference.max() <= 2 and (difference > 0).mean() < 0.002, quality
        np.testing.assert_array_equal(tested, by_weights)
        np.testing.assert_array_equal(repeated, by_weights)  # the same frame every run
        moved = np.abs(by_weights.astype(int) - _render(face, quality, view="both")).max()
        assert moved > 20


@pytest.mark.parametrize("partner, message", [
    (np.arange(4), "render part 'ribbon': partner must be (3,) integer vertex indices, got "
                   "int64 of shape (4,)"),
    (np.array([0.0, 1.0, 2.0]), "render part 'ribbon': partner must be (3,) integer vertex "
                                "indices, got float64 of shape (3,)"),
    (np.array([1, 0, 3]), "render part 'ribbon': partner of vertex 2 is 3, outside 0..2"),
    (np.array([1, 2, 0]), "render part 'ribbon': vertex 0's partner is 1, whose partner is 2: "
                          "partners must come in pairs"),
])
def test_bad_partners_name_the_part(synthetic_face, partner, message):
    part = RenderPart("ribbon", np.zeros((3, 3)), np.array([[0, 1, 2]]), np.zeros((3, 3)),
                      "lash", partner=partner)
    with pytest.raises(RenderError) as error:
        build_scene(dataclasses.replace(synthetic_face, parts=(part,)))
    assert str(error.value) == message
