"""The default face's shipped half meshes: made from the generator's current inputs, and
with the properties a triangulation of them must have.

Triangle (the quality mesher) is a development tool, not a runtime dependency: the face
loads its triangulations from ``lipscript/face/data``, and that data is the truth at run
time. Triangle's floating-point output depends on the CPU (the same inputs gave 4,723 nodes
of the fine half on one machine, 4,677 on another), so no test here compares it exactly.
The tests check instead, exactly, the inputs: the chains' nodes (recomputed from
``plane_mesh.RESOLUTIONS`` and the anatomy by :func:`plane_mesh.half_domain`) lead the
shipped nodes in the same order, with the same named sets, so a change to the outline,
lids, lip chains or gradings fails here until the data is regenerated
(``python -m lipscript.face.regenerate``); and the properties: quality, size against the
grading, the named sets on the chains they name, a closed boundary, the mirror, counts
close to this machine's triangulation. ``python -m lipscript.face.regenerate --check``
compares exactly with this machine's triangulation, when one is wanted.
"""

from collections import Counter

import numpy as np
import pytest

from lipscript.face import anatomy as A
from lipscript.face import plane_mesh

RESOLUTION_NAMES = sorted(plane_mesh.RESOLUTIONS)


@pytest.fixture(scope="module", params=RESOLUTION_NAMES)
def shipped(request):
    """(resolution, grading, shipped points (p, 2), triangles (t, 3), sets, the domain)."""
    resolution = request.param
    grading = plane_mesh.RESOLUTIONS[resolution]
    points, triangles, sets = plane_mesh.load_half(resolution)
    return resolution, grading, points, triangles, sets, plane_mesh.half_domain(grading)


def _edge_counts(triangles):
    """{(i, j) with i < j: how many triangles have that edge}."""
    edges = np.sort(np.vstack([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]]), axis=1)
    return Counter(map(tuple, edges.tolist()))


def _edge_set(edges):
    return {tuple(sorted(e)) for e in np.asarray(edges).tolist()}


def _signed_areas(points, triangles):
    a, b, c = points[triangles[:, 0]], points[triangles[:, 1]], points[triangles[:, 2]]
    return 0.5 * ((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])


def _min_angles(points, triangles):
    """The smallest interior angle of each triangle, degrees."""
    corners = points[triangles]
    smallest = np.full(len(triangles), 180.0)
    for k in range(3):
        u = corners[:, (k + 1) % 3] - corners[:, k]
        v = corners[:, (k + 2) % 3] - corners[:, k]
        angle = np.degrees(np.arctan2(np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]), (u * v).sum(axis=1)))
        smallest = np.minimum(smallest, angle)
    return smallest


def test_the_shipped_mesh_starts_with_the_generators_current_chain_nodes(shipped):
    _, _, points, _, sets, domain = shipped
    assert sorted(sets) == sorted(domain.sets)
    for name, nodes in domain.sets.items():  # index structure: exact
        np.testing.assert_array_equal(sets[name], np.asarray(nodes), err_msg=name)
    k = len(domain.vertices)
    # Positions come from splines and interpolation (floating point): a change of the
    # anatomy moves them by far more than 1e-9 cm.
    np.testing.assert_allclose(points[:k], domain.vertices, rtol=0, atol=1e-9)


def test_every_chain_is_kept_and_the_boundary_is_closed(shipped):
    _, _, points, triangles, sets, domain = shipped
    counts = _edge_counts(triangles)
    assert max(counts.values()) == 2  # a manifold: no edge has three triangles
    # 'YY': no node was added on a chain, so every constrained segment is a mesh edge.
    assert _edge_set(domain.segments) <= set(counts)
    boundary = {edge for edge, n in counts.items() if n == 1}
    # The half's boundary is exactly the midline, the outline and the eye's margin: two
    # closed loops (outline + midline, the eye) and nothing else.
    outer = _edge_set(plane_mesh.chain_edges(sets["midline"])) | _edge_set(plane_mesh.chain_edges(sets["outline"]))
    eye = _edge_set(plane_mesh.chain_edges(sets["eye"], closed=True))
    assert boundary == outer | eye
    degree = Counter(node for edge in boundary for node in edge)
    assert set(degree.values()) == {2}
    # The lip chains run inside the domain: a triangle on each side of every edge.
    for name in ("border", "slit"):
        assert all(counts[e] == 2 for e in _edge_set(plane_mesh.chain_edges(sets[name]))), name


