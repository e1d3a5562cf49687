"""Eyes that look like eyes: the iris's size and the opening it sits in, a sclera that reads
white in every view, and an iris that turns with the gaze (measured on rendered frames)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.ndimage import uniform_filter

from lipscript.errors import RenderError
from lipscript.face.lashes import lid_margins
from lipscript.face.parts import EYE_TURN_RADIUS, IRIS_DIAMETER, PUPIL
from lipscript.render import Renderer
from lipscript.render.camera import cameras, framed_sets, framing_points
from lipscript.render.scene import build_scene

SIZE = (1280, 720)
#: The frame size that draws the side view's eye as large as SIZE draws the front's (about
#: 40 px a cm): the side view frames the whole head, so at SIZE its eye is 0.64 as large.
SIDE_SIZE = (2000, 1125)
#: Relative luminance weights of linear sRGB (Rec. 709).
_Y = np.array([0.2126, 0.7152, 0.0722])


def _luminance(image: np.ndarray) -> np.ndarray:
    """(H, W) relative luminance (linear light, 0-1) of an (H, W, 3) uint8 sRGB image."""
    c = image.astype(float) / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4) @ _Y


def _tagged(face):
    """The face with its eyeballs' vertices pure green but for the cornea's apex (the pupil's
    front point, which the renderer finds them by; it draws the iris per pixel): pixels that
    change between a render of it and of the face are sclera."""
    parts = []
    for part in face.parts:
        if part.name.startswith("eye."):
            pupil = np.flatnonzero(np.abs(part.colors - PUPIL).max(axis=1) < 1e-9)
            colors = np.tile([0.0, 1.0, 0.0], (len(part.colors), 1))
            colors[pupil[np.argmax(part.vertices[pupil, 2])]] = PUPIL
            part = dataclasses.replace(part, colors=colors)
        parts.append(part)
    return dataclasses.replace(face, parts=tuple(parts))


def _renders(face, view: str, gazes=((0.0, 0.0),), size=SIZE) -> list:
    with Renderer(face, size=size, view=view) as renderer:
        return [renderer.render(face.rest_positions(), rigid=(0.0, 0.0, 0.0, yaw, pitch)).astype(int)
                for yaw, pitch in gazes]


def _sclera_mask(plain: np.ndarray, green: np.ndarray) -> tuple:
    """(all, core): pixels wholly sclera (the green tag shows unblended) and those of them
    whose 3 x 3 neighbourhood is too (no edges)."""
    sclera = (np.abs(plain - green).max(axis=2) > 40) & (green[..., 0] < 50) & (green[..., 1] > 90)
    core = sclera.copy()
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            core &= np.roll(np.roll(sclera, dy, 0), dx, 1)
    return sclera, core


def _projector(face, view: str, size=SIZE):
    """A function: (k, 3) face points, cm -> (k, 2) pixel (column, row from the top), framed
    as the renderer frames the view (the face's set in the front views, the head's in the
    side one)."""
    scene = build_scene(face)
    face_set, head_set = framed_sets(scene.rest_vertices, scene.blocks)
    (camera,) = cameras(view, size, framing_points(face_set), framing_points(head_set))
    x0, y0, w, h = camera.viewport

    def project(points):
        p = np.c_[np.atleast_2d(points), np.ones(len(np.atleast_2d(points)))] @ (
            camera.projection_matrix @ camera.view_matrix).T
        ndc = p[:, :2] / p[:, 3:]
        return np.column_stack([x0 + (0.5 * ndc[:, 0] + 0.5) * w, size[1] - (y0 + (0.5 * ndc[:, 1] + 0.5) * h)])
    return project


def _pole(face) -> np.ndarray:
    """(3,) the right eye's cornea apex: its pupil's front point."""
    eye = {part.name: part for part in face.parts}["eye.right"]
    pupil = np.abs(eye.colors - PUPIL).max(axis=1) < 1e-9
    return eye.vertices[pupil][np.argmax(eye.vertices[pupil, 2])]


def test_the_opening_and_the_lids_over_the_iris(face):
    """The opening is 8-11 mm high where the iris sits and about 2.7 cm wide; the drawn iris
    (IRIS_DIAMETER, 11.5-12 mm) has its top 1-2 mm under the upper lid and its foot at the
    lower lid's (within 0.5 mm)."""
    assert 1.15 <= IRIS_DIAMETER <= 1.2
    pole = _pole(face)
    upper, lower = lid_margins(face.skin, "right")
    v = face.vertices

    def height(nodes):
        order = np.argsort(v[nodes, 0])
        return float(np.interp(pole[0], v[nodes, 0][order], v[nodes, 1][order]))

    opening = height(upper) - height(lower)
    assert 0.8 <= opening <= 1.1, opening
    cover = pole[1] + 0.5 * IRIS_DIAMETER - height(upper)
    assert 0.1 <= cover <= 0.2, cover
    assert abs(pole[1] - 0.5 * IRIS_DIAMETER - height(lower)) <= 0.05


