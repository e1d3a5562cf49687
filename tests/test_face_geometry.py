"""The default face's skin: symmetry, topology, slit, quality, grading, landmarks, regions."""

from __future__ import annotations

import numpy as np
import pytest

from lipscript.face import default_face, mesh_quality
from lipscript.face.quality import boundary_loops, mesh_topology

RESOLUTIONS = ("coarse", "default", "fine")


@pytest.fixture(scope="module", params=RESOLUTIONS)
def face(request):
    return default_face(request.param)


def _normals(vertices, triangles):
    p = vertices[triangles]
    return np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])


def test_node_counts_per_resolution():
    counts = {r: default_face(r).skin.node_count for r in RESOLUTIONS}
    assert 500 <= counts["coarse"] <= 1500
    assert 2500 <= counts["default"] <= 6000
    assert counts["fine"] > 2 * counts["default"]


def test_exact_mirror_symmetry(face):
    v, mirror = face.vertices, face.mirror
    n = face.skin.node_count
    np.testing.assert_array_equal(mirror[mirror], np.arange(n))
    np.testing.assert_array_equal(v[mirror], v * (-1.0, 1.0, 1.0))
    midline = mirror == np.arange(n)
    np.testing.assert_array_equal(v[midline, 0], 0.0)
    assert np.all(v[~midline, 0] != 0.0)
    # The mirrored triangles (winding reversed) are exactly the triangle set.
    key = lambda row: tuple(np.roll(row, -int(np.argmin(row))).tolist())
    index = {key(row): i for i, row in enumerate(face.triangles)}
    image = np.array([index[key(row)] for row in mirror[face.triangles][:, [0, 2, 1]]])
    np.testing.assert_array_equal(np.sort(image), np.arange(len(face.triangles)))
    np.testing.assert_array_equal(face.young[image], face.young)
    np.testing.assert_array_equal(face.fixed[mirror], face.fixed)
    np.testing.assert_array_equal(face.skin.colors[mirror], face.skin.colors)


def test_manifold_oriented_with_four_boundary_loops(face):
    topology = mesh_topology(face.triangles, face.skin.node_count)
    assert topology.non_manifold_edges == 0
    assert topology.inconsistent_edges == 0
    assert topology.unused_nodes == 0
    assert topology.degenerate_triangles == 0
    loops = {frozenset(loop) for loop in boundary_loops(face.triangles)}
    chains = face.skin.chains
    slit = frozenset(chains["lip.upper_inner"]) | frozenset(chains["lip.lower_inner"])
    expected = {frozenset(chains["face.boundary"]), slit, frozenset(chains["eye.left.rim"]),
                frozenset(chains["eye.right.rim"])}
    assert loops == expected


def test_outward_orientation(face):
    # Outward = away from the head's axis (a vertical line 7.8 cm behind the face).
    normals = _normals(face.vertices, face.triangles)
    centre = face.vertices[face.triangles].mean(axis=1)
    radial = np.column_stack([centre[:, 0], np.zeros(len(centre)), centre[:, 2] + 7.8])
    cosine = np.einsum("ij,ij->i", normals, radial) / np.linalg.norm(normals, axis=1) / np.linalg.norm(radial, axis=1)
    assert np.all(cosine > 0.0)
    front = np.abs(centre[:, 0]) < 3.0
    assert np.all(normals[front & (np.abs(centre[:, 1] - 2.0) > 1.0), 2] > 0.0)


def test_mesh_quality_bounds(face):
    quality = mesh_quality(face.vertices, face.triangles)
    assert quality.min_angle >= 10.0
    assert quality.angle_percentile_1 >= 20.0
    assert quality.max_angle <= 155.0
    assert quality.max_aspect_ratio <= 7.0
    assert quality.mean_aspect_ratio <= 1.5
    assert quality.min_area > 1e-4


def test_graded_densest_at_the_lips():
    face = default_face("default")
    v, t = face.vertices, face.triangles
    edges = np.linalg.norm(v[t] - v[t[:, [1, 2, 0]]], axis=2).mean(axis=1)
    regions = face.skin.regions
    lips = np.concatenate([regions["lip.upper"], regions["lip.lower"]])
    forehead = np.flatnonzero(v[t].mean(axis=1)[:, 1] > 8.0)
    assert np.median(edges[lips]) < 0.22
    assert np.median(edges[forehead]) > 3.0 * np.median(edges[lips])


def test_mouth_slit_is_open(face):
    chains = face.skin.chains
    upper, lower = chains["lip.upper_inner"], chains["lip.lower_inner"]
    assert upper[0] == lower[0] and upper[-1] == lower[-1]
    assert set(upper[1:-1]).isdisjoint(lower[1:-1])
    corners = {upper[0], upper[-1]}
    upper_only = np.zeros(face.skin.node_count, dtype=bool)
    lower_only = np.zeros(face.skin.node_count, dtype=bool)
    upper_only[list(set(upper) - corners)] = True
    lower_only[list(set(lower) - corners)] = True
    spans = upper_only[face.triangles].any(axis=1) & lower_only[face.triangles].any(axis=1)
    assert not spans.any()
    # At rest the lips meet visually: a gap far below a pixel, and never crossed.
    v = face.vertices
    lm = face.landmarks
    gap = v[lm["inner.0"], 1] - v[lm["inner.11"], 1]
    assert 0.0 < gap <= 0.01
    by_x = lambda chain: v[list(chain)][np.argsort(v[list(chain), 0])]
    u, l = by_x(upper), by_x(lower)
    np.testing.assert_allclose(u[:, 0], l[:, 0])
    assert np.all(u[1:-1, 1] > l[1:-1, 1])


