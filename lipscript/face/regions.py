"""Regions, materials and colours of the default face's skin (thesis §3.2.2).

Regions are assigned per triangle from its canonical centroid, so every conformation of one
resolution has the same regions. Young's modulus per region, Poisson's ratio 0.3
everywhere; only the ratios matter for displacement-controlled solves:

=============  =======  ===========================================================
region         young    why
=============  =======  ===========================================================
``skin``       100      the thesis's default
``lip.upper``  100      the upper vermilion (a region of its own for colours/export)
``lip.lower``  100      the lower vermilion
``upper_lip``  50       the band between the upper vermilion and the nose, softer so
                        the upper lip can rise (the thesis gives no value: a choice)
``chin``       1000     stiff, so the chin moves as one like the jaw bone it stands for
``gill``       30       the soft band between cheek and chin that stretches as the
                        jaw opens
``nose``       100      the nose (own region for colours/export)
``eyelid``     100      around the eye openings (own region: free of the Z support)
=============  =======  ===========================================================
"""

from __future__ import annotations

import itertools
from functools import lru_cache

import numpy as np
from scipy.spatial import cKDTree

from . import anatomy as A

POISSON = 0.3
#: Shell thickness, cm (choice: about the thickness of facial skin and its soft tissue
#: that moves with it; only stiffness ratios matter for displacement-controlled solves).
THICKNESS = 0.6

YOUNG = {
    "skin": 100.0,
    "lip.upper": 100.0,
    "lip.lower": 100.0,
    "upper_lip": 50.0,
    "chin": 1000.0,
    "gill": 30.0,
    "nose": 100.0,
    "eyelid": 100.0,
}

#: Render colours (linear-ish RGB in [0, 1]).
SKIN = np.array([0.86, 0.66, 0.55])
LIP = np.array([0.76, 0.44, 0.43])
LIP_INNER = np.array([0.60, 0.31, 0.32])
BROW = np.array([0.33, 0.23, 0.17])
NOSTRIL = np.array([0.42, 0.26, 0.22])
CHEEK = np.array([0.88, 0.58, 0.52])
LASH = np.array([0.16, 0.11, 0.09])
#: Width of the soft edge of the lip colour outside the vermilion border, cm.
BORDER_BLEND = 0.3

#: Distinct tints per region for the export (``region_colors``).
REGION_TINTS = {
    "skin": (0.86, 0.66, 0.55),
    "lip.upper": (0.80, 0.30, 0.32),
    "lip.lower": (0.70, 0.26, 0.40),
    "upper_lip": (0.95, 0.80, 0.45),
    "chin": (0.45, 0.60, 0.85),
    "gill": (0.55, 0.80, 0.50),
    "nose": (0.85, 0.55, 0.75),
    "eyelid": (0.65, 0.55, 0.85),
}