@pytest.mark.slow
def test_the_drawn_iris_is_its_size_and_turns_with_the_gaze(face):
    """Front view: across the pupil's row the iris measures IRIS_DIAMETER (to 0.3 mm; the
    width the sclera leaves, to a fraction of a pixel by the green tag's blend); looking 10
    deg toward +x, or down, the pupil moves 1.65 mm that way (to 0.2 mm); looking ahead
    again draws the first frame again."""
    project = _projector(face, "front")
    pole = _pole(face)
    (cx, cy), (ex, _) = project(np.array([pole, pole + (1.0, 0.0, 0.0)]))
    per_cm = ex - cx
    gazes = ((0.0, 0.0), (10.0, 0.0), (0.0, 10.0), (0.0, 0.0))
    plain = _renders(face, "front", gazes)
    (green,) = _renders(_tagged(face), "front")
    row = int(round(cy))
    full = np.abs(plain[0] - green).max(axis=2)[row].astype(float)
    # The segment between the nearest wholly-sclera pixels either side of the pupil.
    col = int(round(cx))
    left = col - np.argmax(full[col::-1] > 150)
    right = col + np.argmax(full[col:] > 150)
    share = np.clip(full[left:right + 1] / full[[left, right]].mean(), 0.0, 1.0)
    width = (1.0 - share).sum() / per_cm
    assert abs(width - IRIS_DIAMETER) < 0.03, width
    # The pupil (its colour lit: linear luminance ~0.001; the limbal ring's ~0.02, a lash's
    # blended pixel more) within 4.5 mm of where it looks ahead.
    reach = int(0.45 * per_cm)
    window = (slice(int(cy) - reach, int(cy) + reach), slice(int(cx) - reach, int(cx) + reach))

    def pupil_centre(image):
        dark = _luminance(image[window].astype(np.uint8)) < 0.004
        rows, cols = np.nonzero(dark)
        return np.array([cols.mean(), rows.mean()]) / per_cm

    ahead = pupil_centre(plain[0])
    # The pupil seen through the cornea (the entrance pupil) lies about 2.5 mm behind the
    # apex, so it moves (EYE_TURN_RADIUS - 0.25 cm) sin 10 deg = 1.65 mm (a real eye's, 3 mm
    # behind an apex 13.5 mm in front of the centre it turns about: 1.8 mm).
    shift = (EYE_TURN_RADIUS - 0.25) * np.sin(np.radians(10.0))
    np.testing.assert_allclose(pupil_centre(plain[1]) - ahead, (shift, 0.0), atol=0.02)
    np.testing.assert_allclose(pupil_centre(plain[2]) - ahead, (0.0, shift), atol=0.02)  # rows grow down
    np.testing.assert_array_equal(plain[3], plain[0])


@pytest.mark.slow
@pytest.mark.parametrize("view", ["front", "three-quarter", "side"])
def test_the_sclera_reads_white_without_streaks(face, view):
    """The sclera's pixels (those the green tag changes wholly): their mean relative
    luminance is >= 0.7 of the brightest skin's (its 95th percentile), their mean colour's
    saturation (max - min) / max <= 0.15, and they are even: luminance's coefficient of
    variation <= 0.3, and what is left of it past a 5 x 5 pixel box blur (streaks,
    glints) <= 0.06 of the mean (was 0.36-0.42 and 0.07-0.10 with a grey, mirror-like
    sclera, its luminance 0.4 of the skin's). Every view draws the eye at 39-43 px a cm (the
    side one in a larger frame), so the pixel counts and the blur's box mean the same."""
    size = SIDE_SIZE if view == "side" else SIZE
    pole = _pole(face)
    (_, top), (_, bottom) = _projector(face, view, size)(pole + np.array([(0.0, 0.5, 0.0), (0.0, -0.5, 0.0)]))
    assert 39.0 <= bottom - top <= 43.0, bottom - top
    (plain,) = _renders(face, view, size=size)
    (green,) = _renders(_tagged(face), view, size=size)
    sclera, core = _sclera_mask(plain, green)
    assert core.sum() > 500
    luminance = _luminance(plain.astype(np.uint8))
    background = np.all(plain == plain[0, 0], axis=2)
    changed = np.abs(plain - green).max(axis=2) > 0
    skin = ~background & ~changed
    y = luminance[core]
    assert y.mean() >= 0.7 * np.percentile(luminance[skin], 95)
    mean = plain[core].mean(axis=0)
    assert (mean.max() - mean.min()) / mean.max() <= 0.15, mean
    assert y.std() / y.mean() <= 0.3
    weight = uniform_filter(core.astype(float), 5)
    local = uniform_filter(np.where(core, luminance, 0.0), 5) / np.maximum(weight, 1e-9)
    assert (luminance - local)[core].std() / y.mean() <= 0.06


