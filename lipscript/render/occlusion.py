"""Parts that cannot be seen are not drawn: occlusion tests against boxes that hold them.

The skin is drawn first. Before each other mesh (tongue, teeth, gums, cavity, eyes, ...) the
renderer draws a box that surely holds the mesh in this frame, with colour and depth writes
off, counting the samples that pass the depth test (an occlusion query); the mesh itself is
drawn under a conditional render on that count. Every fragment of the mesh lies inside the
box, behind the box's nearest face at its pixel, so when no fragment of the box passes, none
of the mesh would: skipping it changes no pixel. (A box reaching in front of the camera's
near plane is not trusted: its mesh is drawn.)

The boxes: for a frame given as weights, the mesh's rest box grown along each axis by
``Σ_j |w_j| · e_j`` with ``e_j`` the largest displacement of any of its vertices under pose
column j (computed once per basis); for a frame given as positions, the box of its posed
vertices.
"""

from __future__ import annotations

import numpy as np

#: The unit cube: corners (8, 3) in {0, 1}, and its 12 triangles.
BOX_CORNERS = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)],
                       dtype=np.float32)
BOX_TRIANGLES = np.array([
    [0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5],  # x = 0, x = 1
    [0, 4, 5], [0, 5, 1], [2, 3, 7], [2, 7, 6],  # y = 0, y = 1
    [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3],  # z = 0, z = 1
], dtype=np.uint32)


def rest_boxes(scene) -> np.ndarray:
    """(B, 2, 3) cm: the low and high corner of each draw block's rest vertices."""
    rest = scene.rest_vertices
    return np.array([[rest[b.vertices].min(axis=0), rest[b.vertices].max(axis=0)]
                     if b.vertices.stop > b.vertices.start else np.zeros((2, 3))
                     for b in scene.blocks])


def column_extents(scene, dynamic_vertices: np.ndarray, drawn: np.ndarray) -> np.ndarray:
    """(J, B, 3) cm: per pose column and draw block, the largest displacement along each
    axis of any of the block's vertices; ``drawn`` (J, M, 3) are the columns' drawn
    displacements of ``dynamic_vertices`` (M,)."""
    extents = np.zeros((drawn.shape[0], len(scene.blocks), 3))
    for index, block in enumerate(scene.blocks):
        inside = (dynamic_vertices >= block.vertices.start) & (dynamic_vertices < block.vertices.stop)
        if inside.any():
            extents[:, index] = np.abs(drawn[:, inside]).max(axis=1)
    return extents


def weight_boxes(rest: np.ndarray, extents: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """(B, 2, 3) cm: boxes that hold each block in the pose of (J,) ``weights``."""
    growth = np.tensordot(np.abs(weights), extents, axes=(0, 0))  # (B, 3)
    return np.stack([rest[:, 0] - growth, rest[:, 1] + growth], axis=1)


def vertex_boxes(scene, vertices: np.ndarray) -> np.ndarray:
    """(B, 2, 3) cm: the box of each block's posed ``vertices`` (V, 3)."""
    return np.array([[vertices[b.vertices].min(axis=0), vertices[b.vertices].max(axis=0)]
                     if b.vertices.stop > b.vertices.start else np.zeros((2, 3))
                     for b in scene.blocks])


def in_front_of_near_plane(boxes: np.ndarray, camera) -> np.ndarray:
    """(B,) bool: whether every corner of each box lies beyond the camera's near plane."""
    corners = boxes[:, 0, None, :] + BOX_CORNERS[None] * (boxes[:, 1] - boxes[:, 0])[:, None]
    view = camera.view_matrix
    depth = -(corners @ view[:3, :3].T + view[:3, 3])[..., 2]  # distance along the view axis
    projection = camera.projection_matrix
    near = projection[2, 3] / (projection[2, 2] - 1.0)
    return (depth > near * 1.001).all(axis=1)
