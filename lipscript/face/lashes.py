"""Eyelashes: fringes of thin curved strands along the lid margins (render-only parts).

In profile the lashes are what shows the upper lid overhanging the eye: a dark fringe
standing forward of the lid's edge and curling up; in the front view they thicken the lash
line. Each lash is a tapered strand drawn as two crossed ribbons (one across the lid, one
along it), so it shows from the front, the side and every view between. A lash's root lies
on the margin between two margin nodes and moves with them (its binding interpolates their
displacements); the whole strand moves with its root (a translation: a blink carries the
fringe down with the lid's edge).

Figures (choices after adult lashes, scaled to this face's 3 cm eye opening): about 100
upper lashes per eye, denser toward the outer corner (:data:`UPPER_DENSITY`), 0.3-0.75 cm
long (short at the inner corner, longest over the outer third), in a tidy fringe: all leave
the margin forward (between the lid's own outward direction and the view's, so they stand
nearly parallel rather than splayed about the ball), sweep on forward and then curl up; about
24 lower lashes, 0.08-0.2 cm, thinner, forward and down. Placement, lengths and directions
are jittered a little with a fixed seed, so every build is the same.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .model import RenderPart

LASH_COLOR = np.array([0.09, 0.065, 0.055])
#: Lashes per eye, upper and lower.
UPPER_COUNT, LOWER_COUNT = 100, 24
#: Lash length range, cm, upper and lower.
UPPER_LENGTH = (0.3, 0.75)
LOWER_LENGTH = (0.08, 0.2)
#: How much denser the upper lashes stand at the outer corner than at the inner (linearly
#: along the margin).
UPPER_DENSITY = 2.2
#: A lash's width at its root, cm (it tapers to nothing at its tip); the lower ones are
#: thinner by this share.
ROOT_WIDTH = 0.03
LOWER_WIDTH_SHARE = 0.7
#: How far a lash's root stands off its margin point, away from the ball's centre, cm: the
#: margin's chords between nodes dip toward the ball, and a root's sides must stay clear.
ROOT_LIFT = 0.02
#: How far a lash leaves the margin's outward direction against its lid's "up" (away from
#: the eye: up for the upper lid, down for the lower), and how far it curls toward it over
#: its length (as shares of its length): the upper lashes leave straight forward, sweep on
#: and curl up over their outer half; the lower ones leave forward and down.
UPPER_DIP, UPPER_CURL = 0.1, 0.6
LOWER_DIP, LOWER_CURL = -0.3, 0.25
#: How far a lash's first direction turns from the lid's outward direction (away from the
#: ball's centre, which splays the lashes like a sun's rays) to the face's forward (+z).
FORWARD_SHARE = 0.55
#: How far the lashes lean along the margin toward their corner by their tips (as a share
#: of their length per unit of margin share from 0.4 of the way out): the outer ones sweep
#: toward the temple, as they do.
FAN = 0.35
#: Spread of the lashes' directions and lengths (standard deviation, share).
DIRECTION_JITTER, LENGTH_JITTER = 0.035, 0.06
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
             _fringe(v, lower, centre, LOWER_COUNT, LOWER_LENGTH, LOWER_DIP, LOWER_CURL, -1.0, rng,
                     width=ROOT_WIDTH * LOWER_WIDTH_SHARE)]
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


def _placement(count: int, up: float, rng) -> np.ndarray:
    """(count,) increasing shares of the margin's length, inner corner 0 to outer 1, where
    the lashes stand: the upper ones (``up`` > 0) denser toward the outer corner
    (:data:`UPPER_DENSITY`), the lower evenly; jittered, and none within CORNER_GAP of a
    corner."""
    u = (np.arange(count) + rng.uniform(0.25, 0.75, count)) / count
    if up > 0:
        # The inverse of the cumulative share of a density rising linearly 1 -> UPPER_DENSITY.
        k = UPPER_DENSITY - 1.0
        u = (np.sqrt(1.0 + k * (k + 2.0) * u) - 1.0) / k
    return CORNER_GAP + (1.0 - 2.0 * CORNER_GAP) * u


def _length_profile(s: np.ndarray, up: float) -> np.ndarray:
    """(k,) 0 to 1 along a lid's length range at margin shares ``s``: upper lashes grow from
    short at the inner corner to longest over the outer third and shorten a little at the
    outer corner; lower ones are longest in the middle."""
    if up > 0:
        return np.clip(np.interp(s, [0.0, 0.3, 0.65, 0.85, 1.0], [0.0, 0.45, 1.0, 0.95, 0.6]), 0.0, 1.0)
    return np.sin(np.pi * s) ** 0.8


def _fringe(v, margin, centre, count, length_range, dip, curl, up, rng, width=ROOT_WIDTH):
    """(points (p, 3), triangles (t, 3), (nodes (p, 2), shares (p, 2))): ``count`` lashes
    along the margin polyline ``margin`` (node indices, corner to corner); ``up`` is +1 for
    the upper lid (lashes leave forward, then curl up) and -1 for the lower; ``width`` is
    their width at the root, cm."""
    line = v[margin]
    step = np.linalg.norm(np.diff(line, axis=0), axis=1)
    arc = np.r_[0.0, np.cumsum(step)]
    # Shares of the margin from its inner corner (margins run inner to outer).
    s = _placement(count, up, rng)
    where = s * arc[-1]
    segment = np.clip(np.searchsorted(arc, where) - 1, 0, len(step) - 1)
    t = (where - arc[segment]) / step[segment]
    roots = line[segment] + t[:, None] * (line[segment + 1] - line[segment])
    nodes = np.column_stack([np.asarray(margin)[segment], np.asarray(margin)[segment + 1]])
    shares = np.column_stack([1.0 - t, t])
    profile = _length_profile(s, up)
    length = ((length_range[0] + (length_range[1] - length_range[0]) * profile)
              * np.clip(rng.normal(1.0, LENGTH_JITTER, count), 0.85, 1.15))
    radial = roots - centre
    radial /= np.linalg.norm(radial, axis=1, keepdims=True)
    # Forward more than away from the ball: the fringe stands nearly parallel.
    outward = (1.0 - FORWARD_SHARE) * radial + FORWARD_SHARE * np.array([0.0, 0.0, 1.0])
    outward /= np.linalg.norm(outward, axis=1, keepdims=True)
    vertical = np.array([0.0, up, 0.0])
    # The lid's side: "up" for the lid, taken square to the outward direction.
    lid_up = vertical - (outward @ vertical)[:, None] * outward
    lid_up /= np.linalg.norm(lid_up, axis=1, keepdims=True)
    tangent = np.gradient(line, axis=0)[segment]
    # Square to the ball's radius: a root's sides lie no nearer the ball than the margin.
    tangent -= (tangent * radial).sum(axis=1, keepdims=True) * radial
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    jitter = rng.normal(0.0, DIRECTION_JITTER, (count, 2))
    start = outward - (dip + jitter[:, :1]) * lid_up
    start /= np.linalg.norm(start, axis=1, keepdims=True)
    u = np.linspace(0.0, 1.0, SEGMENTS + 1)
    # (count, SEGMENTS + 1, 3): root + L (u start + curl u^2 lid_up), a gentle arc.
    spine = (roots + ROOT_LIFT * radial)[:, None] + length[:, None, None] * (
        u[None, :, None] * start[:, None] + ((curl + jitter[:, 1:]) * u**2)[..., None] * lid_up[:, None]
        + (FAN * (s[:, None] - 0.4) * u**2)[..., None] * tangent[:, None])
    across = np.cross(start, tangent)
    across /= np.linalg.norm(across, axis=1, keepdims=True)
    # The ribbon across the lid spreads away from the ball (its root side on the margin), so
    # no lash reaches behind the margin into the ball.
    across *= np.where((across * radial).sum(axis=1) < 0.0, -1.0, 1.0)[:, None]
    half = 0.5 * width * (1.0 - u)  # tapering to the tip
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


#: The lid margins' visible thickness (render-only strips: the skin's own edge lies on the
#: ball): how far each strip reaches from its lid's edge over the ball into the opening, cm
#: (the lower lid's flat margin catches the light as a band ~1 mm deep above its lashes; the
#: upper lid's faces down and shows as a thin shaded edge), and how far in front of the
#: ball's sphere its inner edge lies, cm (behind the skin's edge, parts.EYEBALL_SINK in front).
MARGIN_WIDTH = {"upper": 0.03, "lower": 0.07}
MARGIN_LIFT = 0.012
#: How far behind the skin's edge a strip starts, cm (the skin overlaps it: no seam).
MARGIN_TUCK = 0.002
#: The margin's colours (sRGB): where it leaves the skin, and its moist inner edge against
#: the eye (the grey line and the tear meniscus: pinker, darker).
MARGIN_SKIN = np.array([0.80, 0.58, 0.52])
MARGIN_WET = np.array([0.66, 0.40, 0.38])
#: Rows of a strip, from the skin's edge to its inner edge.
MARGIN_ROWS = 3


def lid_margin_strips(skin, side: str, centre: np.ndarray, node_count: int, ball: RenderPart,
                      sink: float) -> RenderPart:
    """The thickness of one eye's lid margins (``eye.<side>.rim``; its drawn eyeball
    ``ball``, centred at ``centre`` (3,), ``sink`` cm behind the margin nodes): for each lid
    a strip from its margin nodes over the ball into the opening (:data:`MARGIN_WIDTH`,
    tapering to nothing at the corners), curving from the skin's edge down to
    :data:`MARGIN_LIFT` over the ball (never under it), each vertex moving with its margin
    node (a blink carries it)."""
    v = np.asarray(skin.vertices, dtype=float)
    upper, lower = lid_margins(skin, side)
    opening = v[np.r_[upper, lower]].mean(axis=0)
    vertices, triangles, owners, colors = [], [], [], []
    for lid, nodes in (("upper", upper), ("lower", lower)):
        line = v[nodes]
        radial = line - centre
        distance = np.linalg.norm(radial, axis=1, keepdims=True)
        radial /= distance
        tangent = np.gradient(line, axis=0)
        inward = np.cross(radial, tangent)
        inward -= (inward * radial).sum(axis=1, keepdims=True) * radial
        inward /= np.linalg.norm(inward, axis=1, keepdims=True)
        inward *= np.sign(((opening - line) * inward).sum(axis=1, keepdims=True))
        along = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(line, axis=0), axis=1))]
        taper = np.sin(np.pi * along / along[-1]) ** 0.5
        u = np.linspace(0.0, 1.0, MARGIN_ROWS)
        # (rows, k, 3): across the strip, from the skin's edge (a hair behind it) round to
        # the ball: a quarter circle's profile, so the margin reads rounded, not cut.
        reach = MARGIN_WIDTH[lid] * taper[None, :, None] * np.sin(0.5 * np.pi * u)[:, None, None]
        drop = sink - MARGIN_LIFT - MARGIN_TUCK
        depth = distance[None] - MARGIN_TUCK - drop * (1.0 - np.cos(0.5 * np.pi * u))[:, None, None]
        points = centre + depth * radial[None] + reach * inward[None]
        # Never under the ball (its cap swells under the lids toward the cornea and the
        # corners): at least MARGIN_LIFT in front of it along each point's own direction.
        offset = (points - centre).reshape(-1, 3)
        distance_now = np.linalg.norm(offset, axis=1)
        floor = _ball_distance(offset / distance_now[:, None], centre, ball) + MARGIN_LIFT
        points = (centre + offset * (np.maximum(distance_now, floor) / distance_now)[:, None]).reshape(points.shape)
        start = sum(len(p) for p in vertices)
        vertices.append(points.reshape(-1, 3))
        owners.append(np.tile(nodes, MARGIN_ROWS))
        colors.append(np.repeat(MARGIN_SKIN[None] + u[:, None] ** 1.5 * (MARGIN_WET - MARGIN_SKIN)[None],
                                len(nodes), axis=0))
        k = len(nodes)
        index = start + np.arange(MARGIN_ROWS * k).reshape(MARGIN_ROWS, k)
        a, b, c, d = index[:-1, :-1], index[:-1, 1:], index[1:, 1:], index[1:, :-1]
        triangles.append(np.vstack([np.column_stack([a.ravel(), b.ravel(), c.ravel()]),
                                    np.column_stack([a.ravel(), c.ravel(), d.ravel()])]))
    vertices = np.vstack(vertices)
    owner = np.concatenate(owners)
    binding = sp.csr_matrix((np.ones(len(vertices)), (np.arange(len(vertices)), owner)),
                            shape=(len(vertices), node_count))
    return RenderPart(name=f"lids.{side}", vertices=vertices, triangles=np.vstack(triangles),
                      colors=np.vstack(colors), material="lip", binding=binding)


def _ball_distance(directions: np.ndarray, origin: np.ndarray, ball: RenderPart) -> np.ndarray:
    """(k,) cm from ``origin`` along each unit direction (k, 3) to the farthest of the
    ``ball`` part's triangles it crosses (Moller-Trumbore; 0 where it crosses none)."""
    a, b, c = (np.asarray(ball.vertices)[np.asarray(ball.triangles)[:, i]] for i in range(3))
    e1, e2 = b - a, c - a
    p = np.cross(directions[:, None, :], e2[None])
    det = (p * e1[None]).sum(axis=-1)
    safe = np.where(np.abs(det) < 1e-12, 1.0, det)
    t0 = origin - a
    u = (p * t0[None]).sum(axis=-1) / safe
    q = np.cross(t0, e1)
    w = (directions[:, None, :] * q[None]).sum(axis=-1) / safe
    t = (q[None] * e2[None]).sum(axis=-1) / safe
    hit = (np.abs(det) > 1e-12) & (u >= -1e-9) & (w >= -1e-9) & (u + w <= 1 + 1e-9) & (t > 0)
    return np.where(hit, t, 0.0).max(axis=1)
