"""The tongue body and the render-only parts: placement, bindings, an open mouth never shows
the background."""

from __future__ import annotations

import numpy as np
import pytest

from lipscript.face.parts import (CORNEA_RADIUS, EYEBALL_RADIUS, EYEBALL_SINK, CORNEA_DIAMETER, IRIS, IRIS_RIM, PUPIL,
                                  SCLERA, cornea_bulge, eyeball_centre)
from lipscript.face.quality import mesh_topology
from lipscript.face.tongue import TONGUE_LENGTH, TONGUE_WIDTH


def _inside_polygon(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Even-odd rule: (k,) bool, points (k, 2) inside the closed polygon (p, 2)."""
    x, y = points[:, 0][:, None], points[:, 1][:, None]
    x0, y0 = polygon[:, 0][None, :], polygon[:, 1][None, :]
    x1, y1 = np.roll(polygon[:, 0], -1)[None, :], np.roll(polygon[:, 1], -1)[None, :]
    crosses = ((y0 > y) != (y1 > y)) & (x < x0 + (y - y0) * (x1 - x0) / np.where(y1 == y0, 1e-300, y1 - y0))
    return crosses.sum(axis=1) % 2 == 1


def _covering(points: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """(k, t) bool: 2D point k lies in triangle t (corners (t, 3, 2))."""
    a, b, c = corners[:, 0][None], corners[:, 1][None], corners[:, 2][None]
    q = points[:, None, :]
    def side(u, v, w):
        return (v[..., 0] - u[..., 0]) * (w[..., 1] - u[..., 1]) - (v[..., 1] - u[..., 1]) * (w[..., 0] - u[..., 0])
    s1, s2, s3 = side(a, b, q), side(b, c, q), side(c, a, q)
    return ((s1 >= 0) & (s2 >= 0) & (s3 >= 0)) | ((s1 <= 0) & (s2 <= 0) & (s3 <= 0))


def _covered(points: np.ndarray, vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """(k,) bool: the front-view (x, y) points lie in some triangle's projection."""
    p = vertices[triangles][:, :, :2]
    a, b, c = p[:, 0][None], p[:, 1][None], p[:, 2][None]
    q = points[:, None, :]
    def side(u, v, w):
        return (v[..., 0] - u[..., 0]) * (w[..., 1] - u[..., 1]) - (v[..., 1] - u[..., 1]) * (w[..., 0] - u[..., 0])
    s1, s2, s3 = side(a, b, q), side(b, c, q), side(c, a, q)
    inside = ((s1 >= 0) & (s2 >= 0) & (s3 >= 0)) | ((s1 <= 0) & (s2 <= 0) & (s3 <= 0))
    return inside.any(axis=1)


def _ray_distance(origin: np.ndarray, directions: np.ndarray, vertices: np.ndarray, triangles: np.ndarray):
    """(k,) distance from ``origin`` along each unit direction (k, 3) to the farthest triangle
    it crosses (Moller-Trumbore): the outer surface of a closed part; -inf where it crosses
    none."""
    a, b, c = (vertices[triangles[:, i]] for i in range(3))
    e1, e2 = b - a, c - a
    p = np.cross(directions[:, None, :], e2[None])
    det = (p * e1[None]).sum(axis=-1)
    safe = np.where(np.abs(det) < 1e-12, 1.0, det)
    s = origin - a
    u = (p * s[None]).sum(axis=-1) / safe
    q = np.cross(s, e1)
    v = (directions[:, None, :] * q[None]).sum(axis=-1) / safe
    t = (q[None] * e2[None]).sum(axis=-1) / safe
    # (A small tolerance: a ray through a vertex or along an edge hits its triangles.)
    ok = (np.abs(det) > 1e-12) & (u >= -1e-9) & (v >= -1e-9) & (u + v <= 1 + 1e-9) & (t > 0)
    return np.where(ok, t, -np.inf).max(axis=1)


def test_parts_present_with_materials(face):
    materials = {part.name: part.material for part in face.parts}
    assert materials == {
        "eye.left": "eye", "eye.right": "eye",
        "teeth.upper": "teeth", "teeth.lower": "teeth", "gum.upper": "lip", "gum.lower": "lip",
        "mouth.cavity": "cavity", "head": "skin", "lashes.left": "lash", "lashes.right": "lash",
        "lids.left": "lip", "lids.right": "lip",
        "mouth.lining.upper": "cavity", "mouth.lining.lower": "cavity", "mouth.palate": "cavity",
        "ear.left": "skin", "ear.right": "skin", "hair": "hair",
    }
    for part in face.parts:
        assert part.vertices.shape[1] == 3 and part.colors.shape == part.vertices.shape
        assert part.triangles.max() < len(part.vertices)
        assert np.all((part.colors >= 0) & (part.colors <= 1))
        if part.binding is not None:
            assert part.binding.shape == (len(part.vertices), face.node_count)


def test_eyeballs_lie_under_the_lids_looking_forward(face):
    parts = {part.name: part for part in face.parts}
    for side in ("left", "right"):
        # Closed and outward-wound (so drawn with back-face culling), within the budget; the
        # back wall's rim has vertices of its own at the cap's rim (their normals differ).
        eye = parts[f"eye.{side}"]
        _, same = np.unique(np.round(eye.vertices, 9), axis=0, return_inverse=True)
        topology = mesh_topology(same.ravel()[eye.triangles], same.max() + 1)
        assert len(eye.triangles) <= 1200 and topology.degenerate_triangles == 0
        assert topology.boundary_loops == 0 and topology.non_manifold_edges == 0
        assert topology.inconsistent_edges == 0
    for side, sign in (("left", -1.0), ("right", 1.0)):
        eye = parts[f"eye.{side}"]
        rim = face.vertices[list(face.skin.chains[f"eye.{side}.rim"])]
        centre = eyeball_centre(rim)
        assert np.sign(centre[0]) == sign and eye.binding is None
        # Every lid margin node lies EYEBALL_SINK in front of the ball: no gap, no bulge.
        distance = np.linalg.norm(rim - centre, axis=1)
        hit = _ray_distance(centre, (rim - centre) / distance[:, None], eye.vertices, eye.triangles)
        # (The drawn facets are chords, a little inside the ball; a ring of the ball lies on
        # the margin, so the chords' sag is all there is, and the cap's tuck under the lids
        # just past it, CAP_TUCK over CAP_MARGIN.)
        gap = distance - hit
        assert gap.min() > 0.8 * EYEBALL_SINK and gap.max() < EYEBALL_SINK + 0.004
        # The iris's colours are CORNEA_DIAMETER across (the drawn iris lies inside: see
        # test_face_eyes.py), centred across the opening; the upper lid covers its top 1-2 mm
        # and the lower lid touches its bottom (to 0.5 mm).
        dark = np.array([IRIS, IRIS_RIM, PUPIL])
        iris = eye.vertices[(np.abs(eye.colors[:, None, :] - dark[None]).max(axis=2) < 1e-12).any(axis=1)]
        width = np.ptp(iris[np.abs(iris[:, 1] - centre[1]) < 0.1, 0])  # across its middle
        assert abs(width - CORNEA_DIAMETER) < 0.02
        middle = 0.5 * (iris[:, 0].min() + iris[:, 0].max())
        assert abs(middle - rim[:, 0].mean()) < 0.02
        upper_lid = rim[:, 1].max()
        assert 0.1 <= iris[:, 1].max() - upper_lid <= 0.2
        assert abs(iris[:, 1].min() - rim[:, 1].min()) < 0.05
        # The pupil looks ahead (the ball's front point is the pupil, on the cornea's apex) and
        # the sclera is off-white.
        ahead = np.argmin(np.linalg.norm(eye.vertices[:, :2] - centre[:2], axis=1))
        np.testing.assert_allclose(eye.vertices[ahead], centre + (0.0, 0.0, EYEBALL_RADIUS + float(cornea_bulge(0.0))))
        assert eye.colors[ahead].max() < 0.1
        assert SCLERA.min() > 0.85 and np.ptp(SCLERA) < 0.1
        # Looking straight in through the opening finds the ball, never beyond.
        inside = rim[:, :2].mean(axis=0) + 0.97 * (rim[:, :2] - rim[:, :2].mean(axis=0))
        assert _covered(inside, eye.vertices, eye.triangles).all()
        # The ball reaches no deeper than the mask's rim: it never shows behind the face (with
        # the outer corner set back 1.25 cm behind the cornea it reaches 0.96 cm short of it;
        # the head's band hides it in profile, tested below).
        assert eye.vertices[:, 2].min() > face.skin.vertices[:, 2].min() + 0.9
    np.testing.assert_allclose(parts["eye.left"].vertices * (-1.0, 1.0, 1.0), parts["eye.right"].vertices,
                               atol=1e-12)


def test_the_cornea_bulges_and_the_outer_eye_corner_lies_back_in_profile(face):
    """The cornea is a cap of CORNEA_RADIUS over the iris (0.28 cm in front of the limbus's
    plane), and in profile the lateral canthus lies 1.2-1.5 cm behind its apex (adults:
    1-1.5 cm; was 0.76 cm behind the iris's front with no cornea), the inner corner in front
    of the outer by the face's turn toward the ears."""
    parts = {part.name: part for part in face.parts}
    for side in ("left", "right"):
        eye = parts[f"eye.{side}"]
        centre = eyeball_centre(face.vertices[list(face.skin.chains[f"eye.{side}.rim"])])
        apex = eye.vertices[np.argmax(np.where(np.linalg.norm(eye.vertices[:, :2] - centre[:2], axis=1) < 0.01,
                                               eye.vertices[:, 2], -np.inf))]
        np.testing.assert_allclose(apex[:2], centre[:2], atol=1e-9)
        limbus2 = (0.5 * CORNEA_DIAMETER) ** 2
        limbus_plane = centre[2] + np.sqrt(EYEBALL_RADIUS**2 - limbus2)
        assert apex[2] - limbus_plane == pytest.approx(CORNEA_RADIUS - np.sqrt(CORNEA_RADIUS**2 - limbus2), abs=1e-9)
        # Clear of the lids (the lower half of the iris, 3 mm about the pupil; not the back
        # wall behind) the drawn vertices lie on the cornea's sphere.
        offset = eye.vertices - centre
        clear = (np.hypot(offset[:, 0], offset[:, 1]) < 0.3) & (offset[:, 1] < 0.05) & (offset[:, 2] > 1.5)
        cornea_centre = apex - (0.0, 0.0, CORNEA_RADIUS)
        assert clear.sum() > 20
        np.testing.assert_allclose(np.linalg.norm(eye.vertices[clear] - cornea_centre, axis=1), CORNEA_RADIUS,
                                   atol=1e-9)
        outer = face.vertices[face.landmarks[f"eye.{side}.outer"]]
        inner = face.vertices[face.landmarks[f"eye.{side}.inner"]]
        assert 1.2 <= apex[2] - outer[2] <= 1.5, apex[2] - outer[2]
        assert 1.4 <= inner[2] - outer[2] <= 1.8, inner[2] - outer[2]


def test_head_hides_the_inside_of_the_mask_in_profile(face):
    """Seen from the +X side, every tongue, cavity and eyeball vertex lies behind the skin or
    the head band (their (z, y) projection is covered by triangles standing out beyond it)."""
    parts = {part.name: part for part in face.parts}
    head = parts["head"]
    boundary = list(face.skin.chains["face.boundary"])
    # The head starts on the mask's rim (two strips a rim node, the second from the rim
    # edge's middle), follows it there (weights summing to 1) and runs round the head.
    from lipscript.face.head import STRIPS_PER_NODE

    first_ring = head.vertices[: STRIPS_PER_NODE * len(boundary)]
    np.testing.assert_array_equal(first_ring[::STRIPS_PER_NODE], face.skin.vertices[boundary])
    np.testing.assert_allclose(np.asarray(head.binding.sum(axis=1)).ravel()[: len(first_ring)], 1.0)
    assert head.vertices[:, 2].min() < face.skin.vertices[:, 2].min() - 12.0
    for name, vertices in (("tongue", face.tongue.vertices), ("mouth.cavity", parts["mouth.cavity"].vertices),
                           ("eye.right", parts["eye.right"].vertices)):
        covered = np.zeros(len(vertices), dtype=bool)
        for mesh_vertices, triangles in ((face.skin.vertices, face.skin.triangles), (head.vertices, head.triangles)):
            corners = mesh_vertices[triangles]
            inside = _covering(vertices[:, [2, 1]], corners[:, :, [2, 1]])
            covered |= (inside & (corners[:, :, 0].min(axis=1)[None, :] > vertices[:, 0][:, None])).any(axis=1)
        if name == "eye.right":
            # Through the eye opening the eyeball shows, as it should, and where it meets the
            # lid margins (within 1.5 mm) the lid is only just in front of it.
            rim = face.skin.vertices[list(face.skin.chains["eye.right.rim"])]
            covered |= _inside_polygon(vertices[:, [2, 1]], rim[:, [2, 1]])
            covered |= np.linalg.norm(vertices[:, None, :] - rim[None], axis=2).min(axis=1) < 0.15
        assert covered.all(), f"{name}: {np.count_nonzero(~covered)} vertices show behind the mask in profile"


def test_teeth_behind_the_lips_upper_fixed_lower_on_the_jaw(face):
    parts = {part.name: part for part in face.parts}
    upper, lower = parts["teeth.upper"], parts["teeth.lower"]
    lm = face.landmarks
    lips_z = min(face.vertices[lm["inner.0"], 2], face.vertices[lm["inner.11"], 2])
    assert upper.binding is None and parts["gum.upper"].binding is None
    assert upper.vertices[:, 2].max() < lips_z - 0.3
    assert lower.vertices[:, 2].max() < upper.vertices[:, 2].max()  # overjet
    # The lower teeth and gum follow the jaw's reference nodes (the tongue's clamped root),
    # with weights that reproduce any affine motion: a turn of the jaw moves them rigidly.
    for part in (lower, parts["gum.lower"]):
        binding = part.binding.toarray()
        np.testing.assert_allclose(binding.sum(axis=1), 1.0, atol=1e-9)
        assert set(np.flatnonzero(binding.any(axis=0))) <= set(face.jaw.reference.tolist())
        displacement = np.zeros((face.node_count, 3))
        rest = face.rest_positions()
        displacement[face.jaw.reference] = face.jaw.motion(rest[face.jaw.reference], 8.0)
        moved = part.vertices + part.binding @ displacement
        np.testing.assert_allclose(moved, part.vertices + face.jaw.motion(part.vertices, 8.0), atol=1e-9)


def test_cavity_hidden_at_rest_and_shows_through_an_opened_mouth(face):
    cavity = {part.name: part for part in face.parts}["mouth.cavity"]
    lm = face.landmarks
    # At rest the rim sits behind the skin node it follows.
    rim = cavity.binding[: cavity.binding.shape[0]].toarray()
    rows = np.flatnonzero(np.isclose(rim.max(axis=1), 1.0))
    nodes = rim[rows].argmax(axis=1)
    np.testing.assert_allclose(cavity.vertices[rows, 2], face.vertices[nodes, 2] - 0.3)
    # Open the mouth: the lower lip and chin down 1 cm (a jaw drop), the cavity follows.
    displacement = np.zeros((face.node_count, 3))
    v = face.vertices
    below = np.clip(-v[:, 1] / 0.6, 0.0, 1.0) * np.exp(-((v[:, 0] / 3.0) ** 2))
    lower_edge = np.array(face.skin.chains["lip.lower_inner"][1:-1])
    below[lower_edge] = 1.0 - (v[lower_edge, 0] / v[:, 0].max()) ** 2
    below[: face.skin.node_count][face.fixed[:, 1]] = 0.0
    displacement[: face.skin.node_count, 1] = -1.0 * below[: face.skin.node_count]
    moved = cavity.vertices + cavity.binding @ displacement
    opening = np.vstack([v[list(face.skin.chains["lip.upper_inner"])],
                         (v + displacement[: face.skin.node_count])[list(face.skin.chains["lip.lower_inner"])][::-1]])
    assert opening[:, 1].max() - opening[:, 1].min() > 0.9
    grid = np.stack(np.meshgrid(np.linspace(-2.2, 2.2, 45), np.linspace(-1.2, 0.1, 27)), axis=-1).reshape(-1, 2)
    inside = grid[_inside_polygon(grid, opening[:, :2])]
    assert len(inside) > 100
    assert _covered(inside, moved, cavity.triangles).all()
    # ... and lies behind the lips there, so what shows is the dark cavity (or teeth, tongue).
    seen = _inside_polygon(moved[:, :2], opening[:, :2])
    assert seen.sum() > 20
    assert moved[seen, 2].max() < min(v[lm["inner.0"], 2], v[lm["inner.11"], 2]) - 0.3


def test_tongue_body(face):
    tongue = face.tongue
    v = tongue.vertices
    assert set(tongue.landmarks) == {"tongue.tip", "tongue.blade", "tongue.dorsum", "tongue.back",
                                     "tongue.tip_side", "tongue.side"}
    # The two side landmarks lie off the midline, on the +x side.
    for name in ("tongue.tip_side", "tongue.side"):
        node = tongue.landmarks[name]
        assert v[node, 0] > 0.2 and tongue.mirror[node] != node
    assert set(tongue.chains) >= {"tongue.front", "tongue.rear"}
    assert set(tongue.regions) == {"tongue.front", "tongue.rear"}
    assert tongue.chains["tongue.front"][-1] == tongue.chains["tongue.rear"][0]
    assert np.ptp(v[:, 0]) == pytest.approx(TONGUE_WIDTH, abs=1e-9)
    assert np.ptp(v[:, 2]) == pytest.approx(TONGUE_LENGTH, abs=1e-9)
    np.testing.assert_array_equal(v[tongue.mirror], v * (-1.0, 1.0, 1.0))
    topology = mesh_topology(tongue.triangles, tongue.node_count)
    assert topology.non_manifold_edges == 0 and topology.inconsistent_edges == 0 and topology.boundary_loops == 1
    p = v[tongue.triangles]
    normals = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    assert np.mean(normals[:, 1] > 0) > 0.9  # the upper surface faces up
    # The tip lies just behind the lower incisors, inside the mouth, below the slit.
    lower = {part.name: part for part in face.parts}["teeth.lower"]
    tip = v[tongue.landmarks["tongue.tip"]]
    assert lower.vertices[:, 2].min() - 1.0 < tip[2] < lower.vertices[:, 2].max()
    assert tip[1] < face.vertices[face.landmarks["inner.11"], 1]
    young = {name: set(tongue.young[np.asarray(t)].tolist()) for name, t in tongue.regions.items()}
    assert young == {"tongue.front": {100.0}, "tongue.rear": {300.0}}
    assert not tongue.fixed[tongue.landmarks["tongue.tip"]].any()


def test_lashes_stand_out_from_the_lid_margins_and_move_with_them(face):
    """Each lash's root lies on its lid's margin and every lash vertex moves as its root's
    two margin nodes do (rows of the binding sum to 1); the upper lashes stand forward of
    the margin and curl up, the lower ones point down, none inside the ball; the left ones
    are the right ones' mirror image, bound to the mirror nodes."""
    from lipscript.face.lashes import LOWER_WIDTH_SHARE, ROOT_LIFT, ROOT_WIDTH, SEGMENTS, lid_margins
    from lipscript.motion import blink

    parts = {part.name: part for part in face.parts}
    for side in ("left", "right"):
        lashes = parts[f"lashes.{side}"]
        upper, lower = lid_margins(face.skin, side)
        binding = lashes.binding.tocsr()
        np.testing.assert_allclose(np.asarray(binding.sum(axis=1)).ravel(), 1.0)
        assert set(binding.indices) <= set(upper) | set(lower)
        # Each lash: 2 ribbons of 2 * SEGMENTS + 1 points; the first point of each is a root
        # side, half the lash's root width (ROOT_WIDTH; the lower ones LOWER_WIDTH_SHARE of
        # it) from the margin polyline between its two nodes, lifted ROOT_LIFT off it.
        per_lash = 2 * (2 * SEGMENTS + 1)
        assert len(lashes.vertices) % per_lash == 0
        roots = lashes.vertices[::per_lash]
        rows = binding[::per_lash]
        on_margin = rows @ face.rest_positions()  # the interpolated margin point of each root
        tips = lashes.vertices[2 * SEGMENTS::per_lash]
        centre = eyeball_centre(face.vertices[list(face.skin.chains[f"eye.{side}.rim"])])
        count_upper = np.isin(rows.indices, upper).reshape(-1, 2).all(axis=1)
        width = np.where(count_upper, ROOT_WIDTH, ROOT_WIDTH * LOWER_WIDTH_SHARE)
        assert np.abs(np.linalg.norm(roots - on_margin, axis=1) - np.hypot(0.5 * width, ROOT_LIFT)).max() < 1e-9
        # Upper lashes reach forward and end above their roots; lower ones end below.
        assert (tips[count_upper, 2] > roots[count_upper, 2] + 0.2).all()
        assert (tips[count_upper, 1] > roots[count_upper, 1]).mean() > 0.9
        assert (tips[~count_upper, 1] < roots[~count_upper, 1]).all()
        offset = lashes.vertices - centre
        reach = np.linalg.norm(offset, axis=1)
        ball = blink._ball_radius(face, side, centre, offset / reach[:, None], miss=0.0)
        assert (reach > ball).all()
    # A blink carries them: shut, every vertex of a lash has moved as its root's margin
    # point (the two margin nodes' displacements, interpolated), the lid's edge ~1 cm.
    closed = blink.blink_basis(face)[1]
    right = parts["lashes.right"]
    per_lash = 2 * (2 * SEGMENTS + 1)
    moved = (right.binding @ closed).reshape(-1, per_lash, 3)
    upper, _ = lid_margins(face.skin, "right")
    share = right.binding.tocsr()[::per_lash]
    np.testing.assert_allclose(moved, np.repeat((share @ closed)[:, None], per_lash, axis=1), atol=1e-12)
    assert np.linalg.norm(moved, axis=2).max() > 0.5
    left = parts["lashes.left"]
    np.testing.assert_allclose(left.vertices * (-1.0, 1.0, 1.0), right.vertices, atol=1e-12)
    mirror = np.r_[np.asarray(face.mirror), np.arange(face.skin.node_count, face.node_count)]
    assert (left.binding.tocsr()[:, mirror] != right.binding.tocsr()).nnz == 0
