"""Blinks: the upper eyelids close and open on a fixed, natural schedule (``@blink on|off``).

A blink is two pose columns and a weight curve. The columns are the skin's FE responses
(minimum strain energy) to moving the upper lid margins — released from the eyeball rims'
support for the purpose — along the eyeball, half-way and all the way down to the lower lid;
the lid skin above follows as the FE model says. Each node travels the parabola through its
open, half-shut and shut places (a close fit to its arc over the ball), written as a
quadratic Bézier curve so that both weights stay in [0, 1] (morph-target players expect
that): the columns are the curve's control point ``blink.arc`` (2H − S/2 for the half-shut
displacement H and the shut one S) and ``blink.closed`` (S), and a closure c(t) in [0, 1]
gives them the weights (2c(1 − c), c²). The result is still ``rest + Σ w_j D_j``.

Schedule (choices within published ranges): a blink closes in 80 ms, stays shut 40 ms and
opens in 160 ms, 280 ms in all (spontaneous blinks last 100–400 ms, closing faster than
opening: VanderWerf et al. 2003); the first starts 1.9 s into a script and the next follow
3.1, 4.4, 2.6, 5.2 and 3.7 s apart, over and over (a mean of 3.8 s, about 16 a minute; people
at rest or talking blink 15–26 times a minute, Bentivoglio et al. 1997). Fixed, so the same
script gives the same frames.
"""

from __future__ import annotations

import numpy as np

#: Column names.
NAMES = ("blink.arc", "blink.closed")
#: The closure's phases, s: closing, shut, opening.
CLOSE_S, SHUT_S, OPEN_S = 0.08, 0.04, 0.16
#: When the first blink starts, and the gaps between blink starts after it, s (cycled).
FIRST_S = 1.9
GAPS_S = (3.1, 4.4, 2.6, 5.2, 3.7)
#: Where a closed upper lid's margin stops above the lower lid's, cm, and how far clear of
#: the eyeball it passes.
CLOSED_ABOVE_LOWER = -0.08
LID_CLEARANCE = 0.1
#: How far clear of the ball the upper lid's margin itself lies shut, cm: little more than
#: the lower lid's (:data:`LOWER_LID_CLEARANCE`), so that the two margins meet at nearly one
#: depth and no line of sight (in profile, along the lids) runs between them to the ball;
#: half-way it passes as the lid does, and the lid above the margin keeps
#: :data:`LID_CLEARANCE`.
MARGIN_CLEARANCE = 0.03
#: How far in front of the lower lid's skin the shut upper margin lies where it overlaps
#: it, cm (the lids touch; they do not pass into each other: the skin solve leaves the lower
#: lid up to 0.15 mm nearer than its targets put it, so 0.05 mm was not enough).
MARGIN_GAP = 0.02
#: The upper lid's height above its margin that unrolls over the ball as it closes, cm
#: (choice: up to the lid crease; the brows above it are held).
LID_HEIGHT = 0.85
#: The height above the margin that turns with it as one (the tarsal plate, a stiff plate
#: about 8-10 mm tall in the lid, of which the part below the skin fold shows), cm: the lid
#: skin stretches above it, toward the crease, not along the margin's lash line.
TARSUS_HEIGHT = 0.3
#: How far the lower lid's margin rises over the ball in a blink, cm, how far below it the
#: skin rises with it, and how far clear of the ball it passes (choices: the lower lid
#: moves 1-2 mm, up and inward, in a spontaneous blink).
LOWER_LID_RISE = 0.12
LOWER_LID_DEPTH = 0.5
LOWER_LID_CLEARANCE = 0.01
#: The closures at which the solved lids are checked against the balls' triangles, how far
#: in front of a ball every lid triangle must stay, cm, how many rounds of pushing lid nodes
#: out the solve may take, and how much further than the shortfall a node is pushed, cm.
CHECK_CLOSURES = tuple(np.r_[np.arange(2, 13) / 64.0, np.arange(2, 9) / 8.0])
MIN_TRIANGLE_CLEARANCE = 0.01
CORRECTION_ROUNDS = 6
PUSH_SLACK = 0.002
#: Bump when the meaning of the cached columns changes.
_BASIS_VERSION = "blink-21"


def blink_starts(duration: float) -> np.ndarray:
    """(k,) the start times, s, of the blinks that begin before ``duration`` s (k grows
    linearly with the duration, about 16 a minute)."""
    duration = float(duration)
    if not duration > FIRST_S:
        return np.zeros(0)
    # Every gap is at least min(GAPS_S), so this many cover the duration; the running sum
    # (np.cumsum adds left to right, as a loop would) gives the same floats as adding the
    # gaps one by one.
    count = int((duration - FIRST_S) / min(GAPS_S)) + 2
    starts = np.cumsum(np.concatenate([[FIRST_S], np.resize(np.asarray(GAPS_S, dtype=float),
                                                              count - 1)]))
    return starts[starts < duration]


#: How long one blink lasts, s: closing, shut, opening.
BLINK_S = CLOSE_S + SHUT_S + OPEN_S
#: How many of the latest blink starts at or before an instant may still be under way then
#: (each blink is over long before the shortest gap has passed: one; two for safety).
_NEAR_BLINKS = 2


def closure(times, starts) -> np.ndarray:
    """(F,) the lids' closure, 0 open to 1 shut, at ``times`` (F,) s, for the blinks
    starting at ``starts`` (k,) s, increasing (smoothstep phases: C¹).

    Only the blinks that started last before an instant can be under way then, so each
    instant looks up its latest starts (``np.searchsorted``): time and memory are linear
    in F + k, never F × k."""
    t = np.asarray(times, dtype=float).reshape(-1)
    starts = np.asarray(starts, dtype=float).reshape(-1)
    value = np.zeros(len(t))
    if not len(starts) or not len(t):
        return value
    latest = np.searchsorted(starts, t, side="right") - 1  # (F,) the last start <= t, or -1
    for back in range(_NEAR_BLINKS):
        index = latest - back
        valid = index >= 0
        since = t - starts[np.maximum(index, 0)]
        value = np.maximum(value, np.where(valid, _closure_since(since), 0.0))
    return value


