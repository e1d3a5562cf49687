"""Exact mirror symmetry about x = 0 by construction: build the +x half, then mirror it."""

from __future__ import annotations

import numpy as np


def mirror_half_mesh(half_points: np.ndarray, half_triangles: np.ndarray, on_midline: np.ndarray):
    """Complete a +x half mesh with its mirror image about x = 0.

    half_points : (p, d) float, x first (d = 2 or 3); half_triangles : (t, 3) int,
    counter-clockwise; on_midline : (p,) bool, the nodes on x = 0 (shared by both halves).

    Returns (points (p + q, d), triangles (2t, 3), mirror (p + q,) int, off (q,) int): the
    mirrored copies of the q off-midline nodes are appended in order (``off`` are their
    originals), ``mirror[i]`` is node i's mirror (midline nodes map to themselves), and the
    mirrored triangles have two vertices swapped so they stay counter-clockwise.
    """
    half_count = len(half_points)
    off = np.flatnonzero(~on_midline)
    mirror_of_half = np.arange(half_count)
    mirror_of_half[off] = half_count + np.arange(len(off))
    flip = np.ones(half_points.shape[1])
    flip[0] = -1.0
    points = np.vstack([half_points, half_points[off] * flip])
    points[:half_count][on_midline, 0] = 0.0
    mirror = np.concatenate([mirror_of_half, off])
    triangles = np.vstack([half_triangles, mirror_of_half[half_triangles][:, [0, 2, 1]]])
    return points, triangles, mirror, off
