"""The face flattened into one drawable triangle soup, posed by sparse matrix products.

Every mesh the renderer draws (the skin, the tongue, each render-only part) becomes one
block of a single vertex array. Posing and normals are linear algebra over precomputed
sparse matrices (the GPU evaluates the same formulas, :mod:`.gpu_pose`):

- vertex positions = ``pose_matrix @ node_positions + pose_offset`` — the identity for the
  deformable nodes, and for a part ``part.vertices + binding @ (positions − rest)``;
- smooth normals = ``incidence @ triangle_normals`` (area-weighted), normalised.

Drawing less, exactly (nothing dropped here changes a pixel):

- a triangle two of whose corners coincide at rest and move alike (equal rows of the pose
  matrix) has zero area in every pose: it is not drawn (the poles of a UV-sphere cap);
- a block that is a closed, outward-wound surface (every edge shared by exactly two
  triangles in opposite directions once coincident vertices that move alike are merged,
  and a positive enclosed volume) is seen only from outside, so its back faces are always
  hidden behind its front faces: those blocks are drawn with back-face culling;
- a vertex is *dynamic* when a pose can move it or turn its normal (its pose row, or a
  pose row of a vertex it shares a triangle with, is non-zero); the others keep their
  rest position and normal, which are computed once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..errors import RenderError

#: Material names a mesh may carry, in the order of the shader's material table.
MATERIALS = ("skin", "lip", "eye", "iris", "teeth", "tongue", "cavity", "lash", "hair")

_LIP_REGION_PREFIX = "lip"


@dataclass(frozen=True)
class DrawBlock:
    """One mesh of the scene: triangles ``first .. first + count - 1`` of
    :attr:`Scene.triangles`, on vertices ``vertices`` (a slice of the drawn vertices);
    ``culled`` when it is a closed surface drawn with back-face culling; its last
    ``mapped`` triangles lie over detail of the skin's colour map and are drawn with the
    shader that samples it (:func:`detail_triangles`), the others with the one that does
    not; ``thin`` when it is made of ribbons thinner than a pixel, drawn with coverage
    (:attr:`Scene.partners`, docs/render.md "Thin strands")."""

    name: str
    first: int
    count: int
    culled: bool
    vertices: slice
    mapped: int = 0
    thin: bool = False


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
    uvs : (V, 2) float32
        Texture coordinates in ``texture`` of the skin's vertices when the face's skin
        carries a colour map (their ``colors`` are then the map's, sampled there); -1 for
        the others.
    texture : (H, W, 3) uint8 or None
        The skin's colour map (sRGB, row 0 at t = 0), or None.
    partners : (V,) int64 or None
        For each vertex of a thin block, the vertex across its ribbon at the same point
        along the strand (itself at a tip, where the ribbon has no width); every other
        vertex is its own partner. None when no block is thin.
    materials : (V,) float32
        Index into :data:`MATERIALS`.
    culled_from : int
        Triangles ``triangles[culled_from:]`` belong to closed surfaces and are drawn with
        back-face culling; the ones before it are drawn from both sides.
    dynamic : (V,) bool
        Vertices whose position or normal depends on the pose.
    blocks : tuple of :class:`DrawBlock`
        The meshes in drawing order (the skin first), each a range of ``triangles``.
    """

    node_count: int
    rest_positions: np.ndarray
    pose_matrix: sp.csr_matrix
    pose_offset: np.ndarray
    triangles: np.ndarray
    incidence: sp.csr_matrix
    colors: np.ndarray
    materials: np.ndarray
    culled_from: int
    dynamic: np.ndarray
    blocks: tuple = ()
    uvs: np.ndarray | None = None
    texture: np.ndarray | None = None
    partners: np.ndarray | None = None

    @property
    def vertex_count(self) -> int:
        return int(self.pose_offset.shape[0])

    @property
    def triangle_count(self) -> int:
        return int(self.triangles.shape[0])

    @property
    def rest_vertices(self) -> np.ndarray:
        """(V, 3) drawn positions of the rest pose, cm."""
        return self.vertex_positions(self.rest_positions)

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
    names = ["skin", "tongue"]
    spans = [slice(0, skin_count), slice(skin_count, node_count)]
    colors = [np.asarray(face.skin.colors, dtype=float), np.asarray(face.tongue.colors, dtype=float)]
    materials = [_skin_materials(face.skin),
                 np.full(face.tongue.node_count, MATERIALS.index("tongue"))]

    partners = [np.arange(node_count)]
    thin = [False, False]
    splits = [np.zeros((0, 4))]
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
        drawn, split = _welded_triangles(part, binding, rest, skin_count, start)
        blocks_triangles.append(drawn)
        splits.append(split)
        names.append(part.name)
        partner = _check_partners(part, vertices.shape[0])
        thin.append(partner is not None)
        partners.append((partner if partner is not None else np.arange(vertices.shape[0])) + start)
        spans.append(slice(start, start + vertices.shape[0]))
        colors.append(np.asarray(part.colors, dtype=float))
        materials.append(np.full(vertices.shape[0], MATERIALS.index(part.material)))
        start += vertices.shape[0]

    vertex_count = start
    splits = np.concatenate(splits)
    blocks_triangles[0] = _split_edges(blocks_triangles[0], splits)
    texture, uvs = _skin_texture(face.skin, vertex_count)
    if texture is not None and len(splits):
        # A vertex the skin's triangles now share takes the map's coordinates there too.
        m, a, b = (splits[:, k].astype(np.int64) for k in range(3))
        t = splits[:, 3:4]
        uvs[m] = (1.0 - t) * uvs[a] + t * uvs[b]
    if texture is not None:
        colors[0] = sample_texture(texture, uvs[:skin_count].astype(float))
    pose_matrix = sp.vstack(blocks_matrix, format="csr")
    pose_offset = np.concatenate(blocks_offset)
    rest_vertices = pose_matrix @ rest + pose_offset
    identity = _motion_identity(pose_matrix, rest_vertices)
    kept = [block[~_always_degenerate(block, identity)] for block in blocks_triangles]
    mapped = [0] * len(kept)
    if texture is not None:
        # The skin's triangles over the map's detail last, drawn with the shader that
        # samples it; the rest take their vertex colours (the same map, smooth there): a
        # software rasteriser pays for a texture fetch in every pixel of a shader that has
        # one, whether or not a branch skips it.
        busy = detail_triangles(texture, uvs[kept[0]].astype(float))
        kept[0] = np.concatenate([kept[0][~busy], kept[0][busy]])
        mapped[0] = int(busy.sum())
    closed = [_is_closed_outward(block, identity, rest_vertices) for block in kept]
    # Two-sided blocks first, in face order (the skin before what it hides, so that hidden
    # fragments fail the depth test early), then the culled closed blocks.
    order = [i for i, c in enumerate(closed) if not c] + [i for i, c in enumerate(closed) if c]
    triangles = np.concatenate([kept[i] for i in order] + [np.zeros((0, 3), int)])
    culled_from = sum(len(b) for b, c in zip(kept, closed) if not c)
    firsts = np.concatenate([[0], np.cumsum([len(kept[i]) for i in order])])
    blocks = tuple(DrawBlock(names[i], int(first), len(kept[i]), bool(closed[i]), spans[i], mapped[i],
                             thin[i])
                   for i, first in zip(order, firsts))
    triangle_count = triangles.shape[0]
    incidence = sp.csr_matrix(
        (np.ones(triangle_count * 3), (triangles.ravel(), np.repeat(np.arange(triangle_count), 3))),
        shape=(vertex_count, triangle_count),
    )
    moves = np.diff(pose_matrix.indptr) > 0
    dynamic = moves.copy()
    touched = moves[triangles].any(axis=1)
    dynamic[triangles[touched].ravel()] = True
    return Scene(
        node_count=node_count,
        rest_positions=rest,
        pose_matrix=pose_matrix,
        pose_offset=pose_offset,
        triangles=triangles.astype(np.uint32),
        incidence=incidence,
        colors=np.clip(np.concatenate(colors), 0.0, 1.0).astype(np.float32),
        materials=np.concatenate(materials).astype(np.float32),
        culled_from=int(culled_from),
        dynamic=dynamic,
        blocks=blocks,
        uvs=uvs,
        texture=texture,
        partners=np.concatenate(partners) if any(thin) else None,
    )