def in_eyelid(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    centre_u = 0.5 * (A.EYE_INNER_CORNER[0] + A.EYE_OUTER_CORNER[0])
    return ((np.abs(u) - centre_u) / 2.05) ** 2 + ((v - A.EYE_LINE - 0.05) / 1.05) ** 2 < 1.0


def in_nose(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return (np.abs(u) < 1.05 + 0.35 * (v < A.NOSE_TIP + 0.5)) & (v > A.SUBNASALE) & (v < A.EYE_LINE + 0.2)


def assign_regions(centroids: np.ndarray) -> dict:
    """Region name -> (k,) triangle indices, from canonical triangle centroids (m, 2)."""
    u, v = centroids[:, 0], centroids[:, 1]
    au = np.abs(u)
    region = np.full(len(u), "skin", dtype=object)
    # Later rules win: the order is from broad to specific.
    region[in_eyelid(u, v)] = "eyelid"
    region[in_nose(u, v)] = "nose"
    region[((au - 3.75) / 1.35) ** 2 + ((v + 1.9) / 1.75) ** 2 < 1.0] = "gill"
    region[(au / 1.95) ** 2 + ((v + 3.0) / 1.3) ** 2 < 1.0] = "chin"
    upper_band = (au < 2.3) & (v > A.upper_border_height(np.minimum(au, A.MOUTH_HALF_WIDTH))) & (v < A.SUBNASALE + 0.05)
    region[upper_band & ~in_nose(u, v)] = "upper_lip"
    lips = A.in_vermilion(u, v)
    region[lips & (v > 0.0)] = "lip.upper"
    region[lips & (v <= 0.0)] = "lip.lower"
    return {name: np.flatnonzero(region == name) for name in YOUNG if np.any(region == name)}


def young_per_triangle(regions: dict, count: int) -> np.ndarray:
    """(m,) Young's modulus from the region table."""
    young = np.empty(count)
    for name, tris in regions.items():
        young[tris] = YOUNG[name]
    return young


#: The skin colour map: a texture over the canonical half plane (|u|, v) — the face is
#: mirror-symmetric and no triangle crosses the midline (a chain of the mesh), so one half
#: serves both. Texture coordinates: s = |u| / TEXTURE_U_MAX, t = (v - TEXTURE_V_MIN) /
#: (TEXTURE_V_MAX - TEXTURE_V_MIN); row 0 of the image is t = 0 (OpenGL's order). Resolution
#: (choice): 96 texels per cm, 0.1 mm — a brow hair or the lash line is a few texels wide,
#: and a 1280x720 close-up of the face shows about 45 pixels per cm.
TEXTURE_U_MAX = 8.0
TEXTURE_V_MIN = -4.6
TEXTURE_V_MAX = 9.8
TEXELS_PER_CM = 96

#: The eyebrow (choices after an average adult brow): the head (nearest the nose) at
#: |u| = BROW_HEAD, the tail at BROW_TAIL; the mid-line rises from BROW_BASE to its arch
#: BROW_ARCH cm higher at BROW_PEAK of the way to the tail, where the brow is about
#: 0.3 cm tall; 0.6 cm at the head, tapering to a point at the tail.
BROW_HEAD, BROW_TAIL = 1.35, 5.3
BROW_BASE = A.EYE_LINE + 1.1
BROW_ARCH = 0.35
BROW_PEAK = 0.6
BROW_HALF_HEIGHT_HEAD, BROW_HALF_HEIGHT_TAIL = 0.3, 0.03
#: The soft edge of the brow's shape, cm (a few hairs' widths: clean, not blurred).
BROW_EDGE = 0.05
#: Brow hairs drawn as short strokes (a fixed seed: the same colours every build): how many,
#: their length and width, cm. At the head they point up, along the body they lie toward
#: the tail, the lower rows rising and the upper falling (the usual herringbone).
BROW_HAIRS = 900
BROW_HAIR_LENGTH = (0.22, 0.42)
BROW_HAIR_WIDTH = 0.014
_BROW_SEED = 11
#: The lash line: a dark band along the upper lid's margin, LASH_LINE cm wide at the inner
#: corner growing to LASH_LINE_OUTER at the outer (the lashes are longer and denser
#: there), fading over LASH_FADE above it; the lower lid's lashes are a lighter, thinner
#: line (LOWER_LASH_LINE, at LOWER_LASH_STRENGTH).
LASH_LINE = 0.03
LASH_LINE_OUTER = 0.06
LASH_FADE = 0.04
LOWER_LASH_LINE = 0.025
LOWER_LASH_STRENGTH = 0.45
#: The lid crease: a soft shadow CREASE_HEIGHT above the upper margin (a choice, below
#: where the blink stops unrolling the lid), CREASE_WIDTH wide, darkening by CREASE_SHADE.
CREASE_HEIGHT = 0.45
CREASE_WIDTH = 0.09
CREASE_SHADE = 0.12


def render_colors(points: np.ndarray, lower_side: np.ndarray) -> np.ndarray:
    """(n, 3) per-node colours (sRGB in [0, 1]) from canonical node positions (n, 2): the
    skin colour map (:func:`skin_colors`) at the nodes, for exports and vertex-coloured
    drawing; the renderer samples :func:`skin_texture` per pixel instead."""
    return skin_colors(points[:, 0], points[:, 1], lower_side)


def texture_coordinates(points: np.ndarray) -> np.ndarray:
    """(n, 2) float32 texture coordinates of :func:`skin_texture` for canonical points (n, 2)."""
    s = np.abs(points[:, 0]) / TEXTURE_U_MAX
    t = (points[:, 1] - TEXTURE_V_MIN) / (TEXTURE_V_MAX - TEXTURE_V_MIN)
    return np.column_stack([s, t]).astype(np.float32)


@lru_cache(maxsize=1)
def skin_texture() -> np.ndarray:
    """(H, W, 3) uint8 sRGB: the skin colour map baked over the canonical half plane at
    TEXELS_PER_CM (texel centres; row 0 at TEXTURE_V_MIN). The same for every resolution
    and conformation (the map lives in canonical coordinates). Read-only."""
    width = int(round(TEXTURE_U_MAX * TEXELS_PER_CM))
    height = int(round((TEXTURE_V_MAX - TEXTURE_V_MIN) * TEXELS_PER_CM))
    u = (np.arange(width) + 0.5) / width * TEXTURE_U_MAX
    v = TEXTURE_V_MIN + (np.arange(height) + 0.5) / height * (TEXTURE_V_MAX - TEXTURE_V_MIN)
    uu, vv = np.meshgrid(u, v)
    colors = skin_colors(uu.ravel(), vv.ravel(), np.zeros(uu.size, dtype=bool))
    texture = np.round(255.0 * colors).astype(np.uint8).reshape(height, width, 3)
    texture.flags.writeable = False
    return texture


def skin_colors(u: np.ndarray, v: np.ndarray, lower_side: np.ndarray) -> np.ndarray:
    """(n, 3) the skin colour map (sRGB in [0, 1]) at canonical points ``u``, ``v`` (n,) cm.

    Skin tone everywhere, a touch of colour on the cheeks; eyebrows, the lash lines and the
    lid crease; nostrils; the vermilion red-pink (darker toward the inner, wet edge).
    ``lower_side`` (n,) marks the slit's lower copies (they lie on v = 0).
    """
    u = np.asarray(u, dtype=float)
    v = np.asarray(v, dtype=float)
    au = np.abs(u)
    colors = np.tile(SKIN, (len(u), 1))
    cheek = np.exp(-(((au - 3.4) / 1.3) ** 2) - ((v - 1.4) / 1.1) ** 2)
    colors += 0.5 * cheek[:, None] * (CHEEK - SKIN)
    # The lid crease and the lash lines (front view; in profile they frame the eye).
    s_lid = np.clip((au - A.EYE_INNER_CORNER[0]) / (A.EYE_OUTER_CORNER[0] - A.EYE_INNER_CORNER[0]), 0.0, 1.0)
    _, upper_lid, lower_lid = A.eye_lid_curves(s_lid)
    inside = (au > A.EYE_INNER_CORNER[0]) & (au < A.EYE_OUTER_CORNER[0])
    above = v - upper_lid
    ends = np.sin(np.pi * s_lid) ** 0.3
    crease = inside * ends * np.exp(-(((above - CREASE_HEIGHT) / CREASE_WIDTH) ** 2))
    colors *= 1.0 - CREASE_SHADE * crease[:, None]
    width = LASH_LINE + (LASH_LINE_OUTER - LASH_LINE) * s_lid**1.5
    # Inside the opening (no skin there in the mesh, but a margin's straight edges between
    # its nodes cut across the curved margin) each lid's lash colour carries on to the
    # middle of the opening, so the band is whole along every edge.
    middle = 0.5 * (upper_lid + lower_lid)
    lash = inside * (v >= middle) * np.clip(1.0 - (above - width) / LASH_FADE, 0.0, 1.0) * ends
    below = lower_lid - v
    lower_lash = inside * (v < middle) * np.clip(1.0 - (below - LOWER_LASH_LINE) / LASH_FADE, 0.0, 1.0)
    lash = np.maximum(lash, LOWER_LASH_STRENGTH * lower_lash * ends)
    colors += 0.9 * lash[:, None] * (LASH - colors)
    brow = brow_opacity(au, v)
    colors += 0.85 * brow[:, None] * (BROW - colors)
    nostril = np.exp(-(((au - 0.55) / 0.33) ** 2) - ((v - (A.NOSE_TIP - 0.32)) / 0.16) ** 2)
    colors += 0.8 * nostril[:, None] * (NOSTRIL - colors)
    # The vermilion, shading to a darker inner edge, with a soft edge outside the border:
    # the lip tint falls off linearly with the distance to the border over BORDER_BLEND cm,
    # so the colour's mid-line runs parallel to the border whatever the triangles' shapes.
    inside = (au <= A.MOUTH_HALF_WIDTH + 1e-9) & (v <= A.upper_border_height(u) + 1e-9)
    inside &= v >= A.lower_border_height(u) - 1e-9
    inner = np.where(lower_side | (v < 0), v / np.minimum(A.lower_border_height(u), -1e-9),
                     v / np.maximum(A.upper_border_height(u), 1e-9))
    wet = np.clip(1.0 - inner / 0.3, 0.0, 1.0)[:, None]
    lip = LIP + wet * (LIP_INNER - LIP)
    # The +u half of the border suffices for |u| (and keeps the colours exactly symmetric).
    # Only points near the mouth can be within BORDER_BLEND of it.
    tint = np.where(inside, 1.0, 0.0)
    near = np.flatnonzero((au < A.MOUTH_HALF_WIDTH + BORDER_BLEND) & (v < A.UPPER_LIP_HEIGHT * 1.2 + BORDER_BLEND)
                          & (v > -A.LOWER_LIP_HEIGHT - BORDER_BLEND) & ~inside)
    if len(near):
        s = np.linspace(0.0, A.MOUTH_HALF_WIDTH, 400)
        border = np.vstack([np.column_stack([s, A.upper_border_height(s)]),
                            np.column_stack([s, A.lower_border_height(s)])])
        distance, _ = cKDTree(border).query(np.column_stack([au[near], v[near]]))
        tint[near] = np.clip(1.0 - distance / BORDER_BLEND, 0.0, 1.0)
    colors = colors + tint[:, None] * (lip - colors)
    return np.clip(colors, 0.0, 1.0)


def _brow_line(au: np.ndarray) -> tuple:
    """(s, centre, half_height): the fraction along the brow from head (0) to tail (1), the
    brow's mid-line height and its half height at |u| = ``au``, cm."""
    s = np.clip((au - BROW_HEAD) / (BROW_TAIL - BROW_HEAD), 0.0, 1.0)
    rise = np.where(s < BROW_PEAK, np.sin(0.5 * np.pi * s / BROW_PEAK),
                    np.cos(0.5 * np.pi * 0.85 * (s - BROW_PEAK) / (1.0 - BROW_PEAK)))
    centre = BROW_BASE + BROW_ARCH * rise - 0.15 * s
    half = BROW_HALF_HEIGHT_TAIL + (BROW_HALF_HEIGHT_HEAD - BROW_HALF_HEIGHT_TAIL) * (1.0 - s) ** 0.9
    return s, centre, half


def _brow_shape(au: np.ndarray, v: np.ndarray, edge: float) -> np.ndarray:
    """(n,) in [0, 1]: inside the brow's outline, with a soft edge ``edge`` cm wide; the
    head is rounded, the tail a point."""
    s, centre, half = _brow_line(au)
    # The lower edge of the head is flatter than the upper (the head sits on the brow ridge).
    across = np.abs(v - centre) - half
    body = np.clip(0.5 - across / edge, 0.0, 1.0)
    head = np.clip(0.5 + (au - BROW_HEAD - 0.5 * edge) / edge, 0.0, 1.0)
    tail = np.clip(0.5 + (BROW_TAIL - au) / edge, 0.0, 1.0)
    # Round the head: inside an ellipse at the head's end.
    corner = ((au - BROW_HEAD - BROW_HALF_HEIGHT_HEAD) / BROW_HALF_HEIGHT_HEAD) ** 2 + ((v - centre) / half) ** 2
    rounded = np.where(au < BROW_HEAD + BROW_HALF_HEIGHT_HEAD,
                       np.clip(0.5 - (np.sqrt(corner) - 1.0) * half / edge, 0.0, 1.0), 1.0)
    return body * head * tail * rounded


@lru_cache(maxsize=1)
def _brow_hairs() -> tuple:
    """(roots (k, 2), tips (k, 2)) of the brow's hair strokes in (|u|, v), cm."""
    rng = np.random.default_rng(_BROW_SEED)
    roots = []
    while sum(len(r) for r in roots) < BROW_HAIRS:
        candidate = np.column_stack([rng.uniform(BROW_HEAD, BROW_TAIL, 4 * BROW_HAIRS),
                                     rng.uniform(BROW_BASE - 0.4, BROW_BASE + BROW_ARCH + 0.4, 4 * BROW_HAIRS)])
        roots.append(candidate[_brow_shape(candidate[:, 0], candidate[:, 1], 1e-6) > 0.5])
    roots = np.vstack(roots)[:BROW_HAIRS]
    s, centre, half = _brow_line(roots[:, 0])
    row = np.clip((roots[:, 1] - centre) / half, -1.0, 1.0)  # -1 lower edge .. 1 upper
    # The hairs' angle from the +u axis: up at the head, along the body rising on the lower
    # rows and falling on the upper, nearly flat at the tail; jittered.
    along = np.radians(22.0) * (1.0 - s) - np.radians(18.0) * row * (1.0 - 0.5 * s) - np.radians(6.0) * s
    head = np.clip(1.0 - s / 0.18, 0.0, 1.0)
    angle = head * np.radians(80.0) + (1.0 - head) * along + rng.normal(0.0, np.radians(7.0), len(roots))
    length = rng.uniform(*BROW_HAIR_LENGTH, len(roots)) * (0.55 + 0.45 * np.clip(half / 0.15, 0.0, 1.0))
    tips = roots + length[:, None] * np.column_stack([np.cos(angle), np.sin(angle)])
    return roots, tips


def brow_opacity(au: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(n,) in [0, 1]: how much brow colour covers the skin at (|u|, v), cm: a soft fill of
    the brow's shape with the hair strokes over it (denser in the body than at the head)."""
    out = np.zeros(len(au))
    near = np.flatnonzero((au > BROW_HEAD - 0.3) & (au < BROW_TAIL + 0.5)
                          & (v > BROW_BASE - 0.6) & (v < BROW_BASE + BROW_ARCH + 0.6))
    if not len(near):
        return out
    a, b = au[near], v[near]
    s, _, _ = _brow_line(a)
    shape = _brow_shape(a, b, BROW_EDGE)
    roots, tips = _brow_hairs()
    # Each hair against the points within its reach only (a k-d tree's ball about its
    # middle), the strokes combined as layers of 80 % cover: 1 - prod(1 - 0.8 stroke).
    points = np.column_stack([a, b])
    middle, reach = 0.5 * (roots + tips), 0.5 * np.linalg.norm(tips - roots, axis=1) + 2 * BROW_HAIR_WIDTH
    found = cKDTree(points).query_ball_point(middle, reach)
    hair_of = np.repeat(np.arange(len(roots)), [len(f) for f in found])
    # Chained in C: a generator over the ~900,000 (hair, point) pairs took 2.4 s.
    point_of = np.fromiter(itertools.chain.from_iterable(found), dtype=np.int64, count=len(hair_of))
    d = (tips - roots)[hair_of]
    rel = points[point_of] - roots[hair_of]
    along = np.clip((rel * d).sum(axis=1) / (d * d).sum(axis=1), 0.0, 1.0)
    distance = np.linalg.norm(rel - along[:, None] * d, axis=1)
    # A hair thins toward its tip.
    stroke = np.clip(1.5 - distance / (BROW_HAIR_WIDTH * (1.0 - 0.6 * along)), 0.0, 1.0)
    uncovered = np.exp(np.bincount(point_of, weights=np.log1p(-0.8 * stroke), minlength=len(near)))
    hair = 1.0 - uncovered
    # The head is sparser than the body (hairs standing up, skin between them).
    fill = 0.45 - 0.25 * np.clip(1.0 - s / 0.2, 0.0, 1.0)
    wide = _brow_shape(a, b, 3.0 * BROW_EDGE)
    out[near] = np.clip(fill * shape + (1.0 - fill * shape) * 0.85 * hair * wide, 0.0, 1.0)
    return out