def test_the_named_nodes_lie_where_their_names_say(shipped):
    _, _, points, _, sets, _ = shipped
    midline = np.asarray(sets["midline"])
    np.testing.assert_allclose(points[midline, 0], 0.0, atol=1e-12)
    assert np.all(np.diff(points[midline, 1]) < 0)  # top to bottom
    assert points[midline[0], 1] == pytest.approx(A.MASK_TOP)
    assert points[midline[-1], 1] == pytest.approx(A.MENTON)
    outline = np.asarray(sets["outline"])
    assert (outline[0], outline[-1]) == (midline[0], midline[-1])
    assert np.all(points[outline[1:-1], 0] > 0)
    assert np.all(points[:, 0] >= -1e-12)  # the +u half only
    for chain, marks in (("border", "border_landmarks"), ("slit", "slit_upper_landmarks"),
                         ("slit", "slit_lower_landmarks"), ("eye", "eye_corners"),
                         ("midline", "midline_pinned"), ("midline", "chin"), ("midline", "nose_tip")):
        assert set(np.atleast_1d(sets[marks]).tolist()) <= set(np.asarray(sets[chain]).tolist()), marks
    # outer.0 ... outer.10 on the border; inner.0 ... inner.6 and inner.8 ... inner.10 on
    # the slit (inner.7 is the mouth corner, inner.11 the lower copy of the slit's start).
    assert len(sets["border_landmarks"]) == 2 * len(A.OUTER_LANDMARK_FRACTIONS) - 1 == 11
    assert len(sets["slit_upper_landmarks"]) == len(A.INNER_UPPER_FRACTIONS) - 1 == 7
    assert len(sets["slit_lower_landmarks"]) == len(A.INNER_LOWER_FRACTIONS) == 3
    np.testing.assert_allclose(points[sets["slit"], 1], 0.0, atol=1e-12)
    assert points[sets["slit"][0]].tolist() == pytest.approx([0.0, 0.0])
    inner, outer_corner = sets["eye_corners"]
    np.testing.assert_allclose(points[inner], A.EYE_INNER_CORNER, atol=1e-12)
    np.testing.assert_allclose(points[outer_corner], A.EYE_OUTER_CORNER, atol=1e-12)
    assert points[int(sets["nose_tip"])].tolist() == pytest.approx([0.0, A.NOSE_TIP])
    np.testing.assert_allclose(points[sets["chin"], 1], A.CHIN_LANDMARK_HEIGHTS, atol=1e-12)


def test_the_triangles_are_well_shaped_and_sized_by_the_grading(shipped):
    _, grading, points, triangles, _, domain = shipped
    area = _signed_areas(points, triangles)
    assert np.all(area > 0)  # counter-clockwise, none degenerate or folded
    angle = _min_angles(points, triangles)
    on_chain = (triangles < len(domain.vertices)).any(axis=1)
    # Triangle's 'q30' holds where it may add nodes; beside a chain ('YY' forbids splitting
    # its segments) or near one, angles may be smaller, but never slivers.
    assert angle.min() >= 12.0
    assert angle[~on_chain].min() >= 20.0
    assert np.mean(angle < 30.0) <= 0.02
    centroid = points[triangles].mean(axis=1)
    target = np.sqrt(3.0) / 4.0 * plane_mesh.edge_length(grading, centroid[:, 0], centroid[:, 1]) ** 2
    ratio = area / target
    # The refinement passes bound each area by the grading's equilateral triangle; chain
    # segments are as long as the grading says where they start, so a triangle on one may
    # be somewhat larger.
    assert ratio[~on_chain].max() <= 1.05
    assert ratio.max() <= 3.0
    assert 0.45 <= ratio.mean() <= 0.75  # neither over- nor under-refined
    unique = np.unique(points, axis=0)
    assert len(unique) == len(points)  # no node twice


