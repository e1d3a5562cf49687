"""The rigid motions of a frame that are not pose weights: the head's rotation and the gaze.

The pose weights (``rest + Σ w_j D_j``) say how the skin deforms in the head's own frame;
these channels say how that whole head turns on the neck and where the eyes look. They are
kept apart from the weights because a rotation is not linear in its angle: the renderer
applies them as rigid transforms per frame, the glTF export as node rotations, and
``lipc measure`` reports them beside the mouth's measurements (which stay in head
coordinates).

Conventions (face coordinates: x across the face, y up, z out of the face toward the viewer
of the front view; angles in degrees, right-handed rotations about the axis named):

- ``head.pitch`` about +x: positive turns the face down (a nod down), ``head.yaw`` about +y:
  positive turns the face toward +x, ``head.roll`` about +z; applied as
  R = R_y(yaw) · R_x(pitch) · R_z(roll) about the head's pivot (near the atlanto-occipital
  joint, below and behind the ears).
- ``gaze.yaw`` and ``gaze.pitch``: both eyes' rotation relative to the head, about each
  eyeball's centre, with the same signs (positive pitch looks down, positive yaw toward +x).

A frame's rigid values are a row of :data:`CHANNELS`; a still head looking ahead is all zeros.
"""

from __future__ import annotations

import numpy as np

#: The channels, in the order of a row of rigid values.
CHANNELS = ("head.pitch", "head.yaw", "head.roll", "gaze.yaw", "gaze.pitch")

#: A still head looking straight ahead: (5,) degrees.
STILL = np.zeros(len(CHANNELS))


def still(count: int) -> np.ndarray:
    """(count, 5) degrees: ``count`` frames of a still head looking ahead."""
    return np.zeros((count, len(CHANNELS)))


#: The largest head turn on any axis the head model makes, deg (the goal's peak: speech
#: stays within 3°); the renderer keeps its edge filter's rectangle wide enough for it.
HEAD_RANGE_DEG = 8.0

#: The head's pivot relative to the nose tip, cm (x, y, z): on the midline, 1 cm below the
#: nose tip and 9.5 cm behind it — near the atlanto-occipital joint of an average adult
#: head (about the ear lobes' height, a little behind the ear canals), where a nod turns.
PIVOT_FROM_NOSE_TIP = (0.0, -1.0, -9.5)


def head_pivot(face) -> np.ndarray:
    """(3,) the point the head turns about, cm, in face coordinates
    (:data:`PIVOT_FROM_NOSE_TIP` from the skin's ``nose.tip`` landmark; from the skin's
    highest-z node for a face without it)."""
    vertices = np.asarray(face.skin.vertices, dtype=float)
    marks = getattr(face.skin, "landmarks", {}) or {}
    tip = vertices[marks["nose.tip"]] if "nose.tip" in marks else vertices[np.argmax(vertices[:, 2])]
    return np.array([0.0, tip[1], tip[2]]) + np.asarray(PIVOT_FROM_NOSE_TIP)


def head_rotation(rows) -> np.ndarray:
    """(F, 3, 3) the head's rotation R = R_y(yaw) · R_x(pitch) · R_z(roll) of each rigid
    row ((F, 5) deg, or one (5,) row -> (3, 3)); positive pitch turns the face (+z) down
    (−y), as the module docstring says."""
    rows = np.asarray(rows, dtype=float)
    single = rows.ndim == 1
    rows = np.atleast_2d(rows)
    pitch, yaw, roll = (np.radians(rows[:, k]) for k in range(3))
    zero, one = np.zeros(len(rows)), np.ones(len(rows))

    def matrix(*entries):
        return np.stack(entries, axis=-1).reshape(len(rows), 3, 3)

    c, s = np.cos(pitch), np.sin(pitch)  # about +x, the face turning down: +z toward −y
    r_x = matrix(one, zero, zero, zero, c, -s, zero, s, c)
    c, s = np.cos(yaw), np.sin(yaw)  # about +y, the face (+z) toward +x
    r_y = matrix(c, zero, s, zero, one, zero, -s, zero, c)
    c, s = np.cos(roll), np.sin(roll)  # about +z
    r_z = matrix(c, -s, zero, s, c, zero, zero, zero, one)
    rotation = r_y @ r_x @ r_z
    return rotation[0] if single else rotation


def turned_points(points, pivot, degrees: float = HEAD_RANGE_DEG) -> np.ndarray:
    """(9k, 3) cm: the (k, 3) ``points`` as they are and turned about ``pivot`` by every
    combination of ±``degrees`` of pitch, yaw and roll (the corners of the head's range:
    what a frame of any head turn within it may cover, to a small angle's accuracy)."""
    points = np.asarray(points, dtype=float)
    sets = [points]
    for signs in np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).T.reshape(-1, 3):
        transform = head_transform(np.r_[degrees * signs, 0.0, 0.0], pivot)
        sets.append(points @ transform[:3, :3].T + transform[:3, 3])
    return np.concatenate(sets)


def head_transform(row, pivot) -> np.ndarray:
    """(4, 4) the rigid transform of one rigid row ((5,) deg) about ``pivot`` (3,) cm:
    x -> R (x − pivot) + pivot, in homogeneous coordinates (column vectors)."""
    rotation = head_rotation(np.asarray(row, dtype=float))
    pivot = np.asarray(pivot, dtype=float)
    out = np.eye(4)
    out[:3, :3] = rotation
    out[:3, 3] = pivot - rotation @ pivot
    return out
