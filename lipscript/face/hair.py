"""The hair: a shaded cap over the cranium with a hairline (no strands).

The head's skin (:func:`.head.head_surface`) takes the hair's colour above the hairline,
with a soft edge 1.2 cm wide; over it the cap is the head's surface pushed out along its
normals by a thickness that grows from nothing just above the hairline to
:data:`HAIR_THICKNESS` over the crown, giving the head's outline its hair. The hairline's height goes round the head with the angle
about the vertical axis through the cranium (0 at the forehead, 180 deg at the nape,
:data:`HAIRLINE`): the trichion about 6.5 cm above the eye line (Farkas's trichion - nasion,
6-7 cm), receding at the temples, over the ears and down to the nape.
"""

from __future__ import annotations

import numpy as np

from .easing import smoothstep
from .model import RenderPart

#: Hair thickness over the crown and back, cm, and its share at the sides (short, combed close).
HAIR_THICKNESS, SIDE_SHARE = 0.55, 0.6
#: How far above the hairline the cap starts, cm (the skin there already has the hair's
#: colour, :func:`.head._head_colors`, so the cap's edge, a polyline of the head's mesh,
#: lies hair on hair), over how much height it rises to its thickness, and how far under
#: the skin its edge starts, cm.
HAIR_START, HAIR_RAMP, HAIR_TUCK = 0.7, 1.6, 0.05
#: (angle about the vertical axis from the front, deg; hairline height above the eye line,
#: cm): round the head from the forehead, over the temples and the ears, to the nape.
HAIRLINE = ((0.0, 6.2), (30.0, 5.9), (50.0, 5.0), (62.0, 3.8), (75.0, 2.6), (90.0, 2.3),
            (105.0, 2.2), (118.0, 1.2), (132.0, -1.2), (150.0, -3.8), (180.0, -4.6))
HAIR = np.array([0.11, 0.075, 0.055])


def hairline_height(shape, angle_deg: np.ndarray) -> np.ndarray:
    """(n,) the hairline's height, cm, at angles (n,) deg about the vertical axis
    (0 forward, 180 back; either side)."""
    angles, heights = np.array(HAIRLINE).T
    return np.interp(np.abs(angle_deg), angles, shape.eye_y + heights)


def hair_colors(shape, vertices: np.ndarray) -> np.ndarray:
    """(n, 3) the hair's colour at ``vertices`` (n, 3): a little variation, fixed (no
    randomness): lighter toward the crown where it catches the light."""
    centre = shape.cranium_centre
    angle = np.arctan2(vertices[:, 0], vertices[:, 2] - centre[2])
    top = smoothstep((vertices[:, 1] - (centre[1] + 2.0)) / 5.0)
    shade = 0.85 + 0.25 * top + 0.05 * np.sin(3.0 * angle + 0.7 * vertices[:, 1])
    return np.clip(HAIR[None] * shade[:, None], 0.0, 1.0)


def hair_cap(shape, head: RenderPart, normals: np.ndarray) -> RenderPart:
    """``hair``: the cap over ``head`` (the head's skin, :func:`.head.head_surface`, with
    its unit vertex ``normals`` (n, 3)), rigid, material ``hair``."""
    v, t = head.vertices, head.triangles
    centre = shape.cranium_centre
    angle = np.degrees(np.arctan2(v[:, 0], v[:, 2] - centre[2]))
    rise = smoothstep((v[:, 1] - hairline_height(shape, angle) - HAIR_START) / HAIR_RAMP)
    side = np.abs(v[:, 0]) / (0.5 * shape.breadth)
    top = smoothstep((v[:, 1] - (centre[1] + 2.0)) / 5.0)
    share = 1.0 - (1.0 - SIDE_SHARE) * smoothstep((side - 0.5) / 0.4) * (1.0 - top)
    # Vertices short of the cap's start lie just under the skin, so the cap's edge is where
    # it comes out of the skin (a smooth line across the triangles, hair colour on hair
    # colour), not a stepped row of triangle edges.
    thickness = (HAIR_THICKNESS * share + HAIR_TUCK) * rise - HAIR_TUCK
    kept = t[(rise[t] > 0.0).any(axis=1)]
    used = np.unique(kept)
    remap = np.full(len(v), -1)
    remap[used] = np.arange(len(used))
    vertices = v[used] + normals[used] * thickness[used, None]
    return RenderPart(name="hair", vertices=vertices, triangles=remap[kept], colors=hair_colors(shape, v[used]),
                      material="hair")