def _welded_triangles(part, binding: sp.csr_matrix, rest: np.ndarray, skin_count: int,
                      start: int) -> tuple:
    """The part's triangles as drawn vertices (its own from ``start``), with the corners it
    :attr:`~lipscript.face.model.RenderPart.welded` to skin nodes drawn on those nodes, and
    its vertices on skin edges: ``(triangles (t, 3) int64, splits (s, 4) float)``, a split
    being (drawn vertex, node a, node b, t) for a vertex at (1 - t) a + t b. Checked: a
    welded vertex must lie there and move as that point does."""
    triangles = np.asarray(part.triangles, dtype=np.int64)
    welded = getattr(part, "welded", None)
    if welded is None:
        return triangles + start, np.zeros((0, 4))
    welded = np.asarray(welded, dtype=np.int64)
    if welded.shape != (len(part.vertices), 2) or welded.max(initial=-1) >= skin_count:
        raise RenderError(f"render part {part.name!r}: welded must be ({len(part.vertices)}, 2) "
                          f"skin node indices or -1")
    vertex = np.flatnonzero(welded[:, 0] >= 0)
    a, b = welded[vertex, 0], welded[vertex, 1]
    rows = binding[vertex].toarray()
    t = np.where(a == b, 0.0, rows[np.arange(len(vertex)), b])
    rows[np.arange(len(vertex)), a] -= 1.0 - t
    rows[np.arange(len(vertex)), b] -= t
    point = (1.0 - t)[:, None] * rest[a] + t[:, None] * rest[b]
    apart = np.linalg.norm(np.asarray(part.vertices, dtype=float)[vertex] - point, axis=1)
    wrong = (apart > 1e-6) | (np.abs(rows).max(axis=1, initial=0.0) > 1e-9)
    if wrong.any():
        k = int(np.flatnonzero(wrong)[0])
        raise RenderError(f"render part {part.name!r}: vertex {int(vertex[k])} is welded to skin nodes "
                          f"{int(a[k])}, {int(b[k])} but does not lie there or move as that point does")
    target = np.full(len(part.vertices), -1)
    on_node = a == b
    target[vertex[on_node]] = a[on_node]
    drawn = np.where(target[triangles] >= 0, target[triangles], triangles + start)
    splits = np.column_stack([vertex[~on_node] + start, a[~on_node], b[~on_node], t[~on_node]])
    return drawn, splits