def _closure_since(t: np.ndarray) -> np.ndarray:
    """(F,) one blink's closure ``t`` s after it started (0 before and after it)."""
    closing = _smoothstep(t / CLOSE_S)
    opening = _smoothstep((t - CLOSE_S - SHUT_S) / OPEN_S)
    value = np.where(t < CLOSE_S + SHUT_S, closing, 1.0 - opening)
    return np.where((t < 0) | (t > CLOSE_S + SHUT_S + OPEN_S), 0.0, value)


def _smoothstep(t):
    t = np.clip(t, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def weights(c: np.ndarray) -> np.ndarray:
    """(F, 2) the weights, in [0, 1], of the ``blink.arc`` and ``blink.closed`` columns for
    closures ``c`` (F,): the quadratic Bézier weights (2c(1 − c), c²) of the parabola each
    node travels through its open, half-shut and shut places (a close fit to its arc over
    the ball; two chords would cut the cornea's bulge)."""
    c = np.asarray(c, dtype=float)
    return np.column_stack([2.0 * c * (1.0 - c), c * c])


def _through_half(c: np.ndarray) -> np.ndarray:
    """(F, 2) the same parabola's weights over the half-shut and shut displacements
    (4c(1 − c), c(2c − 1)), as the solve works with them."""
    c = np.asarray(c, dtype=float)
    return np.column_stack([4.0 * c * (1.0 - c), c * (2.0 * c - 1.0)])


def _lids(skin, side: str):
    """(upper, lower) margin node indices of one eye, corners excluded, inner to outer."""
    from ..face.lashes import lid_margins

    upper, lower = lid_margins(skin, side)
    return upper[1:-1], lower[1:-1]


def lid_targets(face, fraction: float) -> tuple:
    """(nodes (k,), displacements (k, 3)): the lids moved ``fraction`` of the way shut over
    the eyeballs (both eyes).

    Every lid node turns about the horizontal line through its eyeball's centre (so it keeps
    its distance from the centre and its x: it slides over the ball, as a real lid slides
    over the cornea). An upper margin node turns from its open angle to the lower lid's
    margin below it (risen, :data:`LOWER_LID_RISE`; the closed lid stops
    :data:`CLOSED_ABOVE_LOWER` above it); the upper lid's skin above the margin turns by the
    margin's sweep at its x (interpolated along the margin, so neighbouring columns of the
    lid move alike) times a share that is 1 up to :data:`TARSUS_HEIGHT` above the margin and
    falls smoothly to 0 at the crease
    (:data:`LID_HEIGHT` above it), so the lid unrolls evenly over the ball and the brow
    above (:func:`brow_nodes`, held in the solve) stays. The lower lid and the skin up to
    :data:`LOWER_LID_DEPTH` below it rise likewise. Nothing passes nearer the centre than
    the drawn ball (its triangles, ray-cast) plus :data:`LID_CLEARANCE` for the upper lid
    (:data:`MARGIN_CLEARANCE` for its margin), :data:`LOWER_LID_CLEARANCE` for the lower,
    along its path.
    """
    from ..face.parts import eyeball_centre

    skin = face.skin
    v = np.asarray(skin.vertices, dtype=float)
    nodes, moves = [], []
    lid_nodes = _eyelid_nodes(skin)
    for side in ("left", "right"):
        if not skin.chains.get(f"eye.{side}.rim"):
            continue
        upper, lower = _lids(skin, side)
        centre = eyeball_centre(v[list(skin.chains[f"eye.{side}.rim"])])
        corners = v[[skin.landmarks[f"eye.{side}.inner"], skin.landmarks[f"eye.{side}.outer"]], 0]
        inside = lid_nodes[(v[lid_nodes, 0] > corners.min()) & (v[lid_nodes, 0] < corners.max())]
        up_order, low_order = np.argsort(v[upper, 0]), np.argsort(v[lower, 0])

        def along(nodes_, x):  # the margin ``nodes_``' (y, z) at ``x``, interpolated in x
            order = np.argsort(v[nodes_, 0])
            return np.column_stack([np.interp(x, v[nodes_, 0][order], v[nodes_, k][order]) for k in (1, 2)])

        def angle(yz):  # the angle about the centre's x-line: 0 straight ahead, up positive
            return np.arctan2(yz[:, 0] - centre[1], yz[:, 1] - centre[2])

        # The lower lid: its margin rises LOWER_LID_RISE (as an arc over the ball), the skin
        # below it less, to nothing LOWER_LID_DEPTH down.
        low_yz = v[lower][:, 1:]
        low_reach = np.hypot(low_yz[:, 0] - centre[1], low_yz[:, 1] - centre[2])
        low_rise = LOWER_LID_RISE / low_reach  # (lower,) radians
        below = inside[v[inside, 1] < np.interp(v[inside, 0], v[lower, 0][low_order], v[lower, 1][low_order]) - 1e-6]
        depth = np.interp(v[below, 0], v[lower, 0][low_order], v[lower, 1][low_order]) - v[below, 1]
        lower_share = np.clip(1.0 - depth / LOWER_LID_DEPTH, 0.0, 1.0)
        lower_sweep = np.interp(v[below, 0], v[lower, 0][low_order], low_rise[low_order]) * lower_share
        # The upper margin's sweep: down to the risen lower lid, CLOSED_ABOVE_LOWER above it.
        up_yz = v[upper][:, 1:]
        up_reach = np.hypot(up_yz[:, 0] - centre[1], up_yz[:, 1] - centre[2])
        risen = angle(along(lower, v[upper, 0])) + np.interp(v[upper, 0], v[lower, 0][low_order], low_rise[low_order])
        sweep = angle(up_yz) - (risen + CLOSED_ABOVE_LOWER / up_reach)  # (upper,) radians, > 0
        above = inside[v[inside, 1] > np.interp(v[inside, 0], v[upper, 0][up_order], v[upper, 1][up_order]) + 1e-6]
        height = v[above, 1] - np.interp(v[above, 0], v[upper, 0][up_order], v[upper, 1][up_order])
        share = 1.0 - _smoothstep((height - TARSUS_HEIGHT) / (LID_HEIGHT - TARSUS_HEIGHT))
        above_sweep = np.interp(v[above, 0], v[upper, 0][up_order], sweep[up_order]) * share
        # The lower lid first: the upper margin then stays in front of its moved skin.
        groups = ((lower, low_rise, LOWER_LID_CLEARANCE),
                  (below[lower_share > 0], lower_sweep[lower_share > 0], LOWER_LID_CLEARANCE),
                  (upper, -sweep, None), (above[share > 0], -above_sweep[share > 0], LID_CLEARANCE))
        moved = v.copy()
        for k, (group, turn, clearance) in enumerate(groups):
            if not len(group):
                continue
            offset = v[group] - centre
            radius = np.linalg.norm(offset, axis=1)
            direction = offset / radius[:, None]
            # Clear of the ball where it ends and all along its way there (the ball bulges
            # between the lids, toward the cornea), never nearer than it started; shut, only
            # the end of its way counts (the last 10 %): past the cornea the lid comes back
            # onto the lower lid, the half-shut place carrying it out over the cornea.
            path = np.max([_ball_radius(face, side, centre, _turn_about_x(direction, step * fraction * turn))
                           for step in np.linspace(0.0 if fraction <= 0.5 else 0.9, 1.0, 6)], axis=0)
            # The clearance grows with the closure, from the lid's rest distance; the upper
            # margin's grows as the lid's to half-way, then eases to MARGIN_CLEARANCE shut.
            if k == 2:
                clearance = (fraction * LID_CLEARANCE if fraction <= 0.5 else
                             0.5 * LID_CLEARANCE + (2 * fraction - 1) * (MARGIN_CLEARANCE - 0.5 * LID_CLEARANCE))
            else:
                clearance = fraction * clearance
            reach = np.maximum(radius, path + clearance)
            turned = _turn_about_x(direction, fraction * turn)
            if k == 2:
                # Where the upper margin comes down over the lower lid (shut it passes
                # CLOSED_ABOVE_LOWER below the lower margin) it lies on the lower lid's moved
                # skin, MARGIN_GAP in front of it, not inside it.
                triangles = np.asarray(skin.triangles)
                with_upper = np.isin(triangles, np.r_[upper, above]).any(axis=1)
                lid = triangles[~with_upper & np.isin(triangles, np.r_[lower, below]).any(axis=1)]
                skin_reach = _farthest_hits(turned, centre, moved[lid])
                reach = np.where(np.isfinite(skin_reach), np.maximum(reach, skin_reach + MARGIN_GAP), reach)
            moved[group] = centre + reach[:, None] * turned
            nodes.append(group)
            moves.append(moved[group] - v[group])
    if not nodes:
        return np.zeros(0, dtype=np.int64), np.zeros((0, 3))
    return np.concatenate(nodes), np.vstack(moves)


def _turn_about_x(directions: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """(k, 3) ``directions`` turned by ``angles`` (k,) radians about +x (positive: the
    front (+z) toward up (+y))."""
    c, s = np.cos(angles), np.sin(angles)
    y, z = directions[:, 1], directions[:, 2]
    return np.column_stack([directions[:, 0], c * y + s * z, -s * y + c * z])


def _eyelid_nodes(skin) -> np.ndarray:
    """(k,) skin nodes of the ``eyelid`` region free in x, y and z (the rims excluded)."""
    tris = skin.regions.get("eyelid")
    if tris is None or not len(tris):
        return np.zeros(0, dtype=np.int64)
    nodes = np.unique(np.asarray(skin.triangles)[np.asarray(tris)])
    return nodes[~np.asarray(skin.fixed)[nodes, :3].any(axis=1)]


def _ball_radius(face, side: str, centre: np.ndarray, directions: np.ndarray, miss=None) -> np.ndarray:
    """(k,) the drawn eyeball's radius about ``centre`` along unit ``directions`` (k, 3): the
    farthest crossing of each ray with its triangles (the cap; 2 cm over the iris, less
    toward the lid margins); where a ray misses the cap, ``miss``, or by default the
    nearest vertex's radius."""
    part = next((p for p in face.parts if p.name == f"eye.{side}"), None)
    if part is None:
        return np.zeros(len(directions))
    vertices = np.asarray(part.vertices, dtype=float)
    farthest = _farthest_hits(directions, centre, vertices[np.asarray(part.triangles)])
    if miss is not None:
        return np.where(np.isfinite(farthest), farthest, miss)
    offset = vertices - centre
    radius = np.linalg.norm(offset, axis=1)
    nearest = radius[np.argmax(directions @ (offset / radius[:, None]).T, axis=1)]
    return np.where(np.isfinite(farthest), farthest, nearest)


#: Rays and triangles nearer than this to the plane through the origin facing +z (the
#: cosine of their angle with it) are cast by brute force, not binned.
_BIN_MIN_Z = 0.05
#: Up to this many rays are paired with triangles by cones, not binned.
_CONE_RAYS = 32


def _farthest_hits(directions: np.ndarray, origin: np.ndarray, corners: np.ndarray,
                   which: bool = False):
    """(k,) the farthest crossing, along each unit ray ``directions`` (k, 3) from ``origin``
    (3,), of the triangles ``corners`` (t, 3, 3) (Moller-Trumbore), -inf where a ray misses
    them all (and with ``which``, (k,) the triangle hit, -1 for none).

    Exact, and binned so that a ray is tried only against the triangles it may cross: seen
    from ``origin``, a flat triangle in front of it projects onto the plane z = 1 (the
    gnomonic projection, which keeps straight lines straight) as exactly the triangle of its
    corners' projections, so a ray can only cross the triangles whose projected bounding
    box covers the grid cell its own projection falls in. Rays and triangles that reach
    toward the plane z = 0 (:data:`_BIN_MIN_Z`) are tried against each other by brute
    force."""
    directions = np.asarray(directions, dtype=float)
    origin = np.asarray(origin, dtype=float)
    corners = np.asarray(corners, dtype=float)
    out = np.full(len(directions), -np.inf)
    index = np.full(len(directions), -1)
    if not len(directions) or not len(corners):
        return (out, index) if which else out
    rel = corners - origin
    if len(directions) <= _CONE_RAYS:
        # Few pairs (a handful of rays): a cone about each triangle, seen from the origin,
        # finds the pairs that may cross for less than binning the triangles would cost.
        pairs = [_cone_pairs(directions, rel)]
    else:
        ahead_tri = (rel[..., 2] > _BIN_MIN_Z * np.linalg.norm(rel, axis=2)).all(axis=1)
        ahead_ray = directions[:, 2] > _BIN_MIN_Z
        rays, tris = np.flatnonzero(ahead_ray), np.flatnonzero(ahead_tri)
        pairs = [_binned_pairs(directions[rays], rel[tris])]
        # Everything else, brute force: rays off the plane against every triangle, and the
        # binned rays against the triangles that could not be binned.
        others, unbinned = np.flatnonzero(~ahead_ray), np.flatnonzero(~ahead_tri)
        for ray_set, tri_set in ((others, np.arange(len(corners))), (rays, unbinned)):
            if len(ray_set) and len(tri_set):
                r, t = np.meshgrid(np.arange(len(ray_set)), np.arange(len(tri_set)), indexing="ij")
                pairs.append((ray_set[r.ravel()], tri_set[t.ravel()]))
        pairs[0] = (rays[pairs[0][0]], tris[pairs[0][1]])
    ray, tri = (np.concatenate(parts) for parts in zip(*pairs))
    # Tried in triangle order within each ray, so that of equally far crossings (an edge
    # two triangles share) the lower-numbered triangle is named, as a scan would.
    order = np.lexsort((tri, ray))
    ray, tri = ray[order], tri[order]
    for start in range(0, len(ray), 1 << 18):  # bounds the (pairs, 3) work arrays
        r, t = ray[start:start + (1 << 18)], tri[start:start + (1 << 18)]
        distance = _crossings(directions[r], rel[t])
        hit = np.isfinite(distance)
        r, t, distance = r[hit], t[hit], distance[hit]
        # The farthest crossing of each ray in this batch: the last of each ray's run when
        # sorted by (ray, distance, -triangle).
        pick = np.lexsort((-t, distance, r))
        r, t, distance = r[pick], t[pick], distance[pick]
        last = np.ones(len(r), dtype=bool)
        last[:-1] = r[1:] != r[:-1]
        r, t, distance = r[last], t[last], distance[last]
        better = distance > out[r]
        out[r[better]] = distance[better]
        index[r[better]] = t[better]
    return (out, index) if which else out


def _cone_pairs(directions: np.ndarray, rel: np.ndarray) -> tuple:
    """(ray, triangle) index pairs, (m,) each, that may cross: every pair whose ray
    ``directions`` (k, 3) lies in the triangle's cone, the least circular cone about its
    corners' mean direction that holds its corners ``rel`` (t, 3, 3, relative to the
    origin). Seen from the origin a triangle covers the spherical triangle of its corners'
    directions, which lies in any cap narrower than a hemisphere that holds the corners; a
    wider cone (a triangle near the origin or seen edge-on) passes every ray."""
    reach = np.linalg.norm(rel, axis=2)  # (t, 3)
    unit = rel / np.where(reach > 0, reach, 1.0)[..., None]
    axis = unit.sum(axis=1)
    length = np.linalg.norm(axis, axis=1)
    axis = axis / np.where(length > 0, length, 1.0)[:, None]
    cos_cone = np.einsum("tkj,tj->tk", unit, axis).min(axis=1)
    # Moller-Trumbore accepts crossings a hair outside a triangle (1e-9 of its size).
    cos_cone = np.where((cos_cone > 0.1) & (reach > 0).all(axis=1), cos_cone - 1e-6, -np.inf)
    ray, tri = np.nonzero(directions @ axis.T >= cos_cone[None, :])
    return ray, tri


def _binned_pairs(directions: np.ndarray, rel: np.ndarray) -> tuple:
    """(ray, triangle) index pairs, (m,) each, that may cross: ``directions`` (k, 3) and
    triangles ``rel`` (t, 3, 3) relative to the origin, all in front of it
    (:func:`_farthest_hits`)."""
    empty = (np.zeros(0, dtype=np.int64),) * 2
    if not len(directions) or not len(rel):
        return empty
    ray_xy = directions[:, :2] / directions[:, 2:3]
    tri_xy = rel[..., :2] / rel[..., 2:3]
    tri_low, tri_high = tri_xy.min(axis=1), tri_xy.max(axis=1)  # (t, 2) boxes
    # The grid covers where rays and triangles meet, in cells about a typical triangle's
    # size (at most 1024 a side).
    low = np.maximum(ray_xy.min(axis=0), tri_low.min(axis=0))
    high = np.minimum(ray_xy.max(axis=0), tri_high.max(axis=0))
    if (high < low).any():
        return empty
    typical = np.maximum(np.median(tri_high - tri_low, axis=0), 1e-12)
    cells = np.clip(np.ceil((high - low) / typical).astype(np.int64), 1, 1024)  # (2,)
    size = np.maximum((high - low) / cells, 1e-12)
    ray_cell = np.floor((ray_xy - low) / size).astype(np.int64)
    inside = ((ray_cell >= 0) & (ray_cell <= cells)).all(axis=1)  # on the far edge too
    ray_cell = np.minimum(ray_cell, cells - 1)
    first = np.floor((tri_low - low) / size).astype(np.int64)
    last = np.floor((tri_high - low) / size).astype(np.int64)
    keep = (last >= 0).all(axis=1) & (first < cells).all(axis=1)
    triangles = np.flatnonzero(keep)
    first, last = np.clip(first[keep], 0, cells - 1), np.clip(last[keep], 0, cells - 1)
    span = last - first + 1  # (t', 2) cells covered along x and y
    count = span[:, 0] * span[:, 1]
    owner = np.repeat(np.arange(len(triangles)), count)
    offset = np.arange(len(owner)) - np.repeat(np.cumsum(count) - count, count)
    cx = first[owner, 0] + offset // span[owner, 1]
    cy = first[owner, 1] + offset % span[owner, 1]
    cell_of_pair = cx * cells[1] + cy
    order = np.argsort(cell_of_pair, kind="stable")
    cell_of_pair, tri_of_pair = cell_of_pair[order], triangles[owner[order]]
    starts = np.searchsorted(cell_of_pair, np.arange(cells[0] * cells[1] + 1))
    ray_id = ray_cell[:, 0] * cells[1] + ray_cell[:, 1]
    ray_id = np.where(inside, np.clip(ray_id, 0, cells[0] * cells[1] - 1), 0)
    begin, number = starts[ray_id], np.where(inside, starts[ray_id + 1] - starts[ray_id], 0)
    rays = np.repeat(np.arange(len(directions)), number)
    slot = np.arange(len(rays)) - np.repeat(np.cumsum(number) - number, number)
    return rays, tri_of_pair[np.repeat(begin, number) + slot]


def _radius_bound(directions: np.ndarray, offset: np.ndarray, triangles: np.ndarray,
                  cells: int = 64) -> np.ndarray:
    """(k,) an upper bound on the farthest crossing, from the origin along each unit ray
    ``directions`` (k, 3), of the triangles ``triangles`` (t, 3) of the vertices ``offset``
    (v, 3, relative to the origin): the farthest corner of any triangle whose projection's
    bounding box covers the ray's cell of a ``cells`` × ``cells`` grid on the plane z = 1
    (:func:`_farthest_hits`; a crossing lies in its triangle, no farther than its farthest
    corner), -inf where no triangle can be crossed. Triangles that reach toward the plane
    z = 0, and rays that do, bound every ray or are bounded by every triangle."""
    corners = offset[triangles]  # (t, 3, 3)
    far = np.linalg.norm(corners, axis=2).max(axis=1)  # (t,)
    bound = np.full(len(directions), -np.inf)
    if not len(directions) or not len(triangles):
        return bound
    ahead_tri = (corners[..., 2] > _BIN_MIN_Z * np.linalg.norm(corners, axis=2)).all(axis=1)
    ahead_ray = directions[:, 2] > _BIN_MIN_Z
    bound[~ahead_ray] = far.max()
    unbinned = far[~ahead_tri].max(initial=-np.inf)
    if not ahead_tri.any() or not ahead_ray.any():
        bound[ahead_ray] = unbinned
        return bound
    xy = corners[ahead_tri, :, :2] / corners[ahead_tri, :, 2:3]
    # Boxes widened a little for the crossings' tolerance (Moller-Trumbore's 1e-9).
    low, high = xy.min(axis=1) - 1e-6, xy.max(axis=1) + 1e-6  # (t', 2)
    origin, span = low.min(axis=0), high.max(axis=0) - low.min(axis=0)
    size = np.maximum(span / cells, 1e-12)
    first = np.clip(np.floor((low - origin) / size).astype(np.int64), 0, cells - 1)
    last = np.clip(np.floor((high - origin) / size).astype(np.int64), 0, cells - 1)
    span = last - first + 1  # (t', 2) cells covered along x and y
    count = span[:, 0] * span[:, 1]
    owner = np.repeat(np.arange(len(first)), count)
    step = np.arange(len(owner)) - np.repeat(np.cumsum(count) - count, count)
    covered = (first[owner, 0] + step // span[owner, 1]) * cells + first[owner, 1] + step % span[owner, 1]
    grid = np.full(cells * cells, -np.inf)
    np.maximum.at(grid, covered, far[ahead_tri][owner])
    grid = grid.reshape(cells, cells)
    rays = np.flatnonzero(ahead_ray)
    ray_xy = directions[rays, :2] / directions[rays, 2:3]
    cell = np.floor((ray_xy - origin) / size).astype(np.int64)
    inside = ((cell >= 0) & (cell < cells)).all(axis=1)
    cell = np.clip(cell, 0, cells - 1)
    bound[rays] = np.maximum(np.where(inside, grid[cell[:, 0], cell[:, 1]], -np.inf), unbinned)
    return bound


def _crossings(d: np.ndarray, rel: np.ndarray) -> np.ndarray:
    """(m,) where each ray ``d`` (m, 3) from the origin crosses its triangle ``rel``
    (m, 3, 3, relative to the origin), along the ray (Moller-Trumbore); -inf if it does
    not (or the crossing is behind the origin)."""
    a, e1, e2 = rel[:, 0], rel[:, 1] - rel[:, 0], rel[:, 2] - rel[:, 0]
    p = np.cross(d, e2)
    det = np.einsum("mj,mj->m", p, e1)
    safe = np.where(np.abs(det) < 1e-12, 1.0, det)
    s = -a  # the origin relative to the first corner
    u = np.einsum("mj,mj->m", p, s) / safe
    q = np.cross(s, e1)
    v = np.einsum("mj,mj->m", d, q) / safe
    t = np.einsum("mj,mj->m", e2, q) / safe
    hit = (np.abs(det) > 1e-12) & (u >= -1e-9) & (v >= -1e-9) & (u + v <= 1 + 1e-9) & (t > 0)
    return np.where(hit, t, -np.inf)


def _basis_key(face) -> str:
    from pathlib import Path

    from ..viseme import cache
    from ..viseme.solve import engine_sources

    hasher = cache.KeyHasher()
    hasher.text(_BASIS_VERSION)
    for path in engine_sources() + [Path(__file__)]:
        hasher.text(path.name)
        hasher.bytes(path.read_bytes())
    skin = face.skin
    for array in (skin.vertices, skin.triangles, skin.young, skin.fixed):
        hasher.array(np.asarray(array))
    for part in face.parts:  # the drawn eyeballs the lids clear
        if part.name.startswith("eye."):
            hasher.array(np.asarray(part.vertices))
            hasher.array(np.asarray(part.triangles))
    hasher.text(repr((float(skin.poisson), float(skin.thickness), face.node_count,
                      sorted((k, tuple(v)) for k, v in skin.chains.items() if k.startswith("eye.")))))
    return hasher.hexdigest()


def blink_basis(face) -> np.ndarray:
    """(2, N, 3) the half and closed columns of ``face`` (zero on the tongue), cm; solved
    once per face and cached with the viseme library's solves. Zero for a face without
    eye rims."""
    from ..viseme import cache

    key = _basis_key(face)
    if key in _SOLVED:  # solved in this process (beside the visemes, on another thread)
        return _SOLVED[key].copy()
    stored = cache.load(key)
    if (stored is not None and "columns" in stored and stored["columns"].shape == (2, face.node_count, 3)
            and np.isfinite(stored["columns"]).all()):
        return stored["columns"]
    from ..progress import stage

    if not any(face.skin.chains.get(f"eye.{side}.rim") for side in ("left", "right")):
        return _solve_columns(face)  # no eyes: zero columns, at once
    default = str(getattr(face, "source", "")).startswith("default")
    # Seconds on a first run: a step per round's solve and per closure checked in it.
    with stage(f"solving {'the default face' if default else 'the face'}'s blinks "
               f"({'first run only' if default else 'first run with this face'})",
               CORRECTION_ROUNDS * (1 + len(CHECK_CLOSURES))) as running:
        columns = _solve_columns(face, running.advance)
        running.advance(running.total - running.done)  # the rounds not needed
    cache.store(key, {"columns": columns})
    # Kept for this process too, so a read-only cache folder never means solving twice.
    _SOLVED[key] = columns.copy()
    while len(_SOLVED) > 4:
        _SOLVED.pop(next(iter(_SOLVED)))
    return columns


#: The columns solved in this process, by key (the last few).
_SOLVED: dict = {}


def _solve_columns(face, advance=None) -> np.ndarray:
    """The two columns (:data:`NAMES`): from the FE skin's least-energy response to
    :func:`lid_targets` at half and full closure (the lid margins released from the rims' support, the brows held);
    then, wherever a lid triangle passes nearer a ball than :data:`MIN_TRIANGLE_CLEARANCE`
    at some closure of :data:`CHECK_CLOSURES`, its nodes are pushed out from the ball's
    centre in the column that carries them there and the skin solved again (a few rounds).
    ``advance()`` is called after each round's solve and each closure checked (progress)."""
    from ..face.parts import eyeball_centre
    from ..fe import ShellModel
    from ..viseme.fields import BodyFields

    skin = face.skin
    columns = np.zeros((2, face.node_count, 3))
    nodes, half = lid_targets(face, 0.5)
    if not len(nodes):
        return columns
    _, closed = lid_targets(face, 1.0)
    fixed = np.array(skin.fixed, dtype=bool)
    fixed[nodes, :3] = False  # the lid margins leave the eyeball rims' support
    fixed[brow_nodes(face), :3] = True  # the brows stay (their skull support lets them slide)
    model = ShellModel(skin.vertices, skin.triangles, skin.thickness, skin.young, skin.poisson)
    v = np.asarray(skin.vertices, dtype=float)
    centres = {side: eyeball_centre(v[list(skin.chains[f"eye.{side}.rim"])]) for side in ("left", "right")
               if skin.chains.get(f"eye.{side}.rim")}
    targets = {int(n): [half[k], closed[k]] for k, n in enumerate(nodes)}
    mirror = np.asarray(face.mirror)[: skin.node_count] if getattr(face, "mirror", None) is not None else None
    for _ in range(CORRECTION_ROUNDS):
        order = np.array(sorted(targets))
        # The least-energy field meeting the targets is the Dirichlet problem with the
        # targeted translations held at their values: one factorisation of the remaining
        # free DOFs and one solve of two right-hand sides (the half-shut and shut sets),
        # where the deformation control (min-energy) would need a compliance column per
        # targeted DOF (over 600). Same field, to round-off.
        held = fixed.copy()
        held[order, :3] = True
        flat = (order[:, None] * 6 + np.arange(3)).ravel()
        values = np.array([[targets[int(n)][k] for n in order] for k in (0, 1)]).reshape(2, -1)
        fields = BodyFields(model, held).lift(flat, values)
        columns[:, : skin.node_count] = fields[:, :, :3]
        if advance is not None:
            advance()
        push = np.zeros((2, skin.node_count))
        w = _through_half(CHECK_CLOSURES)
        for c, (a, b) in zip(CHECK_CLOSURES, w):
            positions = v + a * columns[0, : skin.node_count] + b * columns[1, : skin.node_count]
            deficit = _node_deficits(face, positions, centres, MIN_TRIANGLE_CLEARANCE)
            # Short of shut, the arc's column carries the lid out over the cornea (the
            # parabola bulges out between the half-shut and shut places); shut, the closed one.
            k = 0 if c < 0.9 else 1
            push[k] = np.maximum(push[k], deficit / max((a, b)[k], 0.25))
            if advance is not None:
                advance()
        if mirror is not None:
            push = np.maximum(push, push[:, mirror])
        if not (push > 1e-5).any():
            break
        held = np.zeros(skin.node_count, dtype=bool)
        held[brow_nodes(face)] = True
        for n in np.flatnonzero((push > 1e-5).any(axis=0) & ~held):
            fixed[n, :3] = False  # a corner or skin beside the lid, pushed clear with it
            side = "right" if v[n, 0] * (centres.get("right", np.ones(3))[0]) > 0 else "left"
            centre = centres[side]
            entry = targets.setdefault(int(n), [columns[0, n].copy(), columns[1, n].copy()])
            for k in (0, 1):
                if push[k, n] > 0:
                    out = v[n] + entry[k] - centre
                    entry[k] = entry[k] + (push[k, n] + PUSH_SLACK) * out / np.linalg.norm(out)
    # From (half-shut H, shut S) to the Bézier columns (control 2H − S/2, S) :func:`weights`
    # drives: the same positions at every closure, with weights in [0, 1].
    return np.stack([2.0 * columns[0] - 0.5 * columns[1], columns[1]])


def _node_deficits(face, skin_positions, centres, need: float, samples: int = 3) -> np.ndarray:
    """(n,) per skin node, how far short of ``need`` cm in front of a drawn ball the lid
    triangles it belongs to come at their worst sample (0 where they clear it).

    Only what can fall short is ray-cast, which leaves the result exactly as casting
    everything: a crossing of a ball's triangles lies no farther from the centre than the
    ball's farthest vertex, so a sample farther than that plus ``need`` clears it whatever
    its ray meets (over 90 % of the samples of the face); and a ball vertex is short only
    if the skin's farthest crossing along its ray is near, so its ray is cast first against
    the skin triangles that come near the ball, and only the rays found short there are cast
    again against all of them (a farther crossing clears them)."""
    skin = face.skin
    triangles = np.asarray(skin.triangles)
    a = np.arange(samples + 1)
    i, j = np.meshgrid(a, a, indexing="ij")
    keep = i + j <= samples
    bary = np.column_stack([i[keep], j[keep], samples - i[keep] - j[keep]]) / samples
    deficit = np.zeros(skin.node_count)
    for side, centre in centres.items():
        part = next((p for p in face.parts if p.name == f"eye.{side}"), None)
        if part is None:
            continue
        ball = np.asarray(part.vertices, dtype=float)
        offset = ball - centre
        reach = np.linalg.norm(offset, axis=1)
        cos_reach = np.cos(np.arccos(np.clip(offset[:, 2] / reach, -1, 1)).max())
        # Round-off allowance of the bounds below, cm (far below any clearance).
        farthest = reach.max() + need + 1e-9
        corner = skin_positions[triangles] - centre
        corner_distance = np.linalg.norm(corner, axis=2)
        over = np.flatnonzero((corner[..., 2] / corner_distance > cos_reach).any(axis=1))
        # No point of a triangle is nearer the centre than its nearest corner less its
        # longest edge: the triangles none of whose samples can come near.
        edge = np.linalg.norm(corner[over] - corner[over][:, [1, 2, 0]], axis=2).max(axis=1)
        close = over[corner_distance[over].min(axis=1) - edge < farthest]
        points = np.einsum("sk,tkj->tsj", bary, skin_positions[triangles[close]]).reshape(-1, 3) - centre
        distance = np.linalg.norm(points, axis=1)
        near = np.flatnonzero(distance < farthest)
        near = near[distance[near] < _radius_bound(points[near] / distance[near, None], offset,
                                                   np.asarray(part.triangles)) + need + 1e-9]
        radius = np.full(len(points), np.nan)
        radius[near] = _ball_radius(face, side, centre, points[near] / distance[near, None], miss=np.nan)
        short = np.where(np.isfinite(radius), need - (distance - radius), 0.0).reshape(len(close), -1).max(axis=1)
        bad = short > 0
        for k in range(3):
            np.maximum.at(deficit, triangles[close[bad], k], short[bad])
        # The ball's own vertices (its ridges between the samples) against the skin over them.
        directions = offset / reach[:, None]
        cast = over[corner_distance[over].min(axis=1) < farthest]  # the triangles that come near
        skin_distance, hit = _farthest_hits(directions, centre, skin_positions[triangles[cast]], which=True)
        suspect = np.flatnonzero((hit >= 0) & (need - (skin_distance - reach) > 0))
        hit = np.full(len(ball), -1)
        if len(suspect):
            skin_distance[suspect], hit[suspect] = _farthest_hits(
                directions[suspect], centre, skin_positions[triangles[over]], which=True)
        short = need - (skin_distance - reach)
        bad = (hit >= 0) & (short > 0)
        for k in range(3):
            np.maximum.at(deficit, triangles[over[hit[bad]], k], short[bad])
    return deficit


class LidFollow:
    """The upper lids following a downward gaze on the blink columns: :meth:`closure` is the
    closure that lowers the upper margin above the iris as far as
    :func:`lipscript.motion.gaze.upper_lid_drop` says for a pitch.

    Each margin node travels its parabola (:func:`weights`), so the margin node nearest the
    iris (the right eye's, above the ball's centre) comes down 2c(1 - c) A + c² S for a
    closure c, A and S its downward travel in the ``blink.arc`` and ``blink.closed``
    columns; the closure for a drop d solves that quadratic.
    """

    def __init__(self, face, columns: np.ndarray):
        from ..face.parts import iris_position

        self.arc = self.closed = 0.0
        skin = face.skin
        if skin.chains.get("eye.right.rim"):
            upper, _ = _lids(skin, "right")
            # Across, the ball's centre is the iris's (face.parts.eyeball_centre): its depth,
            # a least-squares fit that needs SciPy's optimiser, is not wanted here.
            across = iris_position(np.asarray(skin.vertices)[list(skin.chains["eye.right.rim"])])[0]
            node = upper[np.argmin(np.abs(np.asarray(skin.vertices)[upper, 0] - across))]
            self.node = int(node)
            self.arc, self.closed = (-float(columns[0, node, 1]), -float(columns[1, node, 1]))

    def closure(self, pitch) -> np.ndarray:
        """(F,) closures in [0, 1) for gaze pitches ``pitch`` (F,) degrees (positive down)."""
        from .gaze import upper_lid_drop

        drop = upper_lid_drop(np.asarray(pitch, dtype=float).reshape(-1))
        a, s = self.arc, self.closed
        if a <= 0.0:
            return np.zeros(len(drop))
        curve = s - 2.0 * a  # (s - 2a) c² + 2a c - d = 0, the root in [0, 1]
        if abs(curve) < 1e-9:
            c = drop / (2.0 * a)
        else:
            c = (-2.0 * a + np.sqrt(np.maximum(4.0 * a * a + 4.0 * curve * drop, 0.0))) / (2.0 * curve)
        return np.clip(c, 0.0, 0.9)

    def drop(self, c) -> np.ndarray:
        """(F,) how far, cm, the margin node above the iris comes down at closures ``c``."""
        c = np.asarray(c, dtype=float)
        return 2.0 * c * (1.0 - c) * self.arc + c * c * self.closed


class BlinkingCurves:
    """A motion model's curves with the blink columns' weights appended: ``at(times)``.

    With ``gaze`` (a function: (F,) seconds -> (F, 2) degrees (yaw, pitch), e.g.
    :func:`lipscript.motion.gaze.gaze_angles` over the script) and ``lids`` (a
    :class:`LidFollow` of the face's blink columns), the upper lids also follow the gaze
    down: the closure is the blink's or the gaze's, whichever is the more closed."""

    def __init__(self, curves, duration: float, gaze=None, lids: LidFollow | None = None):
        self.curves = curves
        self.starts = blink_starts(duration)
        self.gaze = gaze
        self.lids = lids

    def at(self, times) -> np.ndarray:
        base = self.curves.at(times)
        from .curves import float_seconds

        seconds = float_seconds(times)
        c = closure(seconds, self.starts)
        if self.gaze is not None and self.lids is not None:
            c = np.maximum(c, self.lids.closure(np.asarray(self.gaze(seconds))[:, 1]))
        return np.hstack([base, weights(c)])

    def __getattr__(self, name):
        return getattr(self.curves, name)


#: Where the brow starts: skin more than this above the upper lid's margin (at its x), cm —
#: the lid's crease, where the unrolling lid's share reaches 0.
CREASE_HEIGHT = LID_HEIGHT
#: How far beyond the eye corners (in x) the brow above the eye reaches, cm.
BROW_OVERHANG = 0.6


def brow_nodes(face) -> np.ndarray:
    """(k,) skin nodes of the brows: above the upper lids' crease (:data:`CREASE_HEIGHT`
    over the margin at their x, the margin's ends held beyond the corners), within
    :data:`BROW_OVERHANG` of the eye corners in x; everything up to the forehead."""
    skin = face.skin
    v = np.asarray(skin.vertices, dtype=float)
    chosen = []
    for side in ("left", "right"):
        if not skin.chains.get(f"eye.{side}.rim"):
            continue
        upper, _ = _lids(skin, side)
        order = np.argsort(v[upper, 0])
        corners = v[[skin.landmarks[f"eye.{side}.inner"], skin.landmarks[f"eye.{side}.outer"]], 0]
        inside = (v[:, 0] > corners.min() - BROW_OVERHANG) & (v[:, 0] < corners.max() + BROW_OVERHANG)
        margin_y = np.interp(v[:, 0], v[upper, 0][order], v[upper, 1][order])
        chosen.append(np.flatnonzero(inside & (v[:, 1] > margin_y + CREASE_HEIGHT)))
    return np.unique(np.concatenate(chosen)) if chosen else np.zeros(0, dtype=np.int64)


def brow_motion(face, columns: np.ndarray, closures) -> float:
    """The brows' largest displacement, cm, over the blink poses at ``closures`` (k,)
    (:func:`weights` over the (2, N, 3) ``columns``)."""
    nodes = brow_nodes(face)
    if not len(nodes):
        return 0.0
    w = weights(np.asarray(closures, dtype=float))
    moves = np.tensordot(w, columns[:, nodes], axes=1)  # (k, nodes, 3)
    return float(np.linalg.norm(moves, axis=2).max())


def lid_clearance(face, columns: np.ndarray, closures, samples: int = 4) -> float:
    """The lids' worst clearance in front of the drawn eyeballs, cm, over the blink poses at
    ``closures`` (k,): the least, over both eyes and every skin triangle lying over a ball
    (seen from its centre), of a point's distance from the centre less the ball's radius
    there (ray-cast against the ball's triangles), the triangle sampled on a barycentric
    grid of ``samples`` steps a side; and over every ball vertex under the skin, the skin's
    distance along the same ray less the vertex's. Negative where a lid cuts into a ball."""
    rest = face.rest_positions()[: face.skin.node_count]
    w = weights(np.asarray(closures, dtype=float))
    worst = np.inf
    for k in range(len(w)):
        positions = rest + np.tensordot(w[k], columns[:, : face.skin.node_count], axes=1)
        worst = min(worst, pose_lid_clearance(face, positions, samples))
    return float(worst)


def pose_lid_clearance(face, skin_positions: np.ndarray, samples: int = 4) -> float:
    """The lids' clearance in front of the drawn eyeballs, cm, for one pose's (n, 3) skin
    positions (:func:`lid_clearance`)."""
    from ..face.parts import eyeball_centre

    skin = face.skin
    triangles = np.asarray(skin.triangles)
    a = np.arange(samples + 1)
    i, j = np.meshgrid(a, a, indexing="ij")
    keep = i + j <= samples
    bary = np.column_stack([i[keep], j[keep], samples - i[keep] - j[keep]]) / samples  # (s, 3)
    worst = np.inf
    for side in ("left", "right"):
        part = next((p for p in face.parts if p.name == f"eye.{side}"), None)
        if part is None or not skin.chains.get(f"eye.{side}.rim"):
            continue
        centre = eyeball_centre(np.asarray(skin.vertices)[list(skin.chains[f"eye.{side}.rim"])])
        ball = np.asarray(part.vertices, dtype=float)
        # The skin triangles that lie over the ball as seen from its centre: any corner's
        # direction within the ball's angular reach about its gaze.
        gaze = np.array([0.0, 0.0, 1.0])
        reach = np.arccos(np.clip(((ball - centre) @ gaze) / np.linalg.norm(ball - centre, axis=1), -1, 1)).max()
        corner = skin_positions[triangles] - centre  # (t, 3, 3)
        cos = corner @ gaze / np.linalg.norm(corner, axis=2)
        over = triangles[(cos > np.cos(reach)).any(axis=1)]
        if not len(over):
            continue
        points = np.einsum("sk,tkj->tsj", bary, skin_positions[over]).reshape(-1, 3) - centre
        distance = np.linalg.norm(points, axis=1)
        radius = _ball_radius(face, side, centre, points / distance[:, None], miss=np.nan)
        hit = np.isfinite(radius)
        if hit.any():
            worst = min(worst, float((distance[hit] - radius[hit]).min()))
        # The ball's own vertices against the skin over them (a ridge of the ball between
        # the samples).
        offset = ball - centre
        reach_dist = np.linalg.norm(offset, axis=1)
        skin_dist = _farthest_hits(offset / reach_dist[:, None], centre, skin_positions[over])
        hit = np.isfinite(skin_dist)
        if hit.any():
            worst = min(worst, float((skin_dist[hit] - reach_dist[hit]).min()))
    return worst
