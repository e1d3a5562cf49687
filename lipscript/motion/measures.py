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


#: The head's measures of a frame (``lipc measure``): the rigid row's angles, deg, and the
#: brows' height above rest, cm (the mouth's measures stay in the head's frame).
HEAD_MEASURES = ("head_pitch", "head_yaw", "head_roll", "gaze_yaw", "gaze_pitch", "brow")


def head_measures(face, basis: PoseBasis):
    """A function of ((n, J) weights, (n, 5) rigid rows) -> {:data:`HEAD_MEASURES`: (n,)}:
    the angles as they are, the brow height the mean rise of the brow band
    (:func:`.brows.brow_height`) from the weights (one dot product per frame)."""
    from .brows import brow_band

    band = brow_band(face)
    rise = (np.asarray(basis.columns)[:, band, 1].mean(axis=1) if len(band)
            else np.zeros(basis.column_count))

    def measure(weights, rigid) -> dict:
        rigid = np.asarray(rigid, dtype=float).reshape(-1, 5)
        out = {name: rigid[:, k] for k, name in enumerate(HEAD_MEASURES[:5])}
        out["brow"] = np.asarray(weights, dtype=float) @ rise
        return out

    return measure


class MeasuredFrames:
    """Every output frame of ``motion`` measured (``lipc measure``'s frames), evaluated and
    measured a chunk at a time as it is read, so memory does not grow with the duration.

    Iterating gives one dict per frame: ``index``, ``time`` (s), lip ``opening``, ``width``
    and ``protrusion`` (cm), the head's ``head_pitch``, ``head_yaw``, ``head_roll``,
    ``gaze_yaw``, ``gaze_pitch`` (deg) and ``brow`` (cm above rest) (:data:`HEAD_MEASURES`),
    ``weights`` (column name -> weight). :meth:`chunks` gives the
    same figures a chunk at a time as arrays (what the command line writes from).
    """

    def __init__(self, face, motion):
        self.face, self.motion = face, motion
        self.names = motion.names

    def __len__(self) -> int:
        return self.motion.frame_count

    def chunks(self):
        """Yield (first index, (n,) times s, {opening, width, protrusion: (n,) cm, and the
        :data:`HEAD_MEASURES`: (n,) deg or cm}, (n, J) weights) over every frame in order."""
        probe = LipProbe(self.face, self.motion.basis)
        head = head_measures(self.face, self.motion.basis)
        rate = float(self.motion.frame_rate)
        exact = self.motion.frame_rate
        for start, weights in self.motion.weight_chunks():
            # The exact time k / rate, rounded once to a float (as float(Fraction) does).
            times = np.array([float(k / exact) for k in range(start, start + len(weights))]) \
                if rate != int(rate) else np.arange(start, start + len(weights)) / rate
            rigid = (self.motion.frame_rigid(start, start + len(weights))
                     if hasattr(self.motion, "frame_rigid") else np.zeros((len(weights), 5)))
            yield start, times, {**probe.shapes(weights), **head(weights, rigid)}, weights

    def __iter__(self):
        names = self.names
        for start, times, shapes, weights in self.chunks():
            opening, width, protrusion = (shapes[k].tolist() for k in ("opening", "width", "protrusion"))
            heads = {k: shapes[k].tolist() for k in HEAD_MEASURES}
            for i, (time, row) in enumerate(zip(times.tolist(), weights.tolist())):
                yield {"index": start + i, "time": time, "opening": opening[i],
                       "width": width[i], "protrusion": protrusion[i],
                       **{k: v[i] for k, v in heads.items()},
                       "weights": dict(zip(names, row))}
