"""Camera views and framing.

Views
-----
``front``
    Looking along −Z at the face (the thesis's front view).
``side``
    The profile: the camera on the +X side (the viewer's right, the half the viseme files
    describe) looking along −X, so the face looks to the left of the picture.
``three-quarter``
    Between the two: the camera turned 35° from the front toward +X.
``both``
    Front (left half of the frame) and side (right half) side by side, as the thesis's
    figures show them.

Framing
-------
Computed once per renderer from the rest pose, so the camera never moves between frames.
Every rest vertex (skin, tongue, render-only parts) is allowed to move anywhere inside its
own box of :data:`POSE_MARGIN_CM` (room for the jaw dropping 1.5 cm and more, the lips
protruding or spreading): the framed set is the rest vertices swept over that box's eight
corners. Each view's perspective camera is aimed at the middle of that set as the view
sees it and pulled back until every point of it falls inside the viewport with
:data:`SCREEN_PADDING` to spare. Any pose that keeps each vertex within its margin box of
its rest position is therefore entirely in view, and the face sits centred.

Which vertices are framed depends on the view (:func:`framed_sets`): the front and
three-quarter views (:data:`FACE_VIEWS`) frame the face (the mask and what it holds: the
mouth stays as large as it was), and the top and back of the head, the hair and the neck run
out of the frame; the side view frames the whole head (:data:`HEAD_PARTS`) down to the
face's lowest framed point, so the back of the head is never cut off, and the neck runs out
of the frame's bottom.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..options import check_view

#: Growth of the rest-pose bounding box, cm, per side: (−x, +x, −y, +y, −z, +z).
#: Downward room covers a wide-open jaw (1.5 cm) with slack; forward room covers
#: protrusion (/u/, /w/); sideways room covers spreading (/i/).
POSE_MARGIN_CM = (0.6, 0.6, 2.2, 0.4, 0.4, 1.2)

#: Share of the half-viewport left empty around the framed box.
SCREEN_PADDING = 0.04

#: Vertical field of view, degrees: a long lens, so the face is barely foreshortened.
FIELD_OF_VIEW_DEG = 20.0

#: The render-only parts of the head behind the mask (lipscript/face/head.py): framed in
#: the side view only.
HEAD_PARTS = ("head", "hair", "ear.left", "ear.right")
#: The views that frame the face alone (the mouth's size on screen counts there).
FACE_VIEWS = ("front", "three-quarter")

#: Rotation of the camera about +Y away from the front view, degrees, per single view.
_YAW_DEG = {"front": 0.0, "three-quarter": 35.0, "side": 90.0}


@dataclass(frozen=True)
class Camera:
    """One perspective camera drawing into one viewport of the frame.

    Attributes
    ----------
    viewport : (x, y, width, height) int
        Pixels, GL convention (origin bottom left).
    view_matrix : (4, 4) float
        World (cm) to camera space.
    projection_matrix : (4, 4) float
        Camera space to clip space.
    """

    viewport: tuple
    view_matrix: np.ndarray
    projection_matrix: np.ndarray


def framing_points(points: np.ndarray) -> np.ndarray:
    """(m, 3) cm: the (k, 3) rest ``points`` moved to each corner of the pose margin box;
    only the corners of that set's convex hull, since every framing quantity (a projected
    extent, a distance that keeps a point in view) is largest at one of them."""
    low = -np.array(POSE_MARGIN_CM[0::2])
    high = np.array(POSE_MARGIN_CM[1::2])
    corners = np.array([[(low, high)[i][0], (low, high)[j][1], (low, high)[k][2]]
                        for i in (0, 1) for j in (0, 1) for k in (0, 1)])
    swept = (points[None, :, :] + corners[:, None, :]).reshape(-1, 3)
    return swept[_hull_vertices(swept)]


#: Bump when the meaning of the cached hull vertices changes.
_HULL_VERSION = "framing-hull-1"


def _hull_vertices(points: np.ndarray) -> np.ndarray:
    """(h,) sorted indices of the corners of the convex hull of ``points`` (n, 3) (all of
    them for a flat or tiny set), from the cache folder once computed: qhull and the import
    of SciPy's spatial module cost a warm start about 0.2 s of CPU, reading them 2 ms. The
    key is the points' bytes and SciPy's version."""
    import scipy

    from ..viseme import cache

    hasher = cache.KeyHasher()
    hasher.text(f"{_HULL_VERSION} scipy {scipy.__version__}")
    hasher.array(points)
    key = hasher.hexdigest()
    stored = cache.load(key)
    found = None if stored is None else stored.get("vertices")
    if (found is not None and found.ndim == 1 and found.dtype.kind == "i" and len(found)
            and found[0] >= 0 and found[-1] < len(points) and (np.diff(found) > 0).all()):
        return found
    from scipy.spatial import ConvexHull, QhullError

    try:
        vertices = np.sort(ConvexHull(points).vertices).astype(np.int64)
    except (QhullError, ValueError):  # flat or tiny sets: all of them
        return np.arange(len(points))
    cache.store(key, {"vertices": vertices})
    return vertices


def framed_sets(vertices: np.ndarray, blocks) -> tuple:
    """(face, head) rest vertices to frame, (k, 3) and (m, 3) cm, of a scene's ``vertices``
    (V, 3) and its draw ``blocks`` (each with ``name`` and a ``vertices`` slice): the face is
    every block but :data:`HEAD_PARTS`; the head adds those parts' vertices at or above the
    face's lowest point (the neck below it may leave the frame). Without head parts both
    are every vertex."""
    head = np.zeros(len(vertices), dtype=bool)
    for block in blocks:
        if block.name in HEAD_PARTS:
            head[block.vertices] = True
    face = vertices[~head]
    if not head.any() or not len(face):
        return vertices, vertices
    low = face[:, 1].min()
    extra = vertices[head]
    return face, np.vstack([face, extra[extra[:, 1] >= low]])


def cameras(view: str, size: tuple, points: np.ndarray, whole: np.ndarray | None = None) -> list:
    """The cameras that draw ``view`` into a frame of ``size`` = (width, height) pixels.

    ``points`` (k, 3) cm is the set that must stay in view in the front view
    (:func:`framing_points`), ``whole`` (default ``points``) the one in the side and
    three-quarter views.
    """
    check_view(view)
    width, height = size
    whole = points if whole is None else whole

    def fit(name, viewport):
        return _fit_camera(name, viewport, points if name in FACE_VIEWS else whole)

    if view == "both":
        left = width // 2
        return [fit("front", (0, 0, left, height)), fit("side", (left, 0, width - left, height))]
    return [fit(view, (0, 0, width, height))]


def _fit_camera(view: str, viewport: tuple, points: np.ndarray) -> Camera:
    yaw = math.radians(_YAW_DEG[view])
    # Camera axes in world coordinates; the camera looks along -backward.
    backward = np.array([math.sin(yaw), 0.0, math.cos(yaw)])
    up = np.array([0.0, 1.0, 0.0])
    right = np.cross(up, backward)
    rotation = np.stack([right, up, backward])  # rows: camera x, y, z in world coordinates

    local = points @ rotation.T  # (k, 3) in camera orientation
    aspect = viewport[2] / viewport[3]
    tan_y = math.tan(math.radians(FIELD_OF_VIEW_DEG) / 2) * (1 - SCREEN_PADDING)
    tan_x = tan_y * aspect
    # Aim at the middle of the extents, then re-aim at the middle of what the camera
    # actually sees (nearer points look larger), which centres the face on screen.
    aim = (local.min(axis=0) + local.max(axis=0)) / 2
    for _ in range(3):
        relative = local - aim
        # A point (x, y, z) seen from distance d along +z projects to x / (d - z): inside
        # the viewport when d >= z + |x| / tan_x (and likewise for y).
        distance = float(np.max(np.maximum(relative[:, 2] + np.abs(relative[:, 0]) / tan_x,
                                           relative[:, 2] + np.abs(relative[:, 1]) / tan_y)))
        seen = relative[:, :2] / (distance - relative[:, 2:3])
        aim[:2] += (seen.min(axis=0) + seen.max(axis=0)) / 2 * distance
    relative = local - aim
    distance = float(np.max(np.maximum(relative[:, 2] + np.abs(relative[:, 0]) / tan_x,
                                       relative[:, 2] + np.abs(relative[:, 1]) / tan_y)))
    eye = rotation.T @ aim + backward * distance

    view_matrix = np.eye(4)
    view_matrix[:3, :3] = rotation
    view_matrix[:3, 3] = -rotation @ eye

    depth = distance - relative[:, 2]  # distance of every framed point in front of the camera
    near = max(depth.min() * 0.8, 0.01 * distance)
    far = depth.max() * 1.25
    return Camera(viewport, view_matrix, perspective(FIELD_OF_VIEW_DEG, aspect, near, far))


def screen_rectangles(cameras_: list, points: np.ndarray, size: tuple, slack: int) -> list:
    """Per camera, the pixel rectangle (x, y, width, height), GL convention, that holds the
    projection of every ``points`` (k, 3) cm, grown by ``slack`` pixels and kept inside the
    camera's viewport: outside it a frame shows only the background."""
    homogeneous = np.hstack([points, np.ones((len(points), 1))])
    rectangles = []
    for camera in cameras_:
        clip = homogeneous @ (camera.projection_matrix @ camera.view_matrix).T
        ndc = clip[:, :2] / clip[:, 3:4]
        x0, y0, width, height = camera.viewport
        pixels = (ndc + 1) / 2 * [width, height] + [x0, y0]
        low = np.maximum(np.floor(pixels.min(axis=0)) - slack, [x0, y0]).astype(int)
        high = np.minimum(np.ceil(pixels.max(axis=0)) + slack,
                          [x0 + width, y0 + height]).astype(int)
        rectangles.append((int(low[0]), int(low[1]), int(high[0] - low[0]),
                           int(high[1] - low[1])))
    return rectangles


def perspective(fov_y_deg: float, aspect: float, near: float, far: float) -> np.ndarray:
    """(4, 4) OpenGL perspective projection (right-handed camera looking along −Z)."""
    f = 1.0 / math.tan(math.radians(fov_y_deg) / 2)
    matrix = np.zeros((4, 4))
    matrix[0, 0] = f / aspect
    matrix[1, 1] = f
    matrix[2, 2] = (far + near) / (near - far)
    matrix[2, 3] = 2 * far * near / (near - far)
    matrix[3, 2] = -1.0
    return matrix
