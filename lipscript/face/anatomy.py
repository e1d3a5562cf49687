"""The canonical face layout: where the mouth, lips, eyes, nose and chin lie in the plane.

The default face is built on a *canonical domain*: a 2D point set in (u, v) centimetres,
u the arc length across the face (0 on the midline, + to the viewer's right), v the height
(0 on the mouth slit, + up). The canonical layout is one average adult face; conformation
parameters later warp it smoothly (:mod:`.plane_to_3d`), so the mesh topology, landmark nodes,
regions and supports are the same for every conformation of one resolution.

Figures from PHONETICS.md: outer mouth width 4.91 cm, inner corners 4.31 cm, outer lip
height 1.96 cm, chin about 9.4 cm below the eye line. Everything else is a choice made to
look like an average adult face (marked as such).
"""

from __future__ import annotations

import numpy as np

#: Half the outer mouth width (corner of the vermilion border), cm (PHONETICS.md: 4.91).
MOUTH_HALF_WIDTH = 2.45
#: Half the inner mouth width (where the inner lip edges meet), cm (PHONETICS.md: 4.31).
INNER_HALF_WIDTH = 2.155
#: Vermilion heights at the midline, cm: 1.0 + 0.98 = the 1.96-2.0 cm outer lip height.
UPPER_LIP_HEIGHT = 1.0
LOWER_LIP_HEIGHT = 0.98
#: Eye line height above the mouth slit, cm (choice: 9.4 cm above the chin bottom).
EYE_LINE = 5.1
#: Inner and outer eye corners (canthi), (u, v) cm. Choice: 3.0 cm wide openings,
#: 6.4 cm between the eye centres, the outer corner 0.12 cm higher (a slight tilt).
EYE_INNER_CORNER = (1.7, 5.06)
EYE_OUTER_CORNER = (4.7, 5.18)
#: Opening heights of the upper and lower eyelid margins above / below the corner line, cm.
EYE_UPPER_LID = 0.58
EYE_LOWER_LID = 0.38
#: Top of the mask (mid forehead) and chin bottom (menton) on the midline, cm.
MASK_TOP = 9.4
MENTON = -4.3
#: Subnasale (where the columella meets the upper lip), cm above the slit (choice).
SUBNASALE = 1.75
#: The nose tip's canonical height (the ``nose.tip`` reference node sits here), cm.
NOSE_TIP = EYE_LINE - 2.9
#: Chin midline landmarks chin.0 ... chin.5: just below the lower lip to the bottom of the
#: chin's front. chin.5 stays 0.35 cm above the mask's rim (the menton), which support (b)
#: holds in Z, so the thesis's chin stage can move every chin landmark back.
CHIN_LANDMARK_HEIGHTS = tuple(np.linspace(-1.42, MENTON + 0.35, 6))
#: The mandible's upper end along the outline: boundary nodes above it are "above the
#: mandible" for the thesis's supports (§3.2.1), cm (choice: about the nose-tip level).
MANDIBLE_TOP = 1.6

#: The mask outline on the +u half, (u, v) control points from the forehead top to the
#: chin bottom (choice: an average adult face seen from the front, u as arc length).
OUTLINE_CONTROL = np.array(
    [
        (0.0, MASK_TOP),
        (2.6, 9.25),
        (4.9, 8.55),
        (6.6, 7.2),
        (7.55, 5.4),
        (7.85, 3.6),
        (7.7, 1.6),
        (7.25, -0.1),
        (6.35, -1.3),
        (4.95, -2.7),
        (3.2, -3.7),
        (1.55, -4.2),
        (0.0, MENTON),
    ]
)


#: Where the landmarks sit along the lip contours, as fractions of the half mouth width from
#: the midline (0) to the corner (1). Spaced closer toward the midline: the thesis's /o/
#: moves its contour nodes inward roughly in proportion to their distance from the midline
#: (outer.1 by 0.0001, outer.4 by 0.32, the corner by 0.48 cm; inner.2 by 0.02, inner.5 by
#: 0.36, the inner corner by 0.82 cm), which this spacing reproduces; evenly spaced nodes
#: would fold the inner lip edge near the corner.
def _closer_to_midline(s: np.ndarray, start: float) -> np.ndarray:
    """s in [0, 1] mapped to s (start + (1 - start) s): steps grow from ``start`` to about
    2 - start times the mean step toward the corner."""
    return s * (start + (1.0 - start) * s)


OUTER_LANDMARK_FRACTIONS = tuple(_closer_to_midline(np.arange(6) / 5.0, 0.2))
INNER_UPPER_FRACTIONS = tuple(_closer_to_midline(np.arange(8) / 7.0, 0.2))
INNER_LOWER_FRACTIONS = tuple(_closer_to_midline(np.array([0.75, 0.5, 0.25]), 0.2))


def upper_border_height(u: np.ndarray) -> np.ndarray:
    """v of the upper vermilion border at |u| <= MOUTH_HALF_WIDTH, with a Cupid's bow, cm."""
    s = np.clip(np.abs(u) / MOUTH_HALF_WIDTH, 0.0, 1.0)
    # Cupid's bow: two peaks 0.42 cm either side of the midline, a dip between (choice).
    bow = 1.0 + 0.13 * np.exp(-(((np.abs(u) - 0.42) / 0.3) ** 2))
    bow0 = 1.0 + 0.13 * np.exp(-((0.42 / 0.3) ** 2))
    return UPPER_LIP_HEIGHT * np.cos(0.5 * np.pi * s**1.6) * bow / bow0


def lower_border_height(u: np.ndarray) -> np.ndarray:
    """v of the lower vermilion border (negative) at |u| <= MOUTH_HALF_WIDTH, cm."""
    s = np.clip(np.abs(u) / MOUTH_HALF_WIDTH, 0.0, 1.0)
    return -LOWER_LIP_HEIGHT * np.cos(0.5 * np.pi * s**1.45)


def eye_lid_curves(s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The eye opening's margins at fractions ``s`` in [0, 1] from inner to outer corner.

    Returns (u, v_upper, v_lower), cm: an almond whose highest point lies a little toward
    the inner corner on the upper lid and toward the outer corner on the lower lid (choice).
    """
    (u0, v0), (u1, v1) = EYE_INNER_CORNER, EYE_OUTER_CORNER
    u = u0 + (u1 - u0) * s
    line = v0 + (v1 - v0) * s
    upper = line + EYE_UPPER_LID * np.sin(np.pi * s**0.85) ** 0.8
    lower = line - EYE_LOWER_LID * np.sin(np.pi * s**1.15) ** 0.9
    return u, upper, lower


def in_vermilion(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """True where (u, v) lies inside the vermilion border (the red of the lips)."""
    inside = np.abs(u) < MOUTH_HALF_WIDTH
    return inside & (v < upper_border_height(u)) & (v > lower_border_height(u))
