"""Measuring a motion: the lip features per frame, gaps, contact, speed — from the weights.

Every measure is computed on the few nodes it needs (the lip contours), straight from the
weights (positions = rest + Σ w_j D_j restricted to those nodes), so thousands of densely
sampled instants cost milliseconds. Definitions of opening, width and protrusion are
:mod:`lipscript.measure`'s (the thesis's three features, cm).
"""

from __future__ import annotations

import numpy as np

from ..measure import lip_nodes
from .basis import PoseBasis
from .constraints import inner_lip_pairs


class LipProbe:
    """The lip measures of poses of ``face`` given as weights over ``basis``."""

    def __init__(self, face, basis: PoseBasis):
        skin = face.skin
        marks = skin.landmarks
        corner = marks["outer.5"]
        self._contour = lip_nodes(skin)
        self._pairs = inner_lip_pairs(skin)
        self._lower = np.asarray(skin.chains["lip.lower_inner"], dtype=np.int64)[1:-1]
        named = [marks["inner.0"], marks["inner.11"], corner, int(skin.mirror[corner])]
        nodes = np.unique(np.concatenate([named, self._contour, self._pairs.ravel(),
                                          self._lower]))
        self._index = {int(n): i for i, n in enumerate(nodes)}
        self._rest = basis.rest[nodes]
        self._columns = np.ascontiguousarray(basis.columns[:, nodes])
        self._rest_front = skin.vertices[self._contour, 2].max()
        self._named = [self._index[int(n)] for n in named]
        self._teeth = next((p for p in face.parts if p.name == "teeth.upper"), None)
        self._shape_columns = None  # made on first use (:meth:`shapes`)

    def _local(self, nodes) -> np.ndarray:
        return np.array([self._index[int(n)] for n in nodes], dtype=np.int64)

    def positions(self, weights) -> np.ndarray:
        """(F, n, 3) positions, cm, of the probed nodes."""
        weights = np.atleast_2d(np.asarray(weights, dtype=float))
        # A matrix product over the flattened columns (einsum's own loop is several times
        # slower for a long run of frames).
        flat = self._columns.reshape(len(self._columns), -1)
        return self._rest + (weights @ flat).reshape(len(weights), *self._rest.shape)

    def shapes(self, weights) -> dict:
        """``opening``, ``width``, ``protrusion``: (F,) arrays, cm (lipscript.measure)."""
        weights = np.atleast_2d(np.asarray(weights, dtype=float))
        if self._shape_columns is None:
            # Only the coordinates the three features read: y of the midline pair, x of
            # the corners, z of the contour (a few columns, not every probed node's xyz).
            top, bottom, corner, mirror = self._named
            contour = self._local(self._contour)
            picks = [(top, 1), (bottom, 1), (corner, 0), (mirror, 0)] + [(n, 2) for n in contour]
            nodes, axes = np.array(picks).T
            self._shape_rest = self._rest[nodes, axes]
            self._shape_columns = np.ascontiguousarray(self._columns[:, nodes, axes])
        x = self._shape_rest + weights @ self._shape_columns
        return {
            "opening": x[:, 0] - x[:, 1],
            "width": np.abs(x[:, 2] - x[:, 3]),
            "protrusion": x[:, 4:].max(axis=1) - self._rest_front,
        }

    def gaps(self, weights) -> np.ndarray:
        """(F, P) y(upper k) − y(lower k) of every inner-lip pair, cm."""
        x = self.positions(weights)
        return x[:, self._local(self._pairs[:, 0]), 1] - x[:, self._local(self._pairs[:, 1]), 1]

    def lip_speed(self, weights, step: float) -> np.ndarray:
        """(F − 1,) the fastest lip-contour node's speed between consecutive samples
        ``step`` s apart, cm/s."""
        x = self.positions(weights)[:, self._local(self._contour)]
        return np.linalg.norm(np.diff(x, axis=0), axis=2).max(axis=1) / step

    def frame_motion(self, weights) -> np.ndarray:
        """(F − 1,) root-mean-square displacement of the lip-contour nodes from each frame
        to the next, cm."""
        x = self.positions(weights)[:, self._local(self._contour)]
        return np.sqrt((np.diff(x, axis=0) ** 2).sum(axis=2).mean(axis=1))

    def labiodental_distance(self, weights) -> np.ndarray:
        """(F,) the smallest distance, cm, from the lower inner-lip edge to the upper teeth's
        surface (0 where they touch or overlap); NaN without upper teeth."""
        x = self.positions(weights)[:, self._local(self._lower)]
        if self._teeth is None:
            return np.full(len(x), np.nan)
        from trimesh.triangles import closest_point

        triangles = self._teeth.vertices[self._teeth.triangles]
        out = np.empty(len(x))
        for f, points in enumerate(x):
            tri = np.broadcast_to(triangles[None], (len(points),) + triangles.shape)
            pts = np.repeat(points, len(triangles), axis=0)
            nearest = closest_point(tri.reshape(-1, 3, 3), pts)
            out[f] = np.linalg.norm(nearest - pts, axis=1).min()
        return out


