"""The hair: a shaded cap over the cranium with a hairline (no strands).

The cap is the head's skin (:func:`.head.head_surface`) above the hairline, its triangles
cut along the line itself (:func:`_clipped`), pushed out along the skin's normals by a
thickness that grows from :data:`HAIR_EDGE` on the line to :data:`HAIR_THICKNESS` over the
crown, giving the head's outline its hair; under its edge the skin darkens a little toward
the hair's colour (:func:`fringe`), so the line is narrow but not a painted edge. (It was the
skin's colour blended over 1.2 cm under a cap that came out of the skin 0.7 cm higher: per
vertex on triangles of about 0.8 cm, a ragged smear.) The hairline's height goes round the head with the angle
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
#: The cap's thickness at its edge (on the hairline), cm: just proud of the skin, so its
#: edge, cut along the hairline itself, is the line where skin meets hair; and over how
#: much height above the hairline it rises to its full thickness, cm.
HAIR_EDGE, HAIR_RAMP = 0.03, 1.6
#: Under the cap's edge the skin darkens toward the hair's colour (fine short hairs) by up to
#: this share, over this many cm below the hairline: a soft, narrow fringe, not a smear.
FRINGE_SHARE, FRINGE_WIDTH = 0.4, 0.5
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


def fringe(shape, vertices: np.ndarray) -> np.ndarray:
    """(n,) in [0, :data:`FRINGE_SHARE`]: how much of the hair's colour the head's skin at
    ``vertices`` (n, 3) takes: rising over :data:`FRINGE_WIDTH` cm below the hairline, then
    constant (above it the cap covers the skin; a share that went on rising there bled the
    hair's colour over the whole triangle row below the line)."""
    centre = shape.cranium_centre
    angle = np.degrees(np.arctan2(vertices[:, 0], vertices[:, 2] - centre[2]))
    return FRINGE_SHARE * smoothstep((vertices[:, 1] - hairline_height(shape, angle)) / FRINGE_WIDTH + 1.0)


def _clipped(vertices: np.ndarray, triangles: np.ndarray, level: np.ndarray) -> tuple:
    """The part of a mesh where the scalar ``level`` (n,) per vertex is >= 0, its triangles
    cut along the zero line (linear along each edge): (vertices (m, 3), triangles (k, 3),
    source (m, 2) int, weight (m,)), each new vertex being (1 - weight) of vertex source[:, 0]
    plus weight of source[:, 1]; vertices on a shared edge are shared."""
    n = len(vertices)
    above = level[triangles] >= 0.0
    count = above.sum(axis=1)
    keep = triangles[count == 3]
    # Every directed edge of a cut triangle that crosses the line gets a vertex on the line.
    cut = triangles[(count == 1) | (count == 2)]
    cut_above = level[cut] >= 0.0
    # Rotate each cut triangle so its odd corner (the one alone on its side) comes first.
    odd = np.where(cut_above.sum(axis=1) == 1, np.argmax(cut_above, axis=1), np.argmin(cut_above, axis=1))
    rows = np.arange(len(cut))[:, None]
    cut = cut[rows, (odd[:, None] + np.arange(3)[None]) % 3]
    lone_above = level[cut[:, 0]] >= 0.0
    p, q, r = cut[:, 0], cut[:, 1], cut[:, 2]
    edges = np.vstack([np.column_stack([p, q]), np.column_stack([p, r])])
    key = np.minimum(edges[:, 0], edges[:, 1]).astype(np.int64) * n + np.maximum(edges[:, 0], edges[:, 1])
    unique, inverse = np.unique(key, return_inverse=True)
    a, b = unique // n, unique % n
    weight = level[a] / (level[a] - level[b])
    on_pq, on_pr = n + inverse[: len(cut)], n + inverse[len(cut):]
    # Odd corner above: one triangle (p, pq, pr); below: a quad (pq, q, r, pr), two triangles.
    one = np.column_stack([p, on_pq, on_pr])[lone_above]
    below = ~lone_above
    quad = np.vstack([np.column_stack([on_pq, q, r])[below], np.column_stack([on_pq, r, on_pr])[below]])
    triangles = np.vstack([keep, one, quad])
    source = np.vstack([np.column_stack([np.arange(n), np.arange(n)]), np.column_stack([a, b])])
    weights = np.concatenate([np.zeros(n), weight])
    used = np.unique(triangles)
    remap = np.full(len(source), -1)
    remap[used] = np.arange(len(used))
    return remap[triangles], source[used], weights[used]


def hair_cap(shape, head: RenderPart, normals: np.ndarray) -> RenderPart:
    """``hair``: the cap over ``head`` (the head's skin, :func:`.head.head_surface`, with
    its unit vertex ``normals`` (n, 3)), rigid, material ``hair``."""
    v, t = head.vertices, head.triangles
    centre = shape.cranium_centre
    angle = np.degrees(np.arctan2(v[:, 0], v[:, 2] - centre[2]))
    height = v[:, 1] - hairline_height(shape, angle)
    # The cap is the head's mesh above the hairline, its triangles cut along the line (a
    # smooth edge across them, not a stepped row of triangle edges).
    triangles, source, weight = _clipped(v, t, height)
    mix = lambda x: (1.0 - weight)[:, None] * x[source[:, 0]] + weight[:, None] * x[source[:, 1]]  # noqa: E731
    points, bent = mix(v), mix(normals)
    bent /= np.linalg.norm(bent, axis=1, keepdims=True)
    angle = np.degrees(np.arctan2(points[:, 0], points[:, 2] - centre[2]))
    rise = smoothstep((points[:, 1] - hairline_height(shape, angle)) / HAIR_RAMP)
    side = np.abs(points[:, 0]) / (0.5 * shape.breadth)
    top = smoothstep((points[:, 1] - (centre[1] + 2.0)) / 5.0)
    share = 1.0 - (1.0 - SIDE_SHARE) * smoothstep((side - 0.5) / 0.4) * (1.0 - top)
    thickness = HAIR_EDGE + (HAIR_THICKNESS * share - HAIR_EDGE) * rise
    vertices = points + bent * thickness[:, None]
    return RenderPart(name="hair", vertices=vertices, triangles=triangles, colors=hair_colors(shape, points),
                      material="hair")
