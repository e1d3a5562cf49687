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
