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
LIP = np.array([0.74, 0.36, 0.37])
LIP_INNER = np.array([0.58, 0.25, 0.27])
BROW = np.array([0.33, 0.23, 0.17])
NOSTRIL = np.array([0.42, 0.26, 0.22])
CHEEK = np.array([0.88, 0.58, 0.52])
LASH = np.array([0.16, 0.11, 0.09])
#: Height of the lash line above the upper lid's margin, cm (about one row of nodes: the
#: colours are per node).
LASH_LINE = 0.3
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


def render_colors(points: np.ndarray, lower_side: np.ndarray) -> np.ndarray:
    """(n, 3) per-node render colours from canonical node positions (n, 2).

    Skin tone everywhere; the vermilion red-pink (darker toward the inner, wet edge);
    eyebrows, nostrils and a touch of colour on the cheeks so the face reads as one.
    """
    u, v = points[:, 0], points[:, 1]
    au = np.abs(u)
    colors = np.tile(SKIN, (len(u), 1))
    cheek = np.exp(-(((au - 3.4) / 1.3) ** 2) - ((v - 1.4) / 1.1) ** 2)
    colors += 0.5 * cheek[:, None] * (CHEEK - SKIN)
    # Eyebrows: an arch above each eye (choice of shape), fading at its ends.
    s = np.clip((au - 1.45) / 3.6, 0.0, 1.0)
    brow_line = A.EYE_LINE + 0.95 + 0.35 * np.sin(np.pi * s**0.8) - 0.1 * s
    brow = np.exp(-(((v - brow_line) / (0.2 - 0.06 * s)) ** 2)) * ((au > 1.45) & (au < 5.05))
    brow *= np.clip(np.minimum((au - 1.45) / 0.4, (5.05 - au) / 0.6), 0.0, 1.0)
    colors += 0.8 * brow[:, None] * (BROW - colors)
    # The lash line: the upper lid's margin dark, fading above it, as the lashes and their
    # shadow make it (front view; in profile it frames the eye).
    s_lid = np.clip((au - A.EYE_INNER_CORNER[0]) / (A.EYE_OUTER_CORNER[0] - A.EYE_INNER_CORNER[0]), 0.0, 1.0)
    _, upper_lid, _ = A.eye_lid_curves(s_lid)
    inside = (au > A.EYE_INNER_CORNER[0]) & (au < A.EYE_OUTER_CORNER[0])
    above = v - upper_lid
    lash = inside * np.clip(1.0 - above / LASH_LINE, 0.0, 1.0) * (above > -0.01) * np.sin(np.pi * s_lid) ** 0.3
    colors += 0.85 * lash[:, None] * (LASH - colors)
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
    s = np.linspace(0.0, A.MOUTH_HALF_WIDTH, 400)
    border = np.vstack([np.column_stack([s, A.upper_border_height(s)]), np.column_stack([s, A.lower_border_height(s)])])
    distance, _ = cKDTree(border).query(np.column_stack([au, v]))
    tint = np.where(inside, 1.0, np.clip(1.0 - distance / BORDER_BLEND, 0.0, 1.0))[:, None]
    colors = colors + tint * (lip - colors)
    return np.clip(colors, 0.0, 1.0)