def test_a_bad_rigid_row_is_refused(synthetic_face):
    with Renderer(synthetic_face, size=(64, 48)) as renderer:
        with pytest.raises(RenderError, match=r"a frame's rigid values must be 5 finite numbers "
                                              r"\(head.pitch, head.yaw, head.roll, gaze.yaw, gaze.pitch\), "
                                              r"got \[0.0, 1.0\]"):
            renderer.set_rigid([0.0, 1.0])


def test_the_lid_margins_have_thickness_over_the_ball(face):
    """Each lid's margin strip starts on its margin nodes (just behind the skin's edge) and
    reaches MARGIN_WIDTH over the ball into the opening (0.7 mm below, 0.3 mm above, where
    the iris is), in front of the ball everywhere; every vertex moves with its margin node;
    the left strips mirror the right."""
    from lipscript.face.lashes import MARGIN_TUCK, MARGIN_WIDTH
    from lipscript.face.parts import eyeball_centre
    from lipscript.motion import blink

    parts = {part.name: part for part in face.parts}
    strip = parts["lids.right"]
    binding = strip.binding.tocsr()
    np.testing.assert_allclose(np.asarray(binding.sum(axis=1)).ravel(), 1.0)
    assert binding.getnnz(axis=1).max() == 1
    upper, lower = lid_margins(face.skin, "right")
    assert set(binding.indices) == set(upper) | set(lower)
    owner = face.vertices[binding.indices]
    centre = eyeball_centre(face.vertices[list(face.skin.chains["eye.right.rim"])])
    offset = strip.vertices - centre
    reach = np.linalg.norm(offset, axis=1)
    ball = blink._ball_radius(face, "right", centre, offset / reach[:, None], miss=0.0)
    assert (reach > ball).all()
    pole = _pole(face)
    spread = np.linalg.norm(strip.vertices - owner, axis=1)
    for lid, nodes in (("upper", upper), ("lower", lower)):
        mine = np.isin(binding.indices, nodes)
        middle = mine & (np.abs(owner[:, 0] - pole[0]) < 0.2)
        assert abs(spread[middle].max() - MARGIN_WIDTH[lid]) < 0.01
        assert spread[mine].min() == pytest.approx(MARGIN_TUCK, abs=1e-6)
    np.testing.assert_allclose(parts["lids.left"].vertices * (-1.0, 1.0, 1.0), strip.vertices, atol=1e-12)


@pytest.mark.slow
def test_a_sequence_in_flight_looks_where_each_frame_says(face):
    """render_weights_sequence with a rigid row per frame draws what render_weights draws
    frame by frame with the same rows (the eyeballs leave the static layer at the first new
    gaze, the frame before it already drawn); a new gaze changes the eyes only."""
    from lipscript.motion.basis import PoseBasis

    rest = face.rest_positions()
    basis = PoseBasis(rest, np.zeros((1,) + rest.shape), ("still",))
    weights = np.zeros((4, 1))
    rigid = np.zeros((4, 5))
    rigid[:, 3:] = [(0.0, 0.0), (8.0, 0.0), (8.0, 0.0), (-3.0, 6.0)]
    with Renderer(face, size=(320, 180)) as renderer:
        renderer.use_basis(basis)
        assert {"eye.left", "eye.right"} <= set(renderer.static_meshes)
        sequence = list(renderer.render_weights_sequence(weights, rigid))
        assert not {"eye.left", "eye.right"} & set(renderer.static_meshes)
        single = [renderer.render_weights(w, rigid=row) for w, row in zip(weights, rigid)]
    for a, b in zip(sequence, single):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(sequence[1], sequence[2])
    changed = np.abs(sequence[0].astype(int) - sequence[1].astype(int)).max(axis=2) > 0
    rows, cols = np.nonzero(changed)
    assert changed.sum() > 20 and np.ptp(rows) < 25  # the eyes' band, not the face
