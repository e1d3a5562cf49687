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
The axis-aligned box around every rest vertex (skin, tongue, render-only parts) is grown by
:data:`POSE_MARGIN_CM` (room for the jaw dropping 1.5 cm and more, the lips protruding
or spreading) and each view's perspective camera is pulled back until all eight corners
of that box fall inside its viewport with :data:`SCREEN_PADDING` to spare. Any pose whose
vertices stay inside the grown box is therefore entirely in view.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import RenderError

VIEWS = ("front", "side", "both", "three-quarter")

#: Growth of the rest-pose bounding box, cm, per side: (−x, +x, −y, +y, −z, +z).
#: Downward room covers a wide-open jaw (1.5 cm) with slack; forward room covers
#: protrusion (/u/, /w/); sideways room covers spreading (/i/).
POSE_MARGIN_CM = (0.6, 0.6, 2.2, 0.4, 0.4, 1.2)

#: Share of the half-viewport left empty around the framed box.
SCREEN_PADDING = 0.04

#: Vertical field of view, degrees: a long lens, so the face is barely foreshortened.
FIELD_OF_VIEW_DEG = 20.0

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


def check_view(view: str) -> str:
    if view not in VIEWS:
        raise RenderError(f"unknown view {view!r}: choose one of {', '.join(VIEWS)}")
    return view


def framing_box(points: np.ndarray) -> np.ndarray:
    """(2, 3) min/max corners, cm: the bounds of ``points`` (k, 3) grown by the pose margin."""
    low = points.min(axis=0) - np.array(POSE_MARGIN_CM[0::2])
    high = points.max(axis=0) + np.array(POSE_MARGIN_CM[1::2])
    return np.stack([low, high])


def cameras(view: str, size: tuple, box: np.ndarray) -> list:
    """The cameras that draw ``view`` into a frame of ``size`` = (width, height) pixels.

    ``box`` is the (2, 3) framing box from :func:`framing_box`.
    """
    check_view(view)
    width, height = size
    if view == "both":
        left = width // 2
        return [
            _fit_camera("front", (0, 0, left, height), box),
            _fit_camera("side", (left, 0, width - left, height), box),
        ]
    return [_fit_camera(view, (0, 0, width, height), box)]


def _fit_camera(view: str, viewport: tuple, box: np.ndarray) -> Camera:
    yaw = math.radians(_YAW_DEG[view])
    # Camera axes in world coordinates: it looks along -forward_axis from outside.
    backward = np.array([math.sin(yaw), 0.0, math.cos(yaw)])
    up = np.array([0.0, 1.0, 0.0])
    right = np.cross(up, backward)
    rotation = np.stack([right, up, backward])  # rows: camera x, y, z in world coordinates

    center = box.mean(axis=0)
    corners = np.array([[box[i, 0], box[j, 1], box[k, 2]]
                        for i in (0, 1) for j in (0, 1) for k in (0, 1)])
    local = (corners - center) @ rotation.T  # (8, 3) in camera orientation, origin at center

    aspect = viewport[2] / viewport[3]
    tan_y = math.tan(math.radians(FIELD_OF_VIEW_DEG) / 2) * (1 - SCREEN_PADDING)
    tan_x = tan_y * aspect
    # A corner (x, y, z) seen from distance d along +z projects to x / (d - z): inside the
    # viewport when d >= z + |x| / tan_x (and likewise for y).
    distance = float(np.max(np.maximum(local[:, 2] + np.abs(local[:, 0]) / tan_x,
                                       local[:, 2] + np.abs(local[:, 1]) / tan_y)))
    eye = center + backward * distance

    view_matrix = np.eye(4)
    view_matrix[:3, :3] = rotation
    view_matrix[:3, 3] = -rotation @ eye

    radius = float(np.linalg.norm(box[1] - box[0])) / 2
    near = max(distance - radius * 1.5, 0.05 * distance)
    far = distance + radius * 2.0
    return Camera(viewport, view_matrix, perspective(FIELD_OF_VIEW_DEG, aspect, near, far))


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
