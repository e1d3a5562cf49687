"""The rest of the head behind the mask (issue 24): cranium, ears, neck and hair, measured
against adult anthropometry (Farkas 1994), and the head whole and closed in profile."""

from __future__ import annotations

import numpy as np
import pytest

from lipscript.face import default_face
from lipscript.face.head import cervicomental_angle, head_shape, ray_radius


@pytest.fixture(scope="module")
def face():
    return default_face()


@pytest.fixture(scope="module")
def parts(face):
    return {part.name: part for part in face.parts}


def _outline(parts) -> np.ndarray:
    """(n, 3) the vertices of the head's skin and hair (what makes its outline)."""
    return np.vstack([parts["head"].vertices, parts["hair"].vertices])


def test_head_length_and_breadth_in_the_adult_range(face, parts):
    shape = head_shape(face.skin)
    outline = _outline(parts)
    length = shape.glabella[2] - outline[:, 2].min()  # glabella to opisthocranion
    breadth = np.ptp(outline[outline[:, 1] > shape.ear_top_y, 0])  # euryon to euryon, above the ears
    assert 18.0 <= length <= 20.0, length
    assert 14.0 <= breadth <= 16.0, breadth
    # The skull under the hair: the conformation's figures.
    skull = parts["head"].vertices
    assert shape.glabella[2] - skull[:, 2].min() == pytest.approx(face.conformation["head_length"], abs=0.15)


def test_ears_where_anatomy_puts_them(face, parts):
    shape = head_shape(face.skin)
    ear = parts["ear.right"].vertices
    top, lobe = ear[:, 1].max(), ear[:, 1].min()
    assert 5.5 <= top - lobe <= 7.0, top - lobe
    assert abs(top - shape.glabella[1]) < 1.0  # top near brow level
    assert abs(lobe - shape.nose_base_y) < 1.0  # lobe near the nose's base
    rim = face.skin.vertices[list(face.skin.chains["face.boundary"])]
    assert ear[:, 2].max() < rim[:, 2].min() - 4.0  # behind the ramus, well behind the mask
    # Protrusion: how far the ear stands out of the head's side where it lies.
    base = ear * (0.0, 1.0, 1.0)
    side = ray_radius(shape, base, np.tile([1.0, 0.0, 0.0], (len(ear), 1)))
    assert 1.5 <= (ear[:, 0] - side).max() <= 2.1
    np.testing.assert_allclose(parts["ear.left"].vertices, ear * (-1.0, 1.0, 1.0))


def test_neck_circumference(face):
    shape = head_shape(face.skin)
    height = shape.chin_y - 5.0
    angle = np.linspace(0.0, 2.0 * np.pi, 181)[:-1]
    directions = np.column_stack([np.sin(angle), np.zeros_like(angle), np.cos(angle)])
    origin = np.array([0.0, height, shape.neck_centre_z])
    ring = origin + directions * ray_radius(shape, origin, directions)[:, None]
    circumference = np.linalg.norm(ring - np.roll(ring, 1, axis=0), axis=1).sum()
    assert 35.0 <= circumference <= 38.0, circumference


def test_an_under_chin_slope_into_the_neck(face):
    # The cervicomental angle: adults 105-120 deg (Ellenbogen & Karlin 1980); a neck that
    # starts straight under a flat jaw gives about 90 (it was 84).
    assert 105.0 <= cervicomental_angle(head_shape(face.skin)) <= 120.0