def _split_edges(triangles: np.ndarray, splits: np.ndarray) -> np.ndarray:
    """``triangles`` (t, 3) with each triangle on a split's boundary edge (a, b) cut in two
    at the split's vertex m (a, b, c → a, m, c and m, b, c, the winding kept): the halves
    lie in the triangle's plane and their area normals sum to its, so the picture and the
    edge nodes' normals stay and m's normal sums both sides' triangles."""
    triangles = triangles.copy()
    for m, a, b, _ in splits:
        m, a, b = int(m), int(a), int(b)
        for first, second, third in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
            hit = np.flatnonzero(((triangles[:, first] == a) & (triangles[:, second] == b))
                                 | ((triangles[:, first] == b) & (triangles[:, second] == a)))
            if len(hit):
                k = hit[0]
                p, q, r = triangles[k, first], triangles[k, second], triangles[k, third]
                triangles[k] = (p, m, r)
                triangles = np.vstack([triangles, [(m, q, r)]])
                break
    return triangles


def _check_partners(part, vertex_count: int) -> np.ndarray | None:
    """(k,) int64: the part's ``partner`` indices (a thin part's ribbons, see
    :class:`~lipscript.face.model.RenderPart`), checked; None for a part without them."""
    partner = getattr(part, "partner", None)
    if partner is None:
        return None
    partner = np.asarray(partner)
    if partner.shape != (vertex_count,) or not np.issubdtype(partner.dtype, np.integer):
        raise RenderError(f"render part {part.name!r}: partner must be ({vertex_count},) integer "
                          f"vertex indices, got {partner.dtype} of shape {partner.shape}")
    outside = (partner < 0) | (partner >= vertex_count)
    if outside.any():
        vertex = int(np.flatnonzero(outside)[0])
        raise RenderError(f"render part {part.name!r}: partner of vertex {vertex} is "
                          f"{int(partner[vertex])}, outside 0..{vertex_count - 1}")
    unpaired = partner[partner] != np.arange(vertex_count)
    if unpaired.any():
        vertex = int(np.flatnonzero(unpaired)[0])
        raise RenderError(f"render part {part.name!r}: vertex {vertex}'s partner is "
                          f"{int(partner[vertex])}, whose partner is {int(partner[partner[vertex]])}: "
                          f"partners must come in pairs")
    return partner.astype(np.int64)


