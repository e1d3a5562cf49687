"""Mesh-quality statistics and topology checks for triangulated surfaces.

Used by the tests (bounds on the default face), by the importer (a user mesh must be a
manifold with consistent orientation) and by anyone tuning the parametric face.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class MeshQuality:
    """Shape statistics of a triangle mesh.

    Angles in degrees. The aspect ratio of a triangle is its longest edge over its shortest
    altitude times sqrt(3)/2 (1 for an equilateral triangle, large for slivers).
    """

    triangle_count: int
    min_angle: float
    max_angle: float
    angle_percentile_1: float
    max_aspect_ratio: float
    mean_aspect_ratio: float
    min_edge: float
    max_edge: float
    min_area: float

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def triangle_angles(vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """(m, 3) interior angles in degrees (at each triangle's vertices 0, 1, 2)."""
    p = vertices[triangles]
    angles = np.empty(triangles.shape, dtype=float)
    for k in range(3):
        a = p[:, (k + 1) % 3] - p[:, k]
        b = p[:, (k + 2) % 3] - p[:, k]
        cosine = np.einsum("ij,ij->i", a, b) / (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1))
        angles[:, k] = np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0)))
    return angles


def mesh_quality(vertices, triangles) -> MeshQuality:
    """Quality statistics of a mesh: vertices (n, 3) float, triangles (m, 3) int."""
    vertices = np.asarray(vertices, dtype=float)
    triangles = np.asarray(triangles)
    p = vertices[triangles]
    edges = np.linalg.norm(p[:, [1, 2, 0]] - p, axis=2)
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    longest = edges.max(axis=1)
    min_altitude = 2.0 * area / np.maximum(longest, 1e-300)
    aspect = longest / np.maximum(min_altitude, 1e-300) * (np.sqrt(3.0) / 2.0)
    angles = triangle_angles(vertices, triangles)
    smallest = angles.min(axis=1)
    return MeshQuality(
        triangle_count=int(len(triangles)),
        min_angle=float(smallest.min()),
        max_angle=float(angles.max()),
        angle_percentile_1=float(np.percentile(smallest, 1)),
        max_aspect_ratio=float(aspect.max()),
        mean_aspect_ratio=float(aspect.mean()),
        min_edge=float(edges.min()),
        max_edge=float(edges.max()),
        min_area=float(area.min()),
    )


def edge_use(triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Undirected edges (e, 2) sorted, how many triangles use each (e,), and for each the
    sum of its directed uses (+1 for i<j as a->b, -1 for b->a; 0 = consistently oriented)."""
    directed = np.vstack([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    sign = np.where(directed[:, 0] < directed[:, 1], 1, -1)
    undirected = np.sort(directed, axis=1)
    edges, inverse, counts = np.unique(undirected, axis=0, return_inverse=True, return_counts=True)
    orientation = np.bincount(inverse.ravel(), weights=sign, minlength=len(edges))
    return edges, counts, orientation


def boundary_loops(triangles: np.ndarray) -> list[list[int]]:
    """The boundary loops of a manifold mesh (edges used by one triangle), each in the
    direction the triangles traverse them."""
    directed = np.vstack([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    _, inverse, counts = np.unique(np.sort(directed, axis=1), axis=0, return_inverse=True, return_counts=True)
    on_boundary = directed[counts[inverse.ravel()] == 1]
    following = dict(zip(on_boundary[:, 0].tolist(), on_boundary[:, 1].tolist()))
    loops, seen = [], set()
    for start in sorted(following):
        if start in seen:
            continue
        loop, node = [], start
        while node not in seen:
            seen.add(node)
            loop.append(node)
            node = following[node]
        loops.append(loop)
    return loops


@dataclass(frozen=True)
class Topology:
    """Manifold and orientation facts of a triangle mesh."""

    non_manifold_edges: int  # edges used by more than two triangles
    inconsistent_edges: int  # interior edges traversed the same way by both triangles
    boundary_loops: int
    unused_nodes: int
    degenerate_triangles: int  # triangles repeating a node


def mesh_topology(triangles, node_count: int) -> Topology:
    triangles = np.asarray(triangles)
    _, counts, orientation = edge_use(triangles)
    interior = counts == 2
    repeated = (triangles[:, 0] == triangles[:, 1]) | (triangles[:, 1] == triangles[:, 2]) | (triangles[:, 0] == triangles[:, 2])
    used = np.zeros(node_count, dtype=bool)
    used[triangles.ravel()] = True
    return Topology(
        non_manifold_edges=int(np.count_nonzero(counts > 2)),
        inconsistent_edges=int(np.count_nonzero(interior & (orientation != 0))),
        boundary_loops=len(boundary_loops(triangles)) if not np.any(counts > 2) else -1,
        unused_nodes=int(np.count_nonzero(~used)),
        degenerate_triangles=int(np.count_nonzero(repeated)),
    )
