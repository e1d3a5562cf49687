"""Posing on the GPU: pose columns uploaded once, one weight vector per frame.

A frame of a :class:`~lipscript.motion.Motion` is ``rest + Σ_j w_j D_j`` over the nodes;
every drawn vertex is a fixed linear map of the nodes (:mod:`.scene`), so its displacement
under column j is ``pose_matrix @ D_j``, precomputed once per basis. The GPU keeps, in
*texel order* (one texel per vertex, :class:`TexelLayout`):

- the drawn rest positions and each column's drawn displacements (a texture array, one
  layer per column, dynamic vertices only: the static ones never move);
- per frame, the posed positions: a pass over the dynamic texels adds the frame's non-zero
  weights times their layers (sent as a list of (layer, weight) pairs per texel row, each
  row's list holding only the columns that move one of its vertices, the pass drawn a row
  at a time);
- per frame, the smooth normals: a pass over the dynamic texels sums the area-weighted
  normals of each vertex's triangles (its *fan*: the pairs of other corners, counter-
  clockwise), the formula :meth:`.scene.Scene.vertex_normals` evaluates on the CPU.

The passes are fragment passes over a rectangle of texels, which a software rasteriser
spreads over all its threads. The draw pass reads positions and normals by texel.

A pose given as node positions (``Renderer.render``) skips the weights: its drawn positions
are computed on the CPU (one sparse product) and written into the same texture.
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl
import numpy as np

from ..errors import RenderError
from .occlusion import column_extents

#: Texels per row of the vertex textures.
TEXEL_ROW = 1024


@dataclass(frozen=True, eq=False)
class TexelLayout:
    """Where each drawn vertex lives in the vertex textures.

    Dynamic vertices take texels ``0 .. M-1`` (rows ``0 .. dynamic_rows-1``); static ones
    start on the next whole row, so a pass over the dynamic rows never writes them.

    Attributes
    ----------
    width : int
        Texels per row.
    dynamic_vertices : (M,) int
        The dynamic vertices in texel order.
    texel_of_vertex : (V,) int32
        Texel index of every drawn vertex.
    dynamic_rows, rows : int
        Rows holding dynamic vertices; rows in all.
    """

    width: int
    dynamic_vertices: np.ndarray
    static_vertices: np.ndarray
    texel_of_vertex: np.ndarray
    dynamic_rows: int
    rows: int

    @property
    def static_start(self) -> int:
        return self.dynamic_rows * self.width


def texel_layout(scene, width: int | None = None) -> TexelLayout:
    """Dynamic vertices first, then the static ones from the next whole row; ``width``
    texels a row (None: :data:`TEXEL_ROW`)."""
    width = TEXEL_ROW if width is None else width
    dynamic = np.flatnonzero(scene.dynamic)
    static = np.flatnonzero(~scene.dynamic)
    dynamic_rows = max(1, -(-len(dynamic) // width))
    static_rows = -(-len(static) // width)
    texel = np.empty(scene.vertex_count, dtype=np.int32)
    texel[dynamic] = np.arange(len(dynamic))
    texel[static] = dynamic_rows * width + np.arange(len(static))
    return TexelLayout(width, dynamic, static, texel, dynamic_rows, dynamic_rows + static_rows)


def _rows_of(values: np.ndarray, width: int, rows: int, channels: int) -> np.ndarray:
    """(rows, width, channels) float32: ``values`` (k, c) laid out row by row, zero-padded."""
    out = np.zeros((rows * width, channels), dtype=np.float32)
    out[: len(values), : values.shape[1]] = values
    return out.reshape(rows, width, channels)


def fans(scene, layout: TexelLayout) -> tuple:
    """Each dynamic vertex's triangles as pairs of texels.

    Returns ``(first, pairs)``: ``first`` (M + 1,) int32, the pairs of dynamic texel t are
    ``pairs[first[t]:first[t + 1]]``; ``pairs`` (P, 2) int32, the other two corners (a, b)
    of each triangle (v, a, b) in its winding order, so ``(a − v) × (b − v)`` is the
    triangle's area-weighted normal (twice its area).
    """
    triangles = scene.triangles.astype(np.int64)
    texel = layout.texel_of_vertex
    corner = np.concatenate([triangles[:, 0], triangles[:, 1], triangles[:, 2]])
    other_a = np.concatenate([triangles[:, 1], triangles[:, 2], triangles[:, 0]])
    other_b = np.concatenate([triangles[:, 2], triangles[:, 0], triangles[:, 1]])
    own = texel[corner]
    keep = own < len(layout.dynamic_vertices)
    own, other_a, other_b = own[keep], texel[other_a[keep]], texel[other_b[keep]]
    order = np.argsort(own, kind="stable")
    counts = np.bincount(own, minlength=len(layout.dynamic_vertices))
    first = np.concatenate([[0], np.cumsum(counts)]).astype(np.int32)
    pairs = np.stack([other_a[order], other_b[order]], axis=1).astype(np.int32)
    return first, pairs


class GpuPose:
    """The vertex textures and the posing passes of one renderer.

    ``slots`` sets of position/normal textures let a frame be posed while the previous
    one is still being drawn (a GPU, or a software rasteriser's threads, work ahead).
    """

    def __init__(self, ctx: moderngl.Context, scene, programs: dict, slots: int = 2):
        self._ctx = ctx
        self.scene = scene
        self.layout = layout = texel_layout(scene)
        size = (layout.width, layout.rows)
        self._objects = []

        rest = scene.rest_vertices
        rest_normals = scene.vertex_normals(rest)
        by_texel_positions = np.zeros((layout.rows * layout.width, 4), np.float32)
        by_texel_normals = np.zeros((layout.rows * layout.width, 4), np.float32)
        by_texel_positions[layout.texel_of_vertex, :3] = rest
        by_texel_normals[layout.texel_of_vertex, :3] = rest_normals
        self._rest = self._texture(size, 4, by_texel_positions)

        self.positions = []
        self.normals = []
        self._position_fbos = []
        self._normal_fbos = []
        for _ in range(slots):
            positions = self._texture(size, 4, by_texel_positions)
            normals = self._texture(size, 4, by_texel_normals)
            self.positions.append(positions)
            self.normals.append(normals)
            self._position_fbos.append(self._keep(ctx.framebuffer([positions])))
            self._normal_fbos.append(self._keep(ctx.framebuffer([normals])))

        first, pairs = fans(scene, layout)
        counts = np.diff(first)
        # Pair k of dynamic texel (x, y) sits at (x, y + k · dynamic_rows), as the texel
        # coordinates (ax, ay, bx, by) of its two other corners: the pass indexes it
        # without integer division (which a software rasteriser does lane by lane).
        depth = max(1, int(counts.max(initial=0)))
        slot = np.repeat(np.arange(len(counts)), counts)
        order = np.arange(len(pairs)) - np.repeat(first[:-1], counts)  # k within its fan
        texels = layout.width * layout.dynamic_rows
        by_slot = np.zeros((depth * texels, 4), np.int32)
        width = layout.width
        by_slot[order * texels + slot] = np.stack(
            [pairs[:, 0] % width, pairs[:, 0] // width, pairs[:, 1] % width, pairs[:, 1] // width],
            axis=1)
        self._fans = self._texture((layout.width, layout.dynamic_rows), 1,
                                   _rows_of(counts[:, None], layout.width, layout.dynamic_rows, 1)
                                   .astype(np.int32), dtype="i4")
        self._pairs = self._texture((layout.width, layout.dynamic_rows * depth), 4,
                                    by_slot.reshape(layout.dynamic_rows * depth, layout.width, 4),
                                    dtype="i4")

        self._pose_program = programs["pose"]
        self._normal_program = programs["normals"]
        self._normal_program["u_rows"].value = layout.dynamic_rows
        # One rectangle over the dynamic rows (clip space); both passes draw it.
        quad = np.array([-1, -1, 1, -1, -1, 1, 1, 1], dtype=np.float32)
        self._quad = self._keep(ctx.buffer(quad.tobytes()))
        self._pose_quad = self._keep(ctx.vertex_array(self._pose_program,
                                                      [(self._quad, "2f", "in_corner")]))
        self._normal_quad = self._keep(ctx.vertex_array(self._normal_program,
                                                        [(self._quad, "2f", "in_corner")]))
        self._columns = None
        self._active = None
        self._moves_row = None
        self.basis = None
        self.column_extents = None

    # -- objects -------------------------------------------------------------------------
    def _keep(self, obj):
        self._objects.append(obj)
        return obj

    def _texture(self, size, components, data, dtype="f4"):
        texture = self._ctx.texture(size, components, np.ascontiguousarray(data).tobytes(),
                                    dtype=dtype)
        texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
        texture.repeat_x = texture.repeat_y = False
        return self._keep(texture)

    @property
    def column_bytes(self) -> int:
        """GPU memory of the uploaded pose columns, bytes (0 before :meth:`use_basis`)."""
        if self._columns is None:
            return 0
        width, height, layers = self._columns.size
        return width * height * layers * 3 * 4

    # -- the basis -----------------------------------------------------------------------
    def use_basis(self, basis) -> None:
        """Upload the drawn displacements of every column of ``basis`` (a
        :class:`~lipscript.motion.basis.PoseBasis` over this face's nodes)."""
        scene, layout = self.scene, self.layout
        if basis.node_count != scene.node_count:
            raise RenderError(f"the motion's basis has {basis.node_count} nodes, the face "
                              f"{scene.node_count}")
        if not np.isfinite(basis.columns).all():
            raise RenderError("the motion's basis has a non-finite displacement")
        if not np.allclose(basis.rest, scene.rest_positions, rtol=0, atol=1e-9):
            raise RenderError("the motion's basis was solved on another face (its rest "
                              "positions differ)")
        count = basis.column_count
        limit = int(self._ctx.info.get("GL_MAX_ARRAY_TEXTURE_LAYERS", 256))
        if count > limit:
            raise RenderError(f"the motion has {count} pose columns; this OpenGL driver holds "
                              f"at most {limit}")
        self.release_basis()
        # Drawn displacement of the dynamic vertices under each column: (J, M, 3).
        pose = scene.pose_matrix[layout.dynamic_vertices]
        # One sparse product over all columns at once: (M, N) @ (N, J·3).
        by_node = np.ascontiguousarray(np.asarray(basis.columns).transpose(1, 0, 2))
        drawn = (pose @ by_node.reshape(basis.node_count, 3 * count)).reshape(
            len(layout.dynamic_vertices), count, 3).transpose(1, 0, 2)
        texels = layout.width * layout.dynamic_rows
        data = np.zeros((max(count, 1), texels, 3), np.float32)
        data[:count, : drawn.shape[1]] = drawn
        self.column_extents = column_extents(scene, layout.dynamic_vertices, drawn)
        # (J, rows) bool: column j moves a vertex of texel row r.
        moves = np.zeros((count, texels), bool)
        moves[:, : drawn.shape[1]] = (drawn != 0).any(axis=2)
        self._moves_row = moves.reshape(count, layout.dynamic_rows, layout.width).any(axis=2)
        self._columns = self._ctx.texture_array(
            (layout.width, layout.dynamic_rows, max(count, 1)), 3, data.tobytes(), dtype="f4")
        self._columns.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self._active = self._ctx.texture((max(count, 1), layout.dynamic_rows), 2, dtype="f4")
        self._active.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self.basis = basis

    def release_basis(self) -> None:
        for texture in (self._columns, self._active):
            if texture is not None:
                texture.release()
        self._columns = self._active = self.basis = self.column_extents = None
        self._moves_row = None

    # -- per frame -----------------------------------------------------------------------
    def pose_weights(self, slot: int, weights: np.ndarray) -> None:
        """Posed positions of the (J,) ``weights`` into slot ``slot``'s position texture.

        Each texel row sums only the non-zero weights of the columns that move one of its
        vertices (``_moves_row``), in column order: the others would add exactly zero
        there. Over the benchmark sentence a frame has about 50 non-zero weights, but a
        row sees about 11 of them (the tongue's columns move one row), so the pass fetches
        a quarter of the layers it would over all rows."""
        layout = self.layout
        active = np.flatnonzero(weights)
        rows = self._moves_row[active].T  # (R, K): row r sums active column k
        counts = rows.sum(axis=1)
        entries = np.zeros((layout.dynamic_rows, max(int(counts.max(initial=0)), 1), 2),
                           np.float32)
        row, k = np.nonzero(rows)  # row-major: each row's columns in increasing order
        slot_in_row = np.arange(len(row)) - np.repeat(np.cumsum(counts) - counts, counts)
        entries[row, slot_in_row, 0] = active[k]
        entries[row, slot_in_row, 1] = weights[active[k]]
        self._active.write(entries.tobytes(), viewport=(0, 0, entries.shape[1], entries.shape[0]))
        self._rest.use(0)
        self._columns.use(1)
        self._active.use(2)
        program = self._pose_program
        framebuffer = self._position_fbos[slot]
        framebuffer.use()
        self._ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        for r, count in enumerate(counts.tolist()):
            # Every row is drawn: one no column moves is copied from the rest.
            framebuffer.viewport = (0, r, layout.width, 1)
            program["u_row"].value = r
            program["u_active_count"].value = count
            self._pose_quad.render(moderngl.TRIANGLE_STRIP)

    def pose_vertices(self, slot: int, vertices: np.ndarray) -> None:
        """Write (V, 3) drawn positions, cm, into slot ``slot``'s position texture."""
        layout = self.layout
        data = _rows_of(vertices[layout.dynamic_vertices], layout.width, layout.dynamic_rows, 4)
        self.positions[slot].write(data.tobytes(),
                                   viewport=(0, 0, layout.width, layout.dynamic_rows))

    def compute_normals(self, slot: int) -> None:
        """Smooth normals of slot ``slot``'s posed positions into its normal texture."""
        self.positions[slot].use(0)
        self._fans.use(1)
        self._pairs.use(2)
        self._run(self._normal_fbos[slot], self._normal_quad)

    def read(self, slot: int) -> tuple:
        """(positions, normals) of slot ``slot`` as the GPU holds them: two (V, 3) float32
        arrays in vertex order (for checks; a frame never needs them on the CPU)."""
        texel = self.layout.texel_of_vertex
        out = []
        for texture in (self.positions[slot], self.normals[slot]):
            data = np.frombuffer(texture.read(), dtype=np.float32).reshape(-1, 4)
            out.append(data[texel, :3].copy())
        return tuple(out)

    def _run(self, framebuffer, quad) -> None:
        framebuffer.use()
        framebuffer.viewport = (0, 0, self.layout.width, self.layout.dynamic_rows)
        self._ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        quad.render(moderngl.TRIANGLE_STRIP)

    def release(self) -> None:
        self.release_basis()
        for obj in reversed(self._objects):
            obj.release()
        self._objects.clear()