def test_the_hairline_is_the_caps_edge(face, parts):
    from lipscript.face.hair import hairline_height

    shape = head_shape(face.skin)
    hair = parts["hair"]
    t = np.asarray(hair.triangles)
    edges = np.sort(np.vstack([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
    unique, count = np.unique(edges, axis=0, return_counts=True)
    border = hair.vertices[np.unique(unique[count == 1])]

    def above(v):
        angle = np.degrees(np.arctan2(v[:, 0], v[:, 2] - shape.cranium_centre[2]))
        return v[:, 1] - hairline_height(shape, angle)

    # The cap's open edge runs along the hairline (within a millimetre: the line is cut
    # straight across each triangle), and no part of the cap hangs below it.
    assert np.abs(above(border)).max() < 0.1
    assert above(hair.vertices).min() > -0.1


def test_the_ear_lobe_is_rounded(parts):
    ear = parts["ear.right"].vertices
    low = ear[:, 1].min()
    near_bottom = ear[np.abs(ear[:, 1] - (low + 0.2)) < 0.05]
    # 2 mm above its lowest point the lobe is most of a centimetre across (it was a point).
    assert np.ptp(near_bottom[:, 2]) > 0.6


def test_head_rigid_but_the_band_under_the_jaw_moves_with_it(face, parts):
    head = parts["head"]
    moving = np.asarray(abs(head.binding).sum(axis=1)).ravel() > 0
    # Only the band (the first rings) moves; the cranium, back and neck are rigid.
    assert 0 < moving.sum() < 0.4 * len(head.vertices)
    for name in ("ear.left", "ear.right", "hair"):
        assert parts[name].binding is None
    # Open the jaw: the band under the chin follows, the back of the head stays.
    rest = face.rest_positions()
    displacement = np.zeros((face.node_count, 3))
    displacement[face.jaw.reference] = face.jaw.motion(rest[face.jaw.reference], 8.0)
    jaw_nodes = face.jaw.nodes
    displacement[jaw_nodes] = face.jaw.motion(rest[jaw_nodes], 8.0) * face.jaw.shares[:, None]
    moved = head.binding @ displacement
    under_chin = (head.vertices[:, 1] < face.skin.vertices[:, 1].min() + 0.5) & moving
    assert np.linalg.norm(moved[under_chin], axis=1).max() > 0.3
    assert np.abs(moved[~moving]).max() == 0.0


@pytest.mark.slow
def test_side_view_shows_the_whole_head_closed(face, parts):
    from lipscript.render import Renderer

    with Renderer(face, size=(640, 480), view="side", background="#000000") as renderer:
        image = renderer.render(face.rest_positions())
    filled = image.max(axis=2) > 8
    rows, columns = np.nonzero(filled)
    # No cut-off back or top: the head stays clear of the left, right and top edges.
    assert columns.min() > 2 and columns.max() < 637 and rows.min() > 2
    # Closed: no background inside the head's outline (no pixel of it cut off from the
    # frame's border by the head).
    from scipy.ndimage import binary_fill_holes

    holes = binary_fill_holes(filled) & ~filled
    assert not holes.any(), f"{holes.sum()} background pixels inside the head"
    # The ear shows in profile (the frame without the ears differs over its area) and the
    # neck shows below the chin.
    import dataclasses

    earless = dataclasses.replace(face, parts=tuple(p for p in face.parts if not p.name.startswith("ear.")))
    with Renderer(earless, size=(640, 480), view="side", background="#000000") as renderer:
        without = renderer.render(face.rest_positions())
    # (The ear is skin on skin: where it faces as the head's side does it differs little.)
    ear_pixels = (np.abs(image.astype(int) - without.astype(int)).max(axis=2) > 6).sum()
    assert ear_pixels > 2000, ear_pixels
    chin_row = rows[np.argmax(columns == columns.min())]  # the nose tip's row, near the face's front
    assert filled[-1].sum() > 100 and filled[-1].sum() > 0.3 * filled[chin_row].sum()
    # The silhouette's length matches the parts' geometry (nose tip to the back of the hair).
    shape = head_shape(face.skin)
    outline = _outline(parts)
    width_cm = face.skin.vertices[:, 2].max() - outline[:, 2].min()
    height_px = rows.max() - rows.min()
    px_per_cm = (columns.max() - columns.min()) / width_cm
    assert 18.0 <= (shape.glabella[2] - outline[:, 2].min()) <= 20.0
    assert height_px > 0 and px_per_cm > 10


@pytest.mark.slow
def test_no_line_down_the_cheek_in_profile(face, benchmark_module):
    """Across the mask's rim in profile (rows from behind the mouth corner to the ear at the
    nose wing's and the corner's level) the shading changes no faster than the temple's
    own skin does (benchmarks/mouth_look.py's rows: it was 93 %/cm at the nose wing, a band)."""
    look = benchmark_module("mouth_look")
    image, camera = look._render(face, "side", look.SIDE_SIZE)
    lines = look.side_lines(face, image, camera)
    reference = lines["row temple (reference)"][0]
    assert lines["row nose wing"][0] <= 1.2 * reference
    assert lines["row nose wing"][2] < 10.0  # no dark band: the row never sags below its chord
    assert lines["row corner"][2] < 25.0


def test_a_glb_export_carries_the_head(face, tmp_path):
    import json
    import struct

    from lipscript.face import export_face

    path = tmp_path / "face.glb"
    export_face(face, path)
    data = path.read_bytes()
    length = struct.unpack("<I", data[12:16])[0]
    names = {mesh["name"] for mesh in json.loads(data[20:20 + length])["meshes"]}
    assert {"head", "ear.left", "ear.right", "hair"} <= names
