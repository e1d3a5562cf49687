"""The face flattened into one drawable triangle soup, posed by sparse matrix products.

Every mesh the renderer draws (the skin, the tongue, each render-only part) becomes one
block of a single vertex array, so a frame is one upload and one draw call. Posing and
normals are linear algebra over precomputed sparse matrices:

- vertex positions = ``pose_matrix @ node_positions + pose_offset`` — the identity for the
  deformable nodes, and for a part ``part.vertices + binding @ (positions − rest)``;
- smooth normals = ``incidence @ triangle_normals`` (area-weighted), normalised.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..errors import RenderError

#: Material names a mesh may carry, in the order of the shader's material table.
MATERIALS = ("skin", "lip", "eye", "iris", "teeth", "tongue", "cavity")

_LIP_REGION_PREFIX = "lip"


@dataclass(frozen=True, eq=False)
class Scene:
    """Static data of a face prepared for drawing.

    Attributes
    ----------
    node_count : int
        N, deformable nodes (skin then tongue) a pose must give.
    rest_positions : (N, 3) float
        cm.
    pose_matrix : scipy.sparse (V, N) csr
        Drawn vertex positions as combinations of node positions.
    pose_offset : (V, 3) float
        cm; the constant part of the drawn positions.
    triangles : (T, 3) uint32
        Into the V drawn vertices.
    incidence : scipy.sparse (V, T) csr
        1 where a vertex belongs to a triangle.
    colors : (V, 3) float32
        sRGB in [0, 1].
    materials : (V,) float32
        Index into :data:`MATERIALS`.
    """

    node_count: int
    rest_positions: np.ndarray
    pose_matrix: sp.csr_matrix
    pose_offset: np.ndarray
    triangles: np.ndarray
    incidence: sp.csr_matrix
    colors: np.ndarray
    materials: np.ndarray

    @property
    def vertex_count(self) -> int:
        return int(self.pose_offset.shape[0])

    def vertex_positions(self, positions: np.ndarray) -> np.ndarray:
        """(V, 3) drawn positions for one (N, 3) pose of the deformable nodes, cm."""
        return self.pose_matrix @ positions + self.pose_offset

    def vertex_normals(self, vertices: np.ndarray) -> np.ndarray:
        """(V, 3) unit area-weighted smooth normals of the drawn ``vertices`` (V, 3)."""
        corners = vertices[self.triangles]
        triangle_normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
        normals = self.incidence @ triangle_normals
        length = np.linalg.norm(normals, axis=1, keepdims=True)
        # A vertex no triangle uses (or a collapsed fan) gets a harmless forward normal.
        return np.where(length > 0, normals / np.where(length > 0, length, 1), [0.0, 0.0, 1.0])


def build_scene(face) -> Scene:
    """Flatten ``face`` (a :class:`lipscript.face.model.Face`) into a :class:`Scene`."""
    rest = np.asarray(face.rest_positions(), dtype=float)
    node_count = rest.shape[0]
    skin_count = face.skin.node_count

    blocks_matrix = [sp.identity(node_count, format="csr")]
    blocks_offset = [np.zeros((node_count, 3))]
    blocks_triangles = [
        np.asarray(face.skin.triangles, dtype=np.int64),
        np.asarray(face.tongue.triangles, dtype=np.int64) + skin_count,
    ]
    colors = [np.asarray(face.skin.colors, dtype=float), np.asarray(face.tongue.colors, dtype=float)]
    materials = [_skin_materials(face.skin),
                 np.full(face.tongue.node_count, MATERIALS.index("tongue"))]

    start = node_count
    for part in face.parts:
        vertices = np.asarray(part.vertices, dtype=float)
        if part.material not in MATERIALS:
            raise RenderError(
                f"render part {part.name!r} has unknown material {part.material!r}: "
                f"use one of {', '.join(MATERIALS)}"
            )
        if part.binding is None:
            binding = sp.csr_matrix((vertices.shape[0], node_count))
        else:
            binding = sp.csr_matrix(part.binding)
            if binding.shape != (vertices.shape[0], node_count):
                raise RenderError(
                    f"render part {part.name!r}: binding is {binding.shape[0]}×{binding.shape[1]}, "
                    f"expected {vertices.shape[0]}×{node_count} (part vertices × deformable nodes)"
                )
        blocks_matrix.append(binding)
        blocks_offset.append(vertices - binding @ rest)
        blocks_triangles.append(np.asarray(part.triangles, dtype=np.int64) + start)
        colors.append(np.asarray(part.colors, dtype=float))
        materials.append(np.full(vertices.shape[0], MATERIALS.index(part.material)))
        start += vertices.shape[0]

    triangles = np.concatenate(blocks_triangles)
    vertex_count = start
    triangle_count = triangles.shape[0]
    incidence = sp.csr_matrix(
        (np.ones(triangle_count * 3), (triangles.ravel(), np.repeat(np.arange(triangle_count), 3))),
        shape=(vertex_count, triangle_count),
    )
    return Scene(
        node_count=node_count,
        rest_positions=rest,
        pose_matrix=sp.vstack(blocks_matrix, format="csr"),
        pose_offset=np.concatenate(blocks_offset),
        triangles=triangles.astype(np.uint32),
        incidence=incidence,
        colors=np.clip(np.concatenate(colors), 0.0, 1.0).astype(np.float32),
        materials=np.concatenate(materials).astype(np.float32),
    )


def _skin_materials(skin) -> np.ndarray:
    """(n,) material index per skin node: ``lip`` for nodes of ``lip*`` regions, else skin."""
    materials = np.full(skin.node_count, MATERIALS.index("skin"))
    for name, tris in skin.regions.items():
        if name.startswith(_LIP_REGION_PREFIX):
            nodes = np.asarray(skin.triangles)[np.asarray(tris, dtype=np.int64)].ravel()
            materials[nodes] = MATERIALS.index("lip")
    return materials
