"""Named landmarks and chains of the default face's skin (the shared contract's names).

Landmarks (indices into the skin's nodes):

- ``outer.0`` ... ``outer.10``: the vermilion border on the +X half, clockwise as the viewer
  sees it, from the top centre (midline) through the corner (``outer.5``) to the bottom
  centre (midline), so the thesis's /o/ outer-contour entries apply literally;
- ``inner.0`` ... ``inner.11``: the inner lip contour on the +X half, top to bottom:
  ``inner.0`` upper edge at the midline, ``inner.1`` ... ``inner.6`` along the upper edge,
  ``inner.7`` the inner corner, ``inner.8`` ... ``inner.10`` back along the lower edge,
  ``inner.11`` lower edge at the midline;
- ``chin.0`` ... ``chin.5``: midline, just below the lower lip to the chin bottom;
- ``jaw.0`` ... ``jaw.5``: the lower-face outline on the +X half, top to bottom;
- ``nose.tip``: the reference point;
- ``eye.left.inner`` / ``eye.left.outer`` / ``eye.right.inner`` / ``eye.right.outer``: the
  eye corners (left and right as the viewer sees them, i.e. -X and +X).

Chains (ordered node tuples): ``lip.outer`` (the whole vermilion loop, clockwise from the
top centre), ``lip.upper_inner`` and ``lip.lower_inner`` (left corner -> right corner,
sharing the corners), ``chin.midline`` (top -> bottom), ``jaw.outline`` (the lower-face
outline, left -> right), ``face.boundary`` (the mask's outer loop, clockwise from the
forehead top), ``face.midline`` (top -> bottom), ``eye.left.rim`` / ``eye.right.rim``.
"""

from __future__ import annotations

import numpy as np

from . import anatomy as A
from .plane_mesh import CanonicalMesh

def _mirror_chain(mirror: np.ndarray, chain) -> list:
    return [int(mirror[i]) for i in chain]


def skin_landmarks(mesh: CanonicalMesh) -> tuple[dict, dict]:
    """(landmarks, chains) of the canonical mesh (the same for every conformation)."""
    mirror = mesh.mirror
    points = mesh.points
    landmarks = {f"outer.{k}": int(node) for k, node in enumerate(mesh.outer_landmarks)}

    landmarks.update({f"inner.{k}": int(node) for k, node in enumerate(mesh.inner_landmarks)})

    for k, node in enumerate(mesh.chin_landmarks):
        landmarks[f"chin.{k}"] = int(node)

    # The lower-face outline below the mandible's top, off the midline (the face-shape
    # stage moves these in X, which a midline node cannot do).
    outline = np.asarray(mesh.outline_half)
    lower = outline[(points[outline, 1] < A.MANDIBLE_TOP) & (points[outline, 0] > 0.0)]
    candidates = lower[(points[lower, 1] < 0.9) & (points[lower, 0] > 1.2)]
    picks = np.floor(np.linspace(0, len(candidates) - 1, 6) + 0.5).astype(int)
    for k, node in enumerate(candidates[picks]):
        landmarks[f"jaw.{k}"] = int(node)

    landmarks["nose.tip"] = int(mesh.nose_tip)
    inner_corner, outer_corner = mesh.eye_corners_half
    landmarks["eye.right.inner"] = int(inner_corner)
    landmarks["eye.right.outer"] = int(outer_corner)
    landmarks["eye.left.inner"] = int(mirror[inner_corner])
    landmarks["eye.left.outer"] = int(mirror[outer_corner])

    border = list(mesh.outer_border)
    midline = list(mesh.midline)
    chin_top = midline.index(mesh.chin_landmarks[0])
    chin_bottom = midline.index(mesh.chin_landmarks[-1])
    lower_outline = [int(i) for i in outline if points[i, 1] < A.MANDIBLE_TOP]
    rim = list(mesh.eye_rim_half)
    chains = {
        "lip.outer": tuple(border + _mirror_chain(mirror, border[::-1])[1:-1]),
        "lip.upper_inner": tuple(mesh.upper_inner),
        "lip.lower_inner": tuple(mesh.lower_inner),
        "chin.midline": tuple(midline[chin_top : chin_bottom + 1]),
        "jaw.outline": tuple(_mirror_chain(mirror, lower_outline[:-1]) + lower_outline[::-1]),
        "face.boundary": tuple(list(outline) + _mirror_chain(mirror, list(outline)[::-1])[1:-1]),
        "face.midline": tuple(midline),
        "eye.right.rim": tuple(rim),
        "eye.left.rim": tuple(_mirror_chain(mirror, rim)),
    }
    return landmarks, chains
