"""Eyelashes: fringes of thin curved strands along the lid margins (render-only parts).

In profile the lashes are what shows the upper lid overhanging the eye: a dark fringe
standing forward of the lid's edge and curling up; in the front view they thicken the lash
line. Each lash is a tapered strand drawn as two crossed ribbons (one across the lid, one
along it), so it shows from the front, the side and every view between. A lash's root lies
on the margin between two margin nodes and moves with them (its binding interpolates their
displacements); the whole strand moves with its root (a translation: a blink carries the
fringe down with the lid's edge).

Figures (choices after adult lashes, scaled to this face's 3 cm eye opening): about 70
upper lashes per eye, 0.5-0.8 cm long (longest toward the outer third), leaving the margin
forward and a little down, then curling up; about 30 lower lashes, 0.12-0.22 cm, pointing
forward and down. Placement and lengths are jittered with a fixed seed, so every build is
the same.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .model import RenderPart

LASH_COLOR = np.array([0.09, 0.065, 0.055])
#: Lashes per eye, upper and lower.
UPPER_COUNT, LOWER_COUNT = 70, 30
#: Lash length range, cm, upper and lower.
UPPER_LENGTH = (0.5, 0.8)
LOWER_LENGTH = (0.12, 0.22)
#: A lash's width at its root, cm (it tapers to nothing at its tip).
ROOT_WIDTH = 0.035
#: How far a lash leaves the margin's outward direction against its lid's "up" (away from
#: the eye: up for the upper lid, down for the lower), and how far it curls toward it over
#: its length (as shares of its length): the upper lashes leave forward and a little down
#: and curl up; the lower ones leave forward and down and curl a little further down.
UPPER_DIP, UPPER_CURL = 0.35, 0.55
LOWER_DIP, LOWER_CURL = -0.3, 0.25
#: The margin's ends (shares of its length from each corner) carry no lashes.
CORNER_GAP = 0.06
#: Points along each strand (root to tip).
SEGMENTS = 4
_SEED = 23


def lid_margins(skin, side: str) -> tuple:
    """(upper, lower): one eye's margin node indices (k,), corners included, inner corner
    to outer corner, from the ``eye.<side>.rim`` chain and the ``eye.<side>.inner`` /
    ``.outer`` landmarks."""
    rim = list(skin.chains[f"eye.{side}.rim"])
    inner, outer = skin.landmarks[f"eye.{side}.inner"], skin.landmarks[f"eye.{side}.outer"]
    a = rim.index(inner)
    loop = rim[a:] + rim[:a]  # from the inner corner round the loop
    b = loop.index(outer)
    first, second = loop[: b + 1], [inner] + loop[b:][::-1]
    v = np.asarray(skin.vertices)
    if v[first[1:-1], 1].mean() > v[second[1:-1], 1].mean():
        return np.array(first), np.array(second)
    return np.array(second), np.array(first)


def eyelashes(skin, side: str, centre: np.ndarray, node_count: int) -> RenderPart:
    """The lashes of one eye (``eye.<side>.rim``) whose ball is centred at ``centre`` (3,),
    bound to the margin nodes among ``node_count`` deformable nodes."""
    v = np.asarray(skin.vertices, dtype=float)
    upper, lower = lid_margins(skin, side)
    rng = np.random.default_rng(_SEED)
    parts = [_fringe(v, upper, centre, UPPER_COUNT, UPPER_LENGTH, UPPER_DIP, UPPER_CURL, +1.0, rng),
             _fringe(v, lower, centre, LOWER_COUNT, LOWER_LENGTH, LOWER_DIP, LOWER_CURL, -1.0, rng)]
    vertices = np.vstack([p[0] for p in parts])
    triangles, rows, columns, weights = [], [], [], []
    start = 0
    for points, tris, (nodes, shares) in parts:
        triangles.append(tris + start)
        rows.append(start + np.repeat(np.arange(len(points)), 2))
        columns.append(nodes.ravel())
        weights.append(shares.ravel())
        start += len(points)
    binding = sp.csr_matrix((np.concatenate(weights), (np.concatenate(rows), np.concatenate(columns))),
                            shape=(len(vertices), node_count))
    colors = np.tile(LASH_COLOR, (len(vertices), 1))
    return RenderPart(name=f"lashes.{side}", vertices=vertices, triangles=np.vstack(triangles),
                      colors=colors, material="lash", binding=binding,
                      partner=ribbon_partners(len(vertices)))


def ribbon_partners(vertex_count: int) -> np.ndarray:
    """(vertex_count,) int: each lash vertex's partner across its ribbon (a ribbon's points
    are its left edge, its right edge, then the tip: left i pairs with right i, the tip
    with itself), for the renderer's thin strands."""
    ribbon = 2 * SEGMENTS + 1
    i = np.arange(SEGMENTS)
    local = np.r_[SEGMENTS + i, i, 2 * SEGMENTS]
    starts = ribbon * np.arange(vertex_count // ribbon)
    return (starts[:, None] + local[None]).ravel()


def _fringe(v, margin, centre, count, length_range, dip, curl, up, rng):
    """(points (p, 3), triangles (t, 3), (nodes (p, 2), shares (p, 2))): ``count`` lashes
    along the margin polyline ``margin`` (node indices, corner to corner); ``up`` is +1 for
    the upper lid (lashes dip down, then curl up) and -1 for the lower."""
    line = v[margin]
    step = np.linalg.norm(np.diff(line, axis=0), axis=1)
    arc = np.r_[0.0, np.cumsum(step)]
    s = (np.arange(count) + rng.uniform(0.2, 0.8, count)) / count
    s = CORNER_GAP + (1.0 - 2.0 * CORNER_GAP) * s
    where = s * arc[-1]
    segment = np.clip(np.searchsorted(arc, where) - 1, 0, len(step) - 1)
    t = (where - arc[segment]) / step[segment]
    roots = line[segment] + t[:, None] * (line[segment + 1] - line[segment])
    nodes = np.column_stack([np.asarray(margin)[segment], np.asarray(margin)[segment + 1]])
    shares = np.column_stack([1.0 - t, t])
    # Longest over the outer third (the lid's middle and outer part), short at the corners.
    profile = np.sin(np.pi * s**1.2) ** 0.6
    length = (length_range[0] + (length_range[1] - length_range[0]) * profile) * rng.uniform(0.85, 1.1, count)
    outward = roots - centre
    outward /= np.linalg.norm(outward, axis=1, keepdims=True)
    vertical = np.array([0.0, up, 0.0])
    # The lid's side: "up" for the lid, taken square to the outward direction.
    lid_up = vertical - (outward @ vertical)[:, None] * outward
    lid_up /= np.linalg.norm(lid_up, axis=1, keepdims=True)
    tangent = np.gradient(line, axis=0)[segment]
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    jitter = rng.normal(0.0, 0.08, (count, 2))
    start = outward - (dip + jitter[:, :1]) * lid_up
    start /= np.linalg.norm(start, axis=1, keepdims=True)
    u = np.linspace(0.0, 1.0, SEGMENTS + 1)
    # (count, SEGMENTS + 1, 3): root + L (u start + curl u^2 lid_up), a gentle arc.
    spine = roots[:, None] + length[:, None, None] * (
        u[None, :, None] * start[:, None] + ((curl + jitter[:, 1:]) * u**2)[..., None] * lid_up[:, None]
        + (0.15 * (s[:, None] - 0.5) * u**2)[..., None] * tangent[:, None])
    across = np.cross(start, tangent)
    across /= np.linalg.norm(across, axis=1, keepdims=True)
    # The ribbon across the lid spreads away from the ball (its root side on the margin), so
    # no lash reaches behind the margin into the ball.
    across *= np.where((across * outward).sum(axis=1) < 0.0, -1.0, 1.0)[:, None]
    half = 0.5 * ROOT_WIDTH * (1.0 - u)  # tapering to the tip
    points = []
    per_lash = 2 * (2 * SEGMENTS + 1)
    for side_direction, centred in ((tangent, True), (across, False)):
        left = spine - (half if centred else 0.0 * half)[None, :, None] * side_direction[:, None]
        right = spine + (half if centred else 2.0 * half)[None, :, None] * side_direction[:, None]
        # Per lash: left and right at each point but the tip, where they meet.
        ribbon = np.concatenate([left[:, :-1], right[:, :-1], spine[:, -1:]], axis=1)  # (count, 2S + 1, 3)
        points.append(ribbon)
    points = np.concatenate(points, axis=1)  # (count, per_lash, 3)
    i = np.arange(SEGMENTS - 1)
    quads = []
    for offset in (0, 2 * SEGMENTS + 1):
        l, r, tip = offset + i, offset + SEGMENTS + i, offset + 2 * SEGMENTS
        quads.append(np.column_stack([l, r, r + 1]))
        quads.append(np.column_stack([l, r + 1, l + 1]))
        quads.append(np.array([[offset + SEGMENTS - 1, offset + 2 * SEGMENTS - 1, tip]]))
    local = np.vstack(quads)
    triangles = (local[None] + per_lash * np.arange(count)[:, None, None]).reshape(-1, 3)
    points = points.reshape(-1, 3)
    owner = np.repeat(np.arange(count), per_lash)
    return points, triangles, (nodes[owner], shares[owner])
