"""The ears: a parametric auricle on each side of the head, rigid with the skull.

Each ear is a two-sided sheet in its own frame: ``u`` up its length (tilted back
:data:`EAR_TILT_DEG` from the vertical, as the ear's long axis is, about 15-20 deg), ``b``
back from where it is attached (just behind the tragion) and ``h`` out from the head. Its
outline narrows to the lobe; across it, a rolled helix along the back and top edge, the
antihelix ridge inside it and the concha's bowl in front, and the whole ear flares away from
the head so its helix stands :attr:`HeadShape.ear_protrusion` out (1.5-2 cm in adults).
Length from the conformation (5.5-7 cm; Farkas 1994), width 0.55 of it; its top at the
brows' level, its lobe near the nose's base.
"""

from __future__ import annotations

import numpy as np

from .easing import smoothstep
from .model import RenderPart

#: Tilt of the ear's long axis back from the vertical, degrees.
EAR_TILT_DEG = 15.0
#: Width of the ear (front to back) as a share of its length (Farkas: 3-3.5 cm for 6 cm).
EAR_WIDTH_RATIO = 0.58
#: The helix's roll, the antihelix's ridge and the concha's depth, cm.
HELIX, ANTIHELIX, CONCHA = 0.35, 0.16, 0.5
#: Where the lobe's rounded end starts, along the ear's length (-1 its bottom, 1 its top).
LOBE_TOP = -0.6
#: How much the concha's deepest shading darkens the skin per channel (sRGB share): the
#: bowl in shadow reads a deeper, redder skin, not grey.
CONCHA_SHADE = np.array([0.16, 0.24, 0.26])


def _ear_sheet(length: float, protrusion: float, rows: int, columns: int):
    """(rows+1, columns+1) grids of the ear's (b, u, h) cm and its shading (0 lit, 1 the
    concha's deepest), for the right ear (h toward +x)."""
    width = EAR_WIDTH_RATIO * length
    up = np.sin(np.linspace(-0.5 * np.pi, 0.5 * np.pi, rows + 1))  # -1 lobe .. 1 top, dense at the ends
    across = np.linspace(0.0, 1.0, columns + 1)
    uu, cc = np.meshgrid(up, across, indexing="ij")
    # The outline: attached along its front edge, the lobe's front free; widest above the
    # middle, narrowing to the lobe.
    # The outline: attached along its front edge, the lobe's front free; above the helix's
    # crus (uu > 0.3) a half-ellipse, so the top is round; below, narrowing to the lobe.
    round_ = np.clip(1.0 - np.abs(uu) ** 2.2, 0.0, 1.0) ** 0.45
    taper = 0.7 + 0.3 * smoothstep((uu + 1.0) / 1.3)
    back = width * round_ * taper
    front = 0.3 * width * smoothstep((-uu - 0.5) / 0.5)
    crus = 0.3
    arch = np.sqrt(np.clip(1.0 - ((uu - crus) / (1.0 - crus)) ** 2, 0.0, 1.0))
    centre = 0.5 * width
    top_back = width * np.clip(1.0 - crus**2.2, 0.0, 1.0) ** 0.45 * (0.7 + 0.3 * smoothstep((crus + 1.0) / 1.3))
    back = np.where(uu > crus, centre + (top_back - centre) * arch, back)
    front = np.where(uu > crus, centre * (1.0 - arch), front)
    # The lobe (below uu = LOBE_TOP): a rounded end, the outline's front and back closing
    # along a half-ellipse about the middle of its width there (they once met in a point:
    # a sharp triangular tip).
    top = LOBE_TOP
    lobe_front = 0.3 * width * smoothstep((-top - 0.5) / 0.5)
    lobe_back = width * (1.0 - abs(top) ** 2.2) ** 0.45 * (0.7 + 0.3 * smoothstep((top + 1.0) / 1.3))
    middle, half = 0.5 * (lobe_front + lobe_back), 0.5 * (lobe_back - lobe_front)
    round_end = half * np.sqrt(np.clip(1.0 - ((uu - top) / (1.0 + top)) ** 2, 0.0, 1.0))
    front = np.where(uu < top, middle - round_end, front)
    back = np.where(uu < top, middle + round_end, back)
    b = front + cc * np.maximum(back - front, 0.0)
    u = 0.5 * length * uu
    lobe = smoothstep((uu + 0.75) / 0.3)  # 0 over the lobe, 1 above it
    helix = HELIX * np.exp(-(((cc - 0.9) / 0.09) ** 2)) * lobe
    antihelix = ANTIHELIX * np.exp(-(((cc - 0.62) / 0.12) ** 2)) * smoothstep((uu + 0.35) / 0.4)
    concha = CONCHA * np.exp(-(((cc - 0.32) / 0.2) ** 2) - ((uu + 0.05) / 0.33) ** 2)
    flare = (protrusion - HELIX) * (b / width) ** 1.2
    # The concha's floor stays just proud of the head (it is the head's side, in shadow);
    # the front edge, where the ear grows from the head, tucks 0.15 cm under the skin.
    h = 0.06 + flare + helix + antihelix - np.minimum(concha, 0.9 * flare + 0.04 * cc)
    # (The root runs from above the lobe to the helix's crus, a little above the middle:
    # above it the helix arches free over the front, so the top is round, not a point.)
    attached = (1.0 - smoothstep((-uu - 0.5) / 0.2)) * (1.0 - smoothstep((uu - 0.3) / 0.2))
    root = 1.0 - attached * (1.0 - smoothstep(cc / 0.12))
    h = h + 0.12 * (1.0 - attached) * (1.0 - smoothstep(cc / 0.25)) * lobe
    h = root * h - 0.15 * (1.0 - root)
    return b, u, h, np.clip(concha / CONCHA, 0.0, 1.0)


