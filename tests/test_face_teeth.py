"""The dentition of the default face: individual convex crowns on arches deep enough for a
three-quarter view, their gums, and the tongue lying within the lower arch."""

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from lipscript.face.contact import Contacts, depth_in_solids, tooth_solids
from lipscript.face.quality import mesh_topology
from lipscript.face.teeth import LOWER_TEETH, UPPER_TEETH, dentition


def _parts(face):
    return {part.name: part for part in face.parts}


def _pieces(part):
    n = len(part.vertices)
    t = part.triangles
    edges = np.vstack([t[:, [0, 1]], t[:, [1, 2]]])
    graph = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n))
    count, label = connected_components(graph, directed=False)
    return [np.flatnonzero(label == k) for k in range(count)]


@pytest.mark.parametrize("name, table", [("teeth.upper", UPPER_TEETH), ("teeth.lower", LOWER_TEETH)])
def test_each_tooth_is_a_closed_convex_crown(face, name, table):
    part = _parts(face)[name]
    pieces = _pieces(part)
    assert len(pieces) == 2 * len(table) == 12
    solids = tooth_solids(part, lower=name.endswith("lower"))
    for piece, solid in zip(pieces, solids):
        points = part.vertices[piece]
        # Convex: every vertex on or inside its own hull's planes (none pokes out).
        assert (points @ solid.planes[:, :3].T + solid.planes[:, 3]).max() < 1e-9
        tris = part.triangles[np.isin(part.triangles[:, 0], piece)]
        local = np.searchsorted(piece, tris)
        topology = mesh_topology(local, len(piece))
        assert topology.boundary_loops == 0 and topology.non_manifold_edges == 0
        assert topology.inconsistent_edges == 0 and topology.degenerate_triangles == 0
        # Faces point out of the crown.
        corners = points[local]
        normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
        assert (np.einsum("ij,ij->i", normals, corners.mean(axis=1) - points.mean(axis=0)) > 0).mean() > 0.97
    # The central incisor's width is the table's (mesiodistal, less the hairline gap): it
    # stands across the midline's side of the arch, its edge facing the other arch.
    central = min((p for p in pieces if part.vertices[p][:, 0].mean() > 0),
                  key=lambda p: part.vertices[p][:, 0].mean())
    assert np.ptp(part.vertices[central][:, 0]) == pytest.approx(table[0].width - 0.02, abs=0.05)


def test_the_arches_are_deep_and_wide_enough_to_see_into(face):
    upper = _parts(face)["teeth.upper"].vertices
    lower = _parts(face)["teeth.lower"].vertices
    front = upper[:, 2].max()
    # The first molars stand 2.5-3.5 cm behind the incisors, their buccal faces 5-6 cm apart.
    assert 2.5 < front - upper[:, 2].min() < 3.6
    assert 5.0 < np.ptp(upper[:, 0]) < 6.0 and np.ptp(lower[:, 0]) < np.ptp(upper[:, 0])
    # Canines about 3.3 cm apart across the arch.
    canine = upper[(upper[:, 2] > front - 1.0) & (upper[:, 2] < front - 0.5)]
    assert 3.0 < np.ptp(canine[:, 0]) < 3.8
    # Overjet and overbite: the lower incisors behind and above the upper edge.
    upper_incisors = upper[np.abs(upper[:, 0]) < 0.4]
    lower_incisors = lower[np.abs(lower[:, 0]) < 0.4]
    assert 0.15 < upper_incisors[:, 2].max() - lower_incisors[:, 2].max() < 0.35
    assert 0.1 < lower_incisors[:, 1].max() - upper_incisors[:, 1].min() < 0.3