def test_the_mirrored_mesh_is_exactly_symmetric(shipped):
    resolution = shipped[0]
    mesh = plane_mesh.canonical_mesh(resolution)
    np.testing.assert_array_equal(mesh.mirror[mesh.mirror], np.arange(len(mesh.points)))
    np.testing.assert_array_equal(mesh.points[mesh.mirror], mesh.points * (-1.0, 1.0))
    mirrored = {tuple(sorted(t)) for t in mesh.mirror[mesh.triangles].tolist()}
    assert mirrored == {tuple(sorted(t)) for t in mesh.triangles.tolist()}


def test_the_counts_are_close_to_this_machines_triangulation(shipped):
    pytest.importorskip("triangle")
    _, grading, points, triangles, _, _ = shipped
    made_points, made_triangles, _ = plane_mesh.triangulate_half(grading)
    # Not equal: Triangle's output depends on the CPU (about 1 % fewer fine nodes on one).
    assert len(made_points) == pytest.approx(len(points), rel=0.03)
    assert len(made_triangles) == pytest.approx(len(triangles), rel=0.03)


def test_regenerate_check_names_the_mesh_that_differs(tmp_path, monkeypatch, capsys):
    pytest.importorskip("triangle")
    from lipscript.face import regenerate

    monkeypatch.setattr(plane_mesh, "_DATA", tmp_path)
    for resolution in RESOLUTION_NAMES:
        plane_mesh.write_half(resolution)  # this machine's own triangulation
    assert regenerate.main(["--check"]) == 0
    assert capsys.readouterr().out == "".join(
        f"half-{r}.npz: identical to this machine's triangulation\n" for r in plane_mesh.RESOLUTIONS)
    points, triangles, sets = plane_mesh.load_half("coarse")
    np.savez_compressed(tmp_path / "half-coarse.npz", points=points, triangles=triangles[::-1],
                        **{f"set.{key}": value for key, value in sets.items()})
    assert regenerate.main(["--check"]) == 1
    lines = capsys.readouterr().out.splitlines()
    moved = int((triangles[::-1] != triangles).any(axis=1).sum())
    assert lines[0] == f"half-coarse.npz: differs from this machine's triangulation: {moved} triangles differ"
    assert lines[1:] == [f"half-{r}.npz: identical to this machine's triangulation"
                         for r in plane_mesh.RESOLUTIONS if r != "coarse"]


def test_the_runtime_does_not_need_the_mesher():
    import sys

    plane_mesh.canonical_mesh.cache_clear()
    blocked = sys.modules.get("triangle")
    sys.modules["triangle"] = None  # any import of it now raises ImportError
    try:
        mesh = plane_mesh.canonical_mesh("coarse")
    finally:
        if blocked is None:
            del sys.modules["triangle"]
        else:
            sys.modules["triangle"] = blocked
        plane_mesh.canonical_mesh.cache_clear()
    assert mesh.points.shape[0] > 1000


def test_unreadable_mesh_data_is_a_face_error(tmp_path, monkeypatch):
    from lipscript.errors import FaceError

    (tmp_path / "half-coarse.npz").write_bytes(b"not a zip file")
    monkeypatch.setattr(plane_mesh, "_DATA", tmp_path)
    with pytest.raises(FaceError, match=r"default face: cannot read its mesh data half-coarse\.npz"):
        plane_mesh.load_half("coarse")