def ear(shape, attach: np.ndarray, color, side_of_head, rows: int = 20, columns: int = 12) -> RenderPart:
    """``ear.right``: the ear attached at ``attach`` (3,) cm (on the head's side, +x);
    ``side_of_head(points (n, 3)) -> (n,)`` gives the head's surface's x at their (y, z)."""
    b, u, h, shade = _ear_sheet(shape.ear_length, shape.ear_protrusion, rows, columns)
    tilt = np.radians(EAR_TILT_DEG)
    up = np.array([0.0, np.cos(tilt), -np.sin(tilt)])
    backward = np.array([0.0, -np.sin(tilt), -np.cos(tilt)])
    out = np.array([1.0, 0.0, 0.0])
    # On the head: each point of the sheet stands h out of the head's side where it lies
    # (the head's surface found along +x from the midline), tucked 0.15 cm in at its root.
    base = (attach + b[..., None] * backward + u[..., None] * up).reshape(-1, 3)
    base[:, 0] = 0.0
    side = side_of_head(base)
    vertices = base + (side + h.ravel())[:, None] * out
    index = np.arange((rows + 1) * (columns + 1)).reshape(rows + 1, columns + 1)
    a0, a1, a2, a3 = index[:-1, :-1].ravel(), index[:-1, 1:].ravel(), index[1:, 1:].ravel(), index[1:, :-1].ravel()
    triangles = np.vstack([np.column_stack([a0, a1, a2]), np.column_stack([a0, a2, a3])])
    tone = np.asarray(color, dtype=float)
    # The concha in shadow, the helix's rim a little pinker (thin, blood shows through).
    pink = tone * (1.04, 0.93, 0.92)
    rim = smoothstep((np.linspace(0.0, 1.0, columns + 1)[None, :] - 0.75) / 0.25) * np.ones((rows + 1, 1))
    colors = tone[None, None] * (1.0 - CONCHA_SHADE * shade[..., None]) * (1 - rim[..., None]) + rim[..., None] * pink
    return RenderPart(name="ear.right", vertices=vertices, triangles=triangles,
                      colors=np.clip(colors.reshape(-1, 3), 0.0, 1.0), material="skin")


def ears(shape, color, side_of_head) -> tuple:
    """(``ear.left``, ``ear.right``): the right ear on the head's +x side, 0.2 cm inside its
    surface at the tragion's depth, its top at the brows' level; the left its mirror.
    ``side_of_head`` as for :func:`ear`."""
    middle_y = shape.ear_top_y - 0.5 * shape.ear_length * np.cos(np.radians(EAR_TILT_DEG))
    origin = np.array([0.0, middle_y, shape.tragion_z - 0.3])
    side = side_of_head(origin[None])[0]
    right = ear(shape, origin + (side - 0.2, 0.0, 0.0), color, side_of_head)
    left = RenderPart(name="ear.left", vertices=right.vertices * (-1.0, 1.0, 1.0),
                      triangles=right.triangles[:, [0, 2, 1]], colors=right.colors, material="skin")
    return left, right