def test_outer_contour_landmarks(face):
    v, lm = face.vertices, face.landmarks
    outer = np.array([v[lm[f"outer.{k}"]] for k in range(11)])
    assert outer[0, 0] == 0.0 and outer[10, 0] == 0.0
    assert np.all(np.diff(outer[:6, 0]) > 0) and np.all(np.diff(outer[5:, 0]) < 0)
    # Clockwise as the viewer sees it: the upper lip first, then the lower.
    assert np.all(outer[:5, 1] > outer[5, 1]) and np.all(outer[6:, 1] < outer[5, 1])
    loop = np.array(face.skin.chains["lip.outer"])
    assert lm["outer.5"] == loop[np.argmax(v[loop, 0])]
    assert 2 * outer[5, 0] == pytest.approx(4.9, abs=1e-9)  # PHONETICS.md mouth width
    assert outer[0, 1] - outer[10, 1] == pytest.approx(1.98, abs=1e-6)  # lip height ~2.0
    assert set(lm[f"outer.{k}"] for k in range(11)) <= set(loop.tolist())


def test_inner_contour_landmarks(face):
    v, lm, chains = face.vertices, face.landmarks, face.skin.chains
    upper, lower = chains["lip.upper_inner"], chains["lip.lower_inner"]
    inner = [lm[f"inner.{k}"] for k in range(12)]
    assert len(set(inner)) == 12
    assert inner[7] == upper[-1] == lower[-1]  # the right inner corner
    assert all(node in upper for node in inner[:7]) and all(node in lower for node in inner[8:])
    x = v[inner, 0]
    assert x[0] == 0.0 and x[11] == 0.0
    assert np.all(np.diff(x[:8]) > 0) and np.all(np.diff(x[7:]) < 0)
    assert 2 * x[7] == pytest.approx(4.31, abs=0.05)  # PHONETICS.md inner corners


def test_chin_jaw_and_nose_landmarks(face):
    v, lm, chains = face.vertices, face.landmarks, face.skin.chains
    chin = [lm[f"chin.{k}"] for k in range(6)]
    np.testing.assert_array_equal(v[chin, 0], 0.0)
    assert np.all(np.diff(v[chin, 1]) < 0)
    assert v[chin[0], 1] < v[lm["outer.10"], 1]
    assert list(chains["chin.midline"])[0] == chin[0] and list(chains["chin.midline"])[-1] == chin[5]
    assert set(chin) <= set(chains["chin.midline"])
    jaw = [lm[f"jaw.{k}"] for k in range(6)]
    assert set(jaw) <= set(chains["jaw.outline"]) <= set(chains["face.boundary"])
    assert np.all(v[jaw, 0] > 0.0) and np.all(np.diff(v[jaw, 1]) < 0)
    tip = lm["nose.tip"]
    assert v[tip, 0] == 0.0
    assert v[tip, 2] >= v[:, 2].max() - 0.15
    assert face.reference_node == tip


def test_proportions_read_as_a_face():
    face = default_face("default")
    v, lm = face.vertices, face.landmarks
    eye = 0.5 * (v[lm["eye.right.inner"]] + v[lm["eye.right.outer"]])
    menton = v[face.skin.chains["face.midline"][-1]]
    assert eye[1] - menton[1] == pytest.approx(9.4, abs=0.3)  # PHONETICS.md
    assert 2.0 < v[lm["nose.tip"], 2] - v[lm["eye.right.inner"], 2] < 3.2
    assert v[lm["nose.tip"], 2] - v[lm["outer.0"], 2] > 0.8
    assert 3.0 < eye[0] < 3.4  # interpupillary ~6.4 cm
    assert v[lm["nose.tip"], 1] > v[lm["outer.0"], 1] + 0.8


def test_regions_cover_every_triangle_once_with_thesis_moduli(face):
    regions = face.skin.regions
    every = np.concatenate([np.asarray(t) for t in regions.values()])
    assert len(every) == len(face.triangles) == len(np.unique(every))
    moduli = {name: set(face.young[np.asarray(t)].tolist()) for name, t in regions.items()}
    assert moduli["skin"] == {100.0} and moduli["chin"] == {1000.0} and moduli["gill"] == {30.0}
    assert moduli["upper_lip"] == {50.0}
    assert face.poisson == 0.3 and face.thickness == 0.6
    # The chin region holds the chin landmarks below the sulcus; the gill lies beside it.
    lm = face.landmarks
    chin_nodes = set(face.triangles[np.asarray(regions["chin"])].ravel().tolist())
    assert {lm[f"chin.{k}"] for k in (2, 3, 4)} <= chin_nodes
    centroid = face.vertices[face.triangles[np.asarray(regions["gill"])]].mean(axis=1)
    assert np.all(np.abs(centroid[:, 0]) > 2.0) and np.all(centroid[:, 1] < 0.5)


def test_render_colours_skin_and_rose_lips():
    face = default_face("default")
    colors = face.skin.colors
    lips = face.triangles[np.asarray(face.skin.regions["lip.upper"])].ravel()
    forehead = face.vertices[:, 1] > 8.0
    skin = colors[forehead].mean(axis=0)
    lip = colors[lips].mean(axis=0)
    assert skin[0] > skin[1] > skin[2]  # a warm skin tone
    # Redder than the skin, as an unpainted lip is (R - G: 0.32 against the skin's 0.20),
    # not a lipstick's (it was 0.40).
    assert skin[0] - skin[1] + 0.08 < lip[0] - lip[1] < skin[0] - skin[1] + 0.18
    assert np.all((colors >= 0) & (colors <= 1))