class MeasuredFrames:
    """Every output frame of ``motion`` measured (``lipc measure``'s frames), evaluated and
    measured a chunk at a time as it is read, so memory does not grow with the duration.

    Iterating gives one dict per frame: ``index``, ``time`` (s), lip ``opening``, ``width``
    and ``protrusion`` (cm), ``weights`` (column name -> weight). :meth:`chunks` gives the
    same figures a chunk at a time as arrays (what the command line writes from).
    """

    def __init__(self, face, motion):
        self.face, self.motion = face, motion
        self.names = motion.names

    def __len__(self) -> int:
        return self.motion.frame_count

    def chunks(self):
        """Yield (first index, (n,) times s, {opening, width, protrusion: (n,) cm},
        (n, J) weights) over every frame in order."""
        probe = LipProbe(self.face, self.motion.basis)
        rate = float(self.motion.frame_rate)
        exact = self.motion.frame_rate
        for start, weights in self.motion.weight_chunks():
            # The exact time k / rate, rounded once to a float (as float(Fraction) does).
            times = np.array([float(k / exact) for k in range(start, start + len(weights))]) \
                if rate != int(rate) else np.arange(start, start + len(weights)) / rate
            yield start, times, probe.shapes(weights), weights

    def __iter__(self):
        names = self.names
        for start, times, shapes, weights in self.chunks():
            opening, width, protrusion = (shapes[k].tolist() for k in ("opening", "width", "protrusion"))
            for i, (time, row) in enumerate(zip(times.tolist(), weights.tolist())):
                yield {"index": start + i, "time": time, "opening": opening[i],
                       "width": width[i], "protrusion": protrusion[i],
                       "weights": dict(zip(names, row))}


def incisal_edge(face) -> tuple:
    """(edge (3,), thickness): the upper central incisors' incisal edge at the midline —
    its lowest y and its labial (front) z there, cm — and the edge's labio-lingual
    thickness, cm (its back lies that far behind the front). The upper teeth are fixed to
    the skull, so this is one point for every pose. None without upper teeth."""
    from ..face.teeth import UPPER_TEETH

    teeth = next((p for p in face.parts if p.name == "teeth.upper"), None)
    if teeth is None:
        return None
    vertices = np.asarray(teeth.vertices)
    central = vertices[np.abs(vertices[:, 0]) < UPPER_TEETH[0].width]
    low = central[:, 1].min()
    # The crowns' rounded edge: the band within 0.3 mm of its lowest point.
    edge = central[central[:, 1] < low + 0.03]
    return np.array([0.0, low, edge[:, 2].max()]), float(edge[:, 2].max() - edge[:, 2].min())


def tongue_tip(face, positions) -> np.ndarray:
    """(n, 2) the tongue tip's position relative to the upper incisal edge
    (:func:`incisal_edge`) in each of ``positions`` (n, N, 3) or one pose (N, 3): forward
    (+z, toward the viewer) and up (+y), cm. NaN without a tongue or upper teeth."""
    positions = np.asarray(positions, dtype=float)
    if positions.ndim == 2:
        positions = positions[None]
    edge = incisal_edge(face)
    if face.tongue.node_count == 0 or edge is None:
        return np.full((len(positions), 2), np.nan)
    tip = positions[:, face.skin.node_count + face.tongue.landmarks["tongue.tip"]]
    return np.column_stack([tip[:, 2] - edge[0][2], tip[:, 1] - edge[0][1]])


#: Where the l's tip goes on this face's upper incisors: their lingual face this far above
#: the incisal edge, cm (the alveolar ridge proper lies above the crowns, out of the tip's
#: reach and out of sight from the front; this is where an l's tip touches on this face).
RIDGE_ABOVE_EDGE = 0.08


def tongue_ridge(face) -> np.ndarray:
    """(3,) the point the l's tip goes to: on the midline, the upper central incisors'
    lingual face :data:`RIDGE_ABOVE_EDGE` above their incisal edge, cm (skull-fixed).
    None without upper teeth."""
    from ..face.teeth import UPPER_TEETH

    found = incisal_edge(face)
    teeth = next((p for p in face.parts if p.name == "teeth.upper"), None)
    if found is None or teeth is None:
        return None
    edge = found[0]
    vertices = np.asarray(teeth.vertices)
    height = edge[1] + RIDGE_ABOVE_EDGE
    band = vertices[(np.abs(vertices[:, 0]) < 0.5 * UPPER_TEETH[0].width)
                    & (np.abs(vertices[:, 1] - height) < 0.03)]
    return np.array([0.0, height, band[:, 2].min()])


def phone_frames(timeline, viseme: str, count: int) -> list:
    """Per keyframe of class ``viseme`` in ``timeline``: (k,) the output frame numbers
    (of ``count``) inside its interval, widened to a frame where it is shorter than a frame
    period, as the speech model widens its constraints (for measuring its goals)."""
    from .speech import covering_frames

    keys = [k for k in timeline.keyframes if k.viseme == viseme]
    start = np.array([float(k.time) for k in keys])
    end = np.array([float(k.time + (k.duration or 0)) for k in keys])
    start, end = covering_frames(start, end, timeline.frame_rate)
    times = np.arange(count) / float(timeline.frame_rate)
    return [np.flatnonzero((times >= a - 1e-9) & (times <= b + 1e-9)) for a, b in zip(start, end)]

