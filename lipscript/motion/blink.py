"""Blinks: the upper eyelids close and open on a fixed, natural schedule (``@blink on|off``).

A blink is two pose columns and a weight curve. The columns are the skin's FE responses
(minimum strain energy) to moving the upper lid margins — released from the eyeball rims'
support for the purpose — along the eyeball, half-way and all the way down to the lower lid;
the lid skin above follows as the FE model says. A closure c(t) in [0, 1] is drawn through
the half column: weights (2c, 0) up to c = 1/2, then (2 − 2c, 2c − 1), so the margin travels
two chords of its arc over the ball instead of one (its sag below the arc a quarter as
deep: 0.16 mm at most, inside the 0.2 mm the lids stand in front of the ball). The result is
still ``rest + Σ w_j D_j``.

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
NAMES = ("blink.half", "blink.closed")
#: The closure's phases, s: closing, shut, opening.
CLOSE_S, SHUT_S, OPEN_S = 0.08, 0.04, 0.16
#: When the first blink starts, and the gaps between blink starts after it, s (cycled).
FIRST_S = 1.9
GAPS_S = (3.1, 4.4, 2.6, 5.2, 3.7)
#: Where a closed upper lid's margin stops above the lower lid's, cm, and how far clear of
#: the eyeball it passes.
CLOSED_ABOVE_LOWER = 0.03
LID_CLEARANCE = 0.1
#: The upper lid's height above its margin that unrolls over the ball as it closes, cm
#: (choice: up to the lid crease; the brows stay).
LID_HEIGHT = 0.75
#: Bump when the meaning of the cached columns changes.
_BASIS_VERSION = "blink-2"


def blink_starts(duration: float) -> np.ndarray:
    """(k,) the start times, s, of the blinks that begin before ``duration`` s."""
    starts, time, k = [], FIRST_S, 0
    while time < duration:
        starts.append(time)
        time += GAPS_S[k % len(GAPS_S)]
        k += 1
    return np.array(starts)


def closure(times, starts) -> np.ndarray:
    """(F,) the lids' closure, 0 open to 1 shut, at ``times`` s (smoothstep phases: C¹)."""
    t = np.asarray(times, dtype=float)[:, None] - np.asarray(starts, dtype=float)[None, :]
    closing = _smoothstep(t / CLOSE_S)
    opening = _smoothstep((t - CLOSE_S - SHUT_S) / OPEN_S)
    value = np.where(t < CLOSE_S + SHUT_S, closing, 1.0 - opening)
    value = np.where((t < 0) | (t > CLOSE_S + SHUT_S + OPEN_S), 0.0, value)
    return value.max(axis=1, initial=0.0) if value.size else np.zeros(len(t))