def test_the_teeth_are_hidden_at_rest_and_apart(face):
    parts = _parts(face)
    contacts = Contacts(face)
    # No crown inside another (upper against lower at rest).
    upper, lower = parts["teeth.upper"], parts["teeth.lower"]
    depth, _ = depth_in_solids(upper.vertices, tooth_solids(lower, True))
    assert depth.max() == 0.0
    depth, _ = depth_in_solids(lower.vertices, tooth_solids(upper, False))
    assert depth.max() == 0.0
    # Nothing of the face inside a tooth at rest; the teeth behind the closed lips.
    assert max(contacts.penetration(face.rest_positions()).values()) == 0.0
    assert upper.vertices[:, 2].max() < face.vertices[face.landmarks["inner.0"], 2] - 0.4
    # The molars stand wider than the mouth's corners, but inside the cheeks, and the lips
    # wrap the arch with room for their thickness: every crown lies at least 0.35 cm
    # behind the skin in front of it (the nearest skin node in the front view; 0.55 at the
    # midline, about 0.38 at the lateral incisors, where the lips turn back).
    from scipy.spatial import cKDTree

    skin = face.vertices
    for crowns in (upper.vertices, lower.vertices):
        _, nearest = cKDTree(skin[:, :2]).query(crowns[:, :2])
        assert (skin[nearest, 2] - crowns[:, 2]).min() > 0.35
    # Every gum stands behind the skin and above (upper) or below (lower) its crowns' edges.
    assert parts["gum.upper"].vertices[:, 1].min() > upper.vertices[:, 1].min() + 0.3
    assert parts["gum.lower"].vertices[:, 1].max() < lower.vertices[:, 1].max() - 0.3


def test_the_tongue_lies_within_the_lower_arch_its_tip_behind_the_incisors(face):
    tongue = face.tongue.vertices
    # Narrowed to the room the lower teeth leave (at least 40 % of its own width).
    dent = dentition(0.5 * (face.vertices[face.landmarks["inner.0"]] + face.vertices[face.landmarks["inner.11"]]))
    behind = tongue[:, 2] < dent.lower.points[:, 2].max() - 1.0
    assert (np.abs(tongue[behind, 0]) <= dent.lingual_room(tongue[behind, 2])).all()
    tip = tongue[face.tongue.landmarks["tongue.tip"]]
    lower = _parts(face)["teeth.lower"]
    solids = tooth_solids(lower, True)
    depth, _ = depth_in_solids(tongue, solids)
    assert depth.max() == 0.0
    assert _distance_to_lower_incisors(face, tip, lower) < 0.1


def _distance_to_lower_incisors(face, point, lower, displacement=None):
    """The distance, cm, from ``point`` to the lower central incisors' surface."""
    from trimesh.triangles import closest_point

    vertices = lower.vertices if displacement is None else lower.vertices + lower.binding @ displacement
    central = np.abs(vertices[:, 0]) < 0.55
    triangles = lower.triangles[central[lower.triangles].all(axis=1)]
    corners = vertices[triangles]
    nearest = closest_point(corners, np.repeat(point[None], len(corners), axis=0))
    return float(np.linalg.norm(nearest - point, axis=1).min())


def test_the_mouth_wraps_around_the_dental_arch(face):
    """The lips follow the arch: the mouth's corner (cheilion) lies 1.3-2 cm behind the
    lips' most anterior point in profile and over the canine and first premolar, in front
    of the teeth; seen obliquely, the far corner's line of sight meets the far teeth's
    side rather than running straight past the canine."""
    skin = face.vertices
    marks = face.landmarks
    lips = np.concatenate([face.skin.regions["lip.upper"], face.skin.regions["lip.lower"]])
    front = skin[np.unique(face.skin.triangles[lips])][:, 2].max()
    cheilion = skin[marks["outer.5"]]
    assert 1.3 <= front - cheilion[2] <= 2.0
    dent = dentition(0.5 * (skin[marks["inner.0"]] + skin[marks["inner.11"]]))
    edges = np.cumsum([0.0] + [t.width for t in UPPER_TEETH])
    centres, _, _ = dent.upper.at(0.5 * (edges[1:] + edges[:-1]))
    canine, first_premolar, second_premolar = centres[2], centres[3], centres[4]
    corner = skin[marks["inner.7"]]
    assert canine[0] < corner[0] < second_premolar[0]
    # In front of the first premolar's labial face, with room for the cheek: 0.4-0.9 cm.
    assert 0.4 < corner[2] - first_premolar[2] < 0.9
    # Before, the inner corners lay 0.64 cm in front of the canines' labial faces: the lips'
    # inner edges were a flat front. Now the corner lies nearly at the canine's depth.
    assert corner[2] < canine[2] + 0.2
