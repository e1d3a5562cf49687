"""Where a frame may hold an edge: the tiles the edge filter (``normal``) runs over.

The edge filter (:file:`shaders/fxaa.frag`) changes a pixel only where the luma of its cross
of neighbours varies by more than its threshold; everywhere else it writes the pixel as it
was. On a software rasteriser it costs the same for every pixel it covers (both sides of
its branch run under a lane mask), and with the whole head in the frame its rectangle held
three quarters of a 640×480 frame, of which 4 % are edge pixels. So the frame is copied as
drawn and the filter runs only over the tiles that may hold an edge, found from the posed
vertices (docs/render.md "The edge filter's tiles"):

- each *detail* mesh (eyes, lids, lashes, ears: small, full of edges) marks the tiles of
  its box in this frame (the renderer's block boxes, turned with the head); the meshes
  inside the mouth (:data:`MOUTH_PARTS`) only within the lips' box, through whose opening
  they are seen;
- on the large smooth meshes (:data:`SMOOTH_BLOCKS`: the skin, the head, the hair) a
  triangle marks the tiles its screen box meets (grown by :data:`PAD_PIXELS`) when it
  lies near the contour in this frame (a corner seen nearly edge-on, the unit normal's
  component along the line of sight under :data:`CONTOUR_COSINE`, or corners facing both
  ways: the silhouette of the head, the jaw over the neck, the nose's wings, the ear's
  folds), or, unless it faces away, when it lies over detail of the skin's colour map
  (brows, lash line), on a material's border (the lips'), on the smooth meshes' open
  boundary (the hairline, the lips' slit, the eyes' openings), or when its corner
  colours change by more than :data:`COLOUR_STEP` a pixel across its box.

A triangle's inside is interpolated (colour, normal), so only these can hold an edge.
The rigid triangles that can come near the contour or face the camera within a turn of
:data:`MAX_TURN_DEG` are chosen once per view; a frame turned further looks at all.
Smooth triangles wider than :data:`LARGEST_TILES` tiles are left out (on the default head,
the dark lining inside it, seen only through the mouth). Checked against the filter over
the whole rectangle: the same pixels over the benchmark sentence in every view
(tests/test_render_edge_tiles.py). The search costs the calling thread a few ms a frame
whatever the size, so it runs for frames of :data:`MIN_PIXELS` or more.
"""

from __future__ import annotations

import numpy as np

from .occlusion import BOX_CORNERS
from .scene import MATERIALS

#: Meshes whose inside is smooth: only their contour, boundary and colour changes mark tiles.
SMOOTH_BLOCKS = ("skin", "head", "hair")

#: |n · v| under which a smooth mesh's vertex is near its contour (n unit normal, v unit
#: line of sight): the contour lies where it crosses zero.
CONTOUR_COSINE = 0.12

#: Luma (sRGB, Rec. 601 weights) a pixel by which a triangle's corner colours must change
#: across its screen box to mark it: a third of the filter's lowest edge contrast (0.0312).
COLOUR_STEP = 0.01

#: Largest head turn, degrees, for which the rigid triangles chosen at rest are all that
#: may mark tiles; a frame turned further looks at every triangle.
MAX_TURN_DEG = 12.0

#: Names of the meshes inside the mouth (seen only through the lips' opening).
MOUTH_PARTS = ("mouth.", "gum.", "teeth.", "tongue")

_LUMA = np.array([0.299, 0.587, 0.114])


#: Frames of fewer pixels filter the whole rectangle of the drawn meshes: the tiles' search
#: costs the calling thread a few ms a frame whatever the size, about what it saves the
#: rasteriser at 640×480 (measured, docs/render.md); at 1280×720 it saves 11 % of the CPU.
MIN_PIXELS = 600_000

#: Pixels by which a triangle's screen box is grown: the pixel beside an edge sees it too.
PAD_PIXELS = 2

#: Widest screen box of a smooth mesh's triangle that marks tiles, in tiles.
LARGEST_TILES = 6


def tile_pixels(size: tuple) -> int:
    """Tile side in pixels for a (width, height) frame: 8 at every size (smaller tiles
    filter fewer pixels but make more rectangles; 8 left 28 % of a 1280×720 front frame)."""
    return 8