def _smoothstep(t):
    t = np.clip(t, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def weights(c: np.ndarray) -> np.ndarray:
    """(F, 2) the weights of the half and closed columns for closures ``c`` (F,)."""
    c = np.asarray(c, dtype=float)
    half = np.where(c <= 0.5, 2.0 * c, 2.0 - 2.0 * c)
    shut = np.where(c <= 0.5, 0.0, 2.0 * c - 1.0)
    return np.column_stack([half, shut])


def _lids(skin, side: str):
    """(upper, lower) margin node indices of one eye, corners excluded, inner to outer."""
    rim = list(skin.chains[f"eye.{side}.rim"])
    inner, outer = skin.landmarks[f"eye.{side}.inner"], skin.landmarks[f"eye.{side}.outer"]
    a, b = rim.index(inner), rim.index(outer)
    loop = rim[a:] + rim[:a]  # from the inner corner round the loop
    b = loop.index(outer)
    first, second = loop[1:b], loop[b + 1:][::-1]
    v = np.asarray(skin.vertices)
    upper, lower = (first, second) if v[first, 1].mean() > v[second, 1].mean() else (second, first)
    return np.array(upper), np.array(lower)


def lid_targets(face, fraction: float) -> tuple:
    """(nodes (k,), displacements (k, 3)): the upper lids moved ``fraction`` of the way shut
    over the eyeballs (both eyes).

    Each upper margin node turns about the eyeball's centre from its open direction toward
    the lower lid's margin below it (the closed lid stops :data:`CLOSED_ABOVE_LOWER` above
    it); the lid's skin above the margin (the eyelid region, up to its top) turns with the
    margin node nearest it in x, by a share falling from 1 at the margin to 0
    :data:`LID_HEIGHT` above it, so the closing lid unrolls over the ball. Nothing passes nearer the centre than the
    drawn ball plus :data:`LID_CLEARANCE`.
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
        order = np.argsort(v[lower, 0])
        closed = np.column_stack([v[upper, 0], np.interp(v[upper, 0], v[lower, 0][order], v[lower, 1][order])
                                  + CLOSED_ABOVE_LOWER,
                                  np.interp(v[upper, 0], v[lower, 0][order], v[lower, 2][order])])
        start = v[upper] - centre
        end = closed - centre
        a = start / np.linalg.norm(start, axis=1)[:, None]
        b = end / np.linalg.norm(end, axis=1)[:, None]
        axis = np.cross(a, b)
        axis /= np.maximum(np.linalg.norm(axis, axis=1), 1e-12)[:, None]
        angle = np.arccos(np.clip(np.sum(a * b, axis=1), -1.0, 1.0))
        # The lid above the margin: eyelid nodes above it, within the opening's width.
        margin_order = np.argsort(v[upper, 0])
        corners = v[[skin.landmarks[f"eye.{side}.inner"], skin.landmarks[f"eye.{side}.outer"]], 0]
        x_low, x_high = corners.min(), corners.max()
        skin_above = lid_nodes[(v[lid_nodes, 0] > x_low) & (v[lid_nodes, 0] < x_high)]
        margin_y = np.interp(v[skin_above, 0], v[upper, 0][margin_order], v[upper, 1][margin_order])
        skin_above = skin_above[v[skin_above, 1] > margin_y + 1e-6]
        height = v[skin_above, 1] - np.interp(v[skin_above, 0], v[upper, 0][margin_order], v[upper, 1][margin_order])
        owner = np.argmin(np.abs(v[skin_above, 0][:, None] - v[upper, 0][None, :]), axis=1)
        # Rows of the lid spread evenly over the ball as it closes (the share falls linearly
        # with the height above the margin, to 0 at LID_HEIGHT).
        share = np.concatenate([np.ones(len(upper)), np.clip(1.0 - height / LID_HEIGHT, 0.0, 1.0)])
        every = np.concatenate([upper, skin_above])
        which = np.concatenate([np.arange(len(upper)), owner])
        offset = v[every] - centre
        radius = np.linalg.norm(offset, axis=1)
        turned = _rotate(offset / radius[:, None], axis[which], fraction * share * angle[which])
        # The margin's radius eases to the lower lid's; the lid above keeps its own.
        end_radius = np.linalg.norm(end, axis=1)
        along = radius.copy()
        along[: len(upper)] = (1.0 - fraction) * radius[: len(upper)] + fraction * end_radius
        # Clear of the ball here and a little way back up the lid's path: the drawn ball
        # bulges between the lower lid's margin and the cornea, which a closing lid's
        # triangles must pass over, not through.
        bulge = np.max([_ball_radius(face, side, centre,
                                     _rotate(turned, axis[which], -back * np.minimum(angle[which], 0.3)))
                        for back in (0.0, 0.25, 0.5, 0.75, 1.0)], axis=0)
        along = np.maximum(along, bulge + LID_CLEARANCE)
        keep = share > 0
        nodes.append(every[keep])
        moves.append((centre + along[:, None] * turned - v[every])[keep])
    if not nodes:
        return np.zeros(0, dtype=np.int64), np.zeros((0, 3))
    return np.concatenate(nodes), np.vstack(moves)


def _rotate(vectors: np.ndarray, axes: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """(k, 3) unit ``vectors`` turned by ``angles`` (k,) about unit ``axes`` (k, 3)
    (Rodrigues)."""
    c, s = np.cos(angles)[:, None], np.sin(angles)[:, None]
    return (vectors * c + np.cross(axes, vectors) * s
            + axes * np.sum(axes * vectors, axis=1, keepdims=True) * (1.0 - c))


def _eyelid_nodes(skin) -> np.ndarray:
    """(k,) skin nodes of the ``eyelid`` region free in x, y and z (the rims excluded)."""
    tris = skin.regions.get("eyelid")
    if tris is None or not len(tris):
        return np.zeros(0, dtype=np.int64)
    nodes = np.unique(np.asarray(skin.triangles)[np.asarray(tris)])
    return nodes[~np.asarray(skin.fixed)[nodes, :3].any(axis=1)]


def _ball_radius(face, side: str, centre: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """(k,) the drawn eyeball's radius about ``centre`` along unit ``directions`` (k, 3): the
    farthest crossing of each ray with its triangles (the cap; 2 cm over the iris, less
    toward the lid margins), or the nearest vertex's radius where a ray misses the cap."""
    part = next((p for p in face.parts if p.name == f"eye.{side}"), None)
    if part is None:
        return np.zeros(len(directions))
    vertices = np.asarray(part.vertices, dtype=float)
    a, b, c = (vertices[np.asarray(part.triangles)[:, i]] for i in range(3))
    e1, e2 = b - a, c - a
    p = np.cross(directions[:, None, :], e2[None])
    det = np.einsum("ktj,tj->kt", p, e1)
    safe = np.where(np.abs(det) < 1e-12, 1.0, det)
    s = centre - a
    u = np.einsum("ktj,tj->kt", p, s) / safe
    q = np.cross(s, e1)
    v = np.einsum("kj,tj->kt", directions, q) / safe
    t = np.einsum("tj,tj->t", q, e2)[None, :] / safe
    hit = (np.abs(det) > 1e-12) & (u >= -1e-9) & (v >= -1e-9) & (u + v <= 1 + 1e-9) & (t > 0)
    farthest = np.where(hit, t, -np.inf).max(axis=1)
    offset = vertices - centre
    radius = np.linalg.norm(offset, axis=1)
    nearest = radius[np.argmax(directions @ (offset / radius[:, None]).T, axis=1)]
    return np.where(np.isfinite(farthest), farthest, nearest)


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
    stored = cache.load(key)
    if (stored is not None and "columns" in stored and stored["columns"].shape == (2, face.node_count, 3)
            and np.isfinite(stored["columns"]).all()):
        return stored["columns"]
    columns = _solve_columns(face)
    cache.store(key, {"columns": columns})
    return columns


def _solve_columns(face) -> np.ndarray:
    from ..fe import ShellModel

    skin = face.skin
    columns = np.zeros((2, face.node_count, 3))
    nodes, _ = lid_targets(face, 1.0)
    if not len(nodes):
        return columns
    fixed = np.array(skin.fixed, dtype=bool)
    fixed[nodes, :3] = False  # the upper margins leave the eyeball rims' support
    model = ShellModel(skin.vertices, skin.triangles, skin.thickness, skin.young, skin.poisson)
    sets = []
    for fraction in (0.5, 1.0):
        nodes, moves = lid_targets(face, fraction)
        sets.append((np.repeat(nodes, 3), np.tile(np.arange(3), len(nodes)), moves.ravel()))
    for k, result in enumerate(model.control_many(sets, fixed, method="min-energy")):
        columns[k, : skin.node_count] = np.asarray(result.displacement)[:, :3]
    return columns


class BlinkingCurves:
    """A motion model's curves with the blink columns' weights appended: ``at(times)``."""

    def __init__(self, curves, duration: float):
        self.curves = curves
        self.starts = blink_starts(duration)

    def at(self, times) -> np.ndarray:
        base = self.curves.at(times)
        seconds = np.array([float(t) for t in times])
        return np.hstack([base, weights(closure(seconds, self.starts))])

    def __getattr__(self, name):
        return getattr(self.curves, name)