#: A colour map's blocks of DETAIL_BLOCK × DETAIL_BLOCK texels whose channels vary by more
#: than DETAIL_RANGE (of 255) within them hold detail (a brow hair, the lash line, the lip
#: border); smooth shading (a cheek's tint) varies by less over a block.
DETAIL_BLOCK = 8
DETAIL_RANGE = 3


def detail_triangles(texture: np.ndarray, triangles_uv: np.ndarray) -> np.ndarray:
    """(t,) bool: the triangles (their corners' texture coordinates, (t, 3, 2)) whose
    bounding box in the map, grown by a block, meets a block over which (with its
    neighbours) the map's colour varies by more than :data:`DETAIL_RANGE`; over the others
    the map is smooth, and their vertex colours' interpolation matches it."""
    height, width = texture.shape[:2]
    b = DETAIL_BLOCK
    rows, columns = -(-height // b), -(-width // b)
    padded = np.pad(texture.astype(np.int16), ((0, rows * b - height), (0, columns * b - width), (0, 0)),
                    mode="edge")
    blocks = padded.reshape(rows, b, columns, b, 3)
    # Each block with its eight neighbours, so a change on a block's edge counts too.
    high_ = _neighbourhood(blocks.max(axis=(1, 3)), np.maximum)
    low_ = _neighbourhood(blocks.min(axis=(1, 3)), np.minimum)
    busy = (high_ - low_).max(axis=2) > DETAIL_RANGE
    # Prefix sums: any busy block in a rectangle of blocks in O(1). A bounding box is grown
    # by one block each way (bilinear filtering reaches a texel beyond it).
    total = np.zeros((rows + 1, columns + 1), dtype=np.int64)
    total[1:, 1:] = busy.cumsum(axis=0).cumsum(axis=1)
    low, high = triangles_uv.min(axis=1), triangles_uv.max(axis=1)
    c0 = np.clip(np.floor(low[:, 0] * width / b).astype(int) - 1, 0, columns - 1)
    c1 = np.clip(np.floor(high[:, 0] * width / b).astype(int) + 1, 0, columns - 1)
    r0 = np.clip(np.floor(low[:, 1] * height / b).astype(int) - 1, 0, rows - 1)
    r1 = np.clip(np.floor(high[:, 1] * height / b).astype(int) + 1, 0, rows - 1)
    count = total[r1 + 1, c1 + 1] - total[r0, c1 + 1] - total[r1 + 1, c0] + total[r0, c0]
    return count > 0


def _neighbourhood(values: np.ndarray, combine) -> np.ndarray:
    """(rows, columns, k): ``combine`` (np.maximum or np.minimum) of each cell of ``values``
    and its eight neighbours (edges repeated)."""
    padded = np.pad(values, ((1, 1), (1, 1), (0, 0)), mode="edge")
    rows, columns = values.shape[:2]
    out = values.copy()
    for dy in range(3):
        for dx in range(3):
            out = combine(out, padded[dy:dy + rows, dx:dx + columns])
    return out


def sample_texture(texture: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """(n, 3) float in [0, 1]: ``texture`` (H, W, 3) uint8 sampled bilinearly at ``uv``
    (n, 2), texel centres at ((i + 0.5) / W, (j + 0.5) / H), clamped at the edges (as the
    renderer samples it)."""
    height, width = texture.shape[:2]
    x = np.clip(uv[:, 0] * width - 0.5, 0.0, width - 1.0)
    y = np.clip(uv[:, 1] * height - 0.5, 0.0, height - 1.0)
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    x1, y1 = np.minimum(x0 + 1, width - 1), np.minimum(y0 + 1, height - 1)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]
    t = texture.astype(float) / 255.0
    top = t[y0, x0] * (1 - fx) + t[y0, x1] * fx
    bottom = t[y1, x0] * (1 - fx) + t[y1, x1] * fx
    return top * (1 - fy) + bottom * fy


def _skin_texture(skin, vertex_count: int) -> tuple:
    """(texture or None, (V, 2) float32 uvs): the skin's colour map and its vertices'
    coordinates in it (the skin's vertices come first), -1 elsewhere; checked."""
    uvs = np.full((vertex_count, 2), -1.0, dtype=np.float32)
    texture = getattr(skin, "texture", None)
    coordinates = getattr(skin, "texture_uv", None)
    if texture is None and coordinates is None:
        return None, uvs
    if texture is None or coordinates is None:
        raise RenderError("the skin has a texture without texture coordinates, or coordinates "
                          "without a texture: give both or neither")
    texture = np.asarray(texture)
    coordinates = np.asarray(coordinates, dtype=float)
    if texture.ndim != 3 or texture.shape[2] != 3 or texture.dtype != np.uint8 or min(texture.shape[:2]) < 1:
        raise RenderError(f"the skin's texture must be an (H, W, 3) uint8 image, got "
                          f"{texture.dtype} of shape {texture.shape}")
    if coordinates.shape != (skin.node_count, 2):
        raise RenderError(f"the skin's texture coordinates must be ({skin.node_count}, 2), got "
                          f"shape {coordinates.shape}")
    outside = ~(np.isfinite(coordinates).all(axis=1) & (coordinates >= 0).all(axis=1)
                & (coordinates <= 1).all(axis=1))
    if outside.any():
        node = int(np.flatnonzero(outside)[0])
        s, t = coordinates[node]
        raise RenderError(f"the skin's texture coordinate of node {node} is ({s:g}, {t:g}): "
                          f"each must lie in [0, 1]")
    uvs[: skin.node_count] = coordinates
    return texture, uvs


#: Rest positions closer than this (cm) count as one point when finding coincident corners.
_COINCIDENT_CM = 1e-9


def _motion_identity(pose_matrix: sp.csr_matrix, rest_vertices: np.ndarray) -> np.ndarray:
    """(V,) int: equal for vertices that coincide at rest and move alike in every pose
    (equal rows of ``pose_matrix``), distinct otherwise."""
    key_position = np.round(rest_vertices / _COINCIDENT_CM).astype(np.int64)
    _, by_position = np.unique(key_position, axis=0, return_inverse=True)
    by_position = by_position.ravel()
    identity = np.arange(len(rest_vertices))
    order = np.argsort(by_position, kind="stable")
    bounds = np.concatenate([[0], np.flatnonzero(np.diff(by_position[order])) + 1, [len(order)]])
    indptr, indices, data = pose_matrix.indptr, pose_matrix.indices, pose_matrix.data
    # Among vertices at one point (rarely more than a pole's copies), group by pose row;
    # only the points of two or more (splitting all V into groups cost start-up 0.1 s).
    for k in np.flatnonzero(np.diff(bounds) > 1):
        group = order[bounds[k]:bounds[k + 1]]
        seen = {}
        for vertex in group:
            row = slice(indptr[vertex], indptr[vertex + 1])
            key = (indices[row].tobytes(), data[row].tobytes())
            identity[vertex] = seen.setdefault(key, vertex)
    return identity


def _always_degenerate(triangles: np.ndarray, identity: np.ndarray) -> np.ndarray:
    """(t,) bool: triangles two of whose corners are one moving point (zero area always)."""
    corners = identity[triangles]
    return ((corners[:, 0] == corners[:, 1]) | (corners[:, 1] == corners[:, 2])
            | (corners[:, 2] == corners[:, 0]))


def _is_closed_outward(triangles: np.ndarray, identity: np.ndarray,
                       rest_vertices: np.ndarray) -> bool:
    """Whether ``triangles`` (t, 3) form a closed surface wound outward: every edge (after
    merging coincident vertices that move alike) is used once in each direction, and the
    enclosed volume is positive."""
    if len(triangles) < 4:
        return False
    corners = identity[triangles].astype(np.int64)
    directed = np.concatenate([corners[:, [0, 1]], corners[:, [1, 2]], corners[:, [2, 0]]])
    base = int(identity.max()) + 1
    forward = np.unique(directed[:, 0] * base + directed[:, 1])
    if len(forward) != len(directed):
        return False  # an edge used twice in one direction: not consistently wound
    backward = np.unique(directed[:, 1] * base + directed[:, 0])
    if not np.array_equal(forward, backward):
        return False  # an edge without its opposite: a boundary
    points = rest_vertices[triangles]
    volume = np.einsum("ij,ij->i", points[:, 0], np.cross(points[:, 1], points[:, 2])).sum() / 6
    return bool(volume > 0)


def _skin_materials(skin) -> np.ndarray:
    """(n,) material index per skin node: ``lip`` for nodes of ``lip*`` regions, else skin."""
    materials = np.full(skin.node_count, MATERIALS.index("skin"))
    for name, tris in skin.regions.items():
        if name.startswith(_LIP_REGION_PREFIX):
            nodes = np.asarray(skin.triangles)[np.asarray(tris, dtype=np.int64)].ravel()
            materials[nodes] = MATERIALS.index("lip")
    return materials