class EdgeTiles:
    """The tile rectangles a frame's edge filter runs over.

    Parameters
    ----------
    scene : lipscript.render.scene.Scene
    cameras : list of lipscript.render.camera.Camera
        The views drawn into the frame.
    size : (width, height)
        Pixels of the output frame.
    """

    def __init__(self, scene, cameras, size):
        self._cameras = cameras
        self.size = size
        self.tile = tile_pixels(size)
        self.grid = (-(-size[1] // self.tile), -(-size[0] // self.tile))  # rows, columns
        marks, steps, smooth = _static_marks(scene)
        triangles = scene.triangles.astype(np.int64)
        #: The detail meshes (indices into the scene's blocks): each marks the tiles of
        #: its screen box; the mouth's inside only within the lips' box (it is seen
        #: through their opening).
        detail = [i for i, b in enumerate(scene.blocks)
                  if b.count and b.name not in SMOOTH_BLOCKS]
        self._detail = [i for i in detail if not scene.blocks[i].name.startswith(MOUTH_PARTS)]
        self._mouth = [i for i in detail if scene.blocks[i].name.startswith(MOUTH_PARTS)]
        self._lips = np.flatnonzero(scene.materials == MATERIALS.index("lip"))
        self._smooth = triangles[smooth]          # (S, 3) vertex indices
        self._marked = marks[smooth]              # (S,) marked unless facing away
        self._steps = steps[smooth]               # (S,) luma range of the corner colours
        # Triangles whose corners a pose moves or turns: candidates in every frame.
        self._moving = scene.dynamic[self._smooth].any(axis=1)
        self._candidates = None                   # per camera, from the first frame

    def rectangles(self, positions: np.ndarray, normals: np.ndarray, head, bounds: list,
                   boxes: np.ndarray) -> list:
        """(x, y, width, height) pixel rectangles (GL convention, bottom-left origin) that
        hold every tile that may show an edge, for the (V, 3) posed ``positions`` (cm) and
        unit ``normals`` in the head's frame, the head turned by ``head`` ((4, 4), or None:
        at rest); within ``bounds``, each view's rectangle of the drawn meshes; ``boxes``
        (B, 2, 3) cm, a box holding each block in this frame (turned with the head)."""
        if self._candidates is None:
            self._candidates = [self._choose(camera, positions, normals)
                                for camera in self._cameras]
        turned = head is not None and _turn_degrees(head) > MAX_TURN_DEG
        marked = np.zeros(self.grid, dtype=bool)
        for camera, bound, (vertices, local, index) in zip(self._cameras, bounds,
                                                           self._candidates):
            if turned:  # beyond the turn the candidates allow for: every triangle
                vertices, local = np.arange(len(positions)), self._smooth
                index = np.arange(len(self._smooth))
            points, directions = positions[vertices], normals[vertices]
            if head is not None:
                rotation = head[:3, :3].T.astype(points.dtype)
                points, directions = points @ rotation + head[:3, 3], directions @ rotation
            eye = -camera.view_matrix[:3, :3].T @ camera.view_matrix[:3, 3]
            sight = eye - points
            cosines = (np.einsum("ij,ij->i", directions, sight)
                       / np.maximum(np.sqrt(np.einsum("ij,ij->i", sight, sight)), 1e-9))
            # Near the contour: a corner seen nearly edge-on, or corners facing both ways
            # (corner by corner: numpy's reductions over an axis of 3 are slow).
            a, b, c = (cosines[local[:, k]] for k in range(3))
            low, high = np.minimum(np.minimum(a, b), c), np.maximum(np.maximum(a, b), c)
            near = np.minimum(np.minimum(abs(a), abs(b)), abs(c)) < CONTOUR_COSINE
            contour = near | ((low < 0) & (high > 0))
            # A triangle facing away at every corner lies behind the head's front (the back
            # of the head, the nape's hairline): only the contour's may show.
            chosen = contour | (self._marked[index] & (high >= 0))
            pixels = _screen(camera, points)
            view = _covered(self.grid, self.tile, pixels, local[chosen],
                            np.where(contour, np.inf, self._steps[index])[chosen])
            for block in self._detail:
                view |= _box_tiles(self.grid, self.tile, _box_pixels(camera, boxes[block]))
            lips = (_box_tiles(self.grid, self.tile,
                               _screen(camera, _turned(positions[self._lips], head)))
                    if len(self._lips) else True)  # a face without lips: the parts' boxes
            for block in self._mouth:
                view |= _box_tiles(self.grid, self.tile, _box_pixels(camera, boxes[block])) & lips
            marked |= view & _rectangle_mask(self.grid, self.tile, bound)
        return _runs(marked, self.tile, self.size)

    def _choose(self, camera, positions, normals) -> tuple:
        """(vertices, triangles in them, indices into the smooth triangles) of the smooth
        triangles that may mark tiles in some frame seen by ``camera``: every one a pose
        moves, and those of the rigid ones whose cosines at rest come within the largest
        turn's reach (:data:`MAX_TURN_DEG`) of the contour or of facing the camera."""
        eye = -camera.view_matrix[:3, :3].T @ camera.view_matrix[:3, 3]
        sight = eye - positions
        cosines = (np.einsum("ij,ij->i", normals, sight)
                   / np.maximum(np.linalg.norm(sight, axis=1), 1e-9))[self._smooth]
        reach = np.sin(np.radians(MAX_TURN_DEG)) + 0.05  # + the line of sight's own change
        low, high = cosines.min(axis=1), cosines.max(axis=1)
        near = (np.abs(cosines).min(axis=1) < CONTOUR_COSINE + reach) | ((low < reach) & (high > -reach))
        keep = self._moving | near | (self._marked & (high >= -reach))
        index = np.flatnonzero(keep)
        vertices, local = np.unique(self._smooth[index], return_inverse=True)
        return vertices, local.reshape(-1, 3), index


def _turn_degrees(head: np.ndarray) -> float:
    """The angle of the rotation in the (4, 4) rigid transform ``head``, degrees."""
    return float(np.degrees(np.arccos(np.clip((np.trace(head[:3, :3]) - 1) / 2, -1.0, 1.0))))


def _turned(points: np.ndarray, head) -> np.ndarray:
    return points if head is None else points @ head[:3, :3].T.astype(points.dtype) + head[:3, 3]


def _box_pixels(camera, box: np.ndarray) -> np.ndarray:
    """(8, 2) pixel positions of the corners of ``box`` (2, 3) cm."""
    corners = box[0] + BOX_CORNERS * (box[1] - box[0])
    return _screen(camera, corners)


def _screen(camera, points: np.ndarray) -> np.ndarray:
    """(V, 2) pixel positions (GL convention) of ``points`` (V, 3) cm; NaN behind the eye."""
    matrix = (camera.projection_matrix @ camera.view_matrix).astype(points.dtype)
    clip = points @ matrix[:, :3].T + matrix[:, 3]
    w = np.where(clip[:, 3] > 1e-6, clip[:, 3], np.nan)
    x0, y0, width, height = camera.viewport
    return (clip[:, :2] / w[:, None] + 1) / 2 * np.array([width, height], points.dtype) + [x0, y0]


def _box_tiles(grid: tuple, tile: int, pixels: np.ndarray) -> np.ndarray:
    """(rows, columns) bool: the tiles of the screen box of ``pixels`` (k, 2), grown by
    :data:`PAD_PIXELS`."""
    mask = np.zeros(grid, dtype=bool)
    if not np.isfinite(pixels).all():
        pixels = pixels[np.isfinite(pixels).all(axis=1)]
    if not len(pixels):
        return mask
    low = np.floor((pixels.min(axis=0) - PAD_PIXELS) / tile).astype(int)
    high = np.floor((pixels.max(axis=0) + PAD_PIXELS) / tile).astype(int) + 1
    mask[max(low[1], 0):max(high[1], 0), max(low[0], 0):max(high[0], 0)] = True
    return mask


def _covered(grid: tuple, tile: int, pixels: np.ndarray, triangles: np.ndarray,
             steps: np.ndarray) -> np.ndarray:
    """(rows, columns) bool: the tiles that meet the screen box of any of ``triangles``
    (t, 3), grown by :data:`PAD_PIXELS` (a pixel beside an edge sees it). Boxes wider than
    :data:`LARGEST_TILES` tiles are left out: on the default head they are the dark lining
    inside the head, seen only through the mouth (whose box is marked). ``steps`` (t,):
    the luma range of each triangle's corner colours (inf: always marked), kept only where
    it changes by more than :data:`COLOUR_STEP` a pixel across the triangle's box."""
    rows, columns = grid
    # Corner by corner: numpy's reductions over an axis of 3 are slow.
    a, b, c = (pixels[triangles[:, k]] for k in range(3))        # (t, 2) each
    low, high = np.minimum(np.minimum(a, b), c), np.maximum(np.maximum(a, b), c)
    extent = (high - low).max(axis=1)
    keep = (np.isfinite(low[:, 0]) & np.isfinite(low[:, 1]) & (extent <= LARGEST_TILES * tile)
            & (steps > COLOUR_STEP * np.maximum(extent, 1.0)))
    low = np.floor((low[keep] - PAD_PIXELS) / tile).astype(int)
    high = np.floor((high[keep] + PAD_PIXELS) / tile).astype(int)
    c0, r0 = np.clip(low[:, 0], 0, columns), np.clip(low[:, 1], 0, rows)
    c1, r1 = np.clip(high[:, 0] + 1, 0, columns), np.clip(high[:, 1] + 1, 0, rows)
    inside = (c1 > c0) & (r1 > r0)
    # A difference array: +1 at each box's first corner, -1 past its ends; sums mark it.
    r0, r1, c0, c1 = r0[inside], r1[inside], c0[inside], c1[inside]
    cells = (rows + 1) * (columns + 1)
    counts = (np.bincount(r0 * (columns + 1) + c0, minlength=cells)
              + np.bincount(r1 * (columns + 1) + c1, minlength=cells)
              - np.bincount(r0 * (columns + 1) + c1, minlength=cells)
              - np.bincount(r1 * (columns + 1) + c0, minlength=cells))
    return counts.reshape(rows + 1, columns + 1).cumsum(axis=0).cumsum(axis=1)[:rows, :columns] > 0


def _static_marks(scene) -> tuple:
    """(T,) arrays: whether a smooth mesh's triangle may mark its tiles in any frame
    (unless facing away), its corner colours' luma range (inf where it must mark them:
    over the map's detail, a material's border, an open boundary; 0 elsewhere), and
    whether it is a smooth mesh's."""
    marks = np.zeros(scene.triangle_count, dtype=bool)
    steps = np.zeros(scene.triangle_count)
    smooth = np.zeros(scene.triangle_count, dtype=bool)
    luma = scene.colors.astype(float) @ _LUMA
    for block in scene.blocks:
        if block.count and block.name in SMOOTH_BLOCKS:
            span = slice(block.first, block.first + block.count)
            smooth[span] = True
            triangles = scene.triangles[span].astype(np.int64)
            step = np.ptp(luma[triangles], axis=1)
            step[np.ptp(scene.materials[triangles], axis=1) > 0] = np.inf
            step[block.count - block.mapped:] = np.inf  # over the colour map's detail
            marks[span] = step > 0
            steps[span] = step
    # Open boundaries of the smooth meshes taken together, vertices at one place counted
    # as one: the face's shell joins the head's without one; the hairline, the lips' slit
    # and the eyes' openings are.
    triangles = scene.triangles[smooth].astype(np.int64)
    _, place = np.unique(np.round(scene.rest_vertices / 1e-3).astype(np.int64), axis=0,
                         return_inverse=True)
    place = place.ravel()
    boundary = np.isin(place[triangles], _boundary_vertices(place[triangles])).any(axis=1)
    marks[np.flatnonzero(smooth)[boundary]] = True
    steps[np.flatnonzero(smooth)[boundary]] = np.inf
    # The contour's triangles are marked whatever their colours.
    return marks, steps, smooth


def _boundary_vertices(triangles: np.ndarray) -> np.ndarray:
    """Vertices on edges that only one of ``triangles`` (t, 3) uses (an open boundary)."""
    edges = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    edges.sort(axis=1)
    unique, counts = np.unique(edges, axis=0, return_counts=True)
    return np.unique(unique[counts == 1])


def _rectangle_mask(grid: tuple, tile: int, rectangle) -> np.ndarray:
    """(rows, columns) bool: the tiles that meet the pixel ``rectangle`` (x, y, w, h)."""
    x, y, width, height = rectangle
    rows, columns = grid
    mask = np.zeros(grid, dtype=bool)
    if width <= 0 or height <= 0:
        return mask
    mask[y // tile:min(rows, -(-(y + height) // tile)),
         x // tile:min(columns, -(-(x + width) // tile))] = True
    return mask


def _runs(marked: np.ndarray, tile: int, size: tuple) -> list:
    """Pixel rectangles covering the ``marked`` tiles: each row's runs of marked tiles,
    runs of the same columns in consecutive rows joined, clipped to the frame."""
    rectangles = []
    open_runs = {}  # (first column, end column) -> [first row, end row]
    padded = np.zeros((marked.shape[0], marked.shape[1] + 2), dtype=np.int8)
    padded[:, 1:-1] = marked
    for row in range(marked.shape[0] + 1):
        runs = set()
        if row < marked.shape[0]:
            change = np.flatnonzero(np.diff(padded[row]))
            runs = set(zip(change[0::2].tolist(), change[1::2].tolist()))
        for run in list(open_runs):
            if run in runs:
                open_runs[run][1] = row + 1
            else:
                rectangles.append((run, open_runs.pop(run)))
        for run in runs - set(open_runs):
            open_runs[run] = [row, row + 1]
    out = []
    for (c0, c1), (r0, r1) in sorted(rectangles, key=lambda item: (item[1][0], item[0][0])):
        x0, y0 = c0 * tile, r0 * tile
        x1, y1 = min(c1 * tile, size[0]), min(r1 * tile, size[1])
        out.append((x0, y0, x1 - x0, y1 - y0))
    return out
