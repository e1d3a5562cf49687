"""Measuring a motion: the lip features per frame, gaps, contact, speed, the jaw, the
tongue's tip and whether teeth show — from the weights.

Every measure is computed on the few nodes it needs (the lip contours, the tongue's tip,
the teeth's outline), straight from the weights (positions = rest + Σ w_j D_j restricted to
those nodes), so thousands of densely sampled instants cost milliseconds. Definitions of
opening, width and protrusion are :mod:`lipscript.measure`'s (the thesis's three features,
cm); the jaw, the tongue's tip and the teeth are :class:`ArticulationProbe`'s.
"""

from __future__ import annotations

import numpy as np

from ..measure import lip_nodes
from .basis import PoseBasis
from .constraints import inner_lip_pairs
from ..face.jaw import JawReading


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


#: The front view's teeth are outlined in columns this wide, cm (choice: a fifth of the
#: narrowest crown, a lower central incisor 0.53 cm wide).
TEETH_COLUMN = 0.1
#: Tongue nodes within this distance of the tip at rest may come in front of the teeth
#: (the tip and blade; the rest lies behind the arches in every pose), cm.
TONGUE_FRONT = 1.2
#: A tongue node in front of a crown hides that crown's column within this distance of its
#: x, cm (about half the spacing of the tongue's nodes across its tip).
TONGUE_REACH = 0.15


def upper_incisal_edge(part) -> np.ndarray | None:
    """(3,) the upper central incisors' incisal edge at the midline, on their labial face,
    cm: x = 0, y their lowest point, z the frontmost of their vertices within 0.01 cm of
    it (the dental arch's own reference point, lipscript.face.teeth); None without upper
    teeth. ``tongue_tip`` is measured from it."""
    if part is None or not len(part.vertices):
        return None
    vertices = np.asarray(part.vertices, dtype=float)
    # Within 0.3 cm of the midline every vertex is a central incisor's (0.86 cm wide).
    central = vertices[np.abs(vertices[:, 0]) < 0.3]
    if not len(central):
        return None
    low = central[:, 1].min()
    return np.array([0.0, low, central[central[:, 1] < low + 0.01, 2].max()])


def _moved(rest: np.ndarray, columns: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """(n, ...) ``rest`` (...) plus (n, J) ``weights`` times ``columns`` (J, ...): one
    matrix product over the flattened columns (einsum's own loop is several times slower)."""
    flat = columns.reshape(len(columns), -1)
    return rest + (weights @ flat).reshape(len(weights), *rest.shape)


def _edge_at(x: np.ndarray, y: np.ndarray, at: np.ndarray) -> np.ndarray:
    """(n, G) the height of each of n polylines ((n, k) x increasing, y) at the G
    abscissae ``at``, linearly interpolated; NaN outside a polyline's span. One
    searchsorted over the rows laid end to end (each shifted past the one before)."""
    n, k = x.shape
    shift = (np.ptp(x) + np.ptp(at) + abs(x).max() + abs(at).max() + 1.0) * np.arange(n)[:, None]
    right = np.searchsorted((x + shift).ravel(), (at + shift).ravel(), side="right")
    right = right.reshape(n, len(at)) - k * np.arange(n)[:, None]  # within the row
    inside = (right > 0) & (right < k)
    right = np.clip(right, 1, k - 1)
    rows = np.arange(n)[:, None]
    x0, x1, y0, y1 = x[rows, right - 1], x[rows, right], y[rows, right - 1], y[rows, right]
    t = (at - x0) / np.where(x1 > x0, x1 - x0, 1.0)
    return np.where(inside, y0 + t * (y1 - y0), np.nan)


class _TeethView:
    """The teeth as the front view shows them through the lips' opening, for
    :meth:`ArticulationProbe.teeth_visible`.

    Each crown part (``teeth.upper``, ``teeth.lower``) is outlined once at rest, in columns
    :data:`TEETH_COLUMN` wide across x: per column its lowest, highest and frontmost vertex.
    Those vertices are followed through the pose (the lower teeth ride the jaw through
    their binding, exactly as drawn), so a pose costs a few hundred points, not the crowns'
    2,700 vertices.
    """

    def __init__(self, face, basis: PoseBasis, parts: dict):
        from ..face.mouth import LINING_OVERLAP
        from ..measure import APERTURE_VISIBLE_GAP

        self.gap = APERTURE_VISIBLE_GAP
        # The lips' inner faces (``mouth.lining.*``, docs/face.md "The mouth's inside")
        # stand this far past each edge toward the other lip: they hide what lies behind
        # a slit up to twice as wide.
        self.seal = LINING_OVERLAP if {"mouth.lining.upper", "mouth.lining.lower"} <= set(parts) \
            else 0.0
        skin = face.skin
        chains = [np.asarray(skin.chains[name], dtype=np.int64)
                  for name in ("lip.upper_inner", "lip.lower_inner")]
        # Both edges run the same way across the mouth; the probe wants x increasing.
        chains = [c[::-1] if basis.rest[c[0], 0] > basis.rest[c[-1], 0] else c for c in chains]
        self._lip_count = len(chains[0])
        lips = np.concatenate(chains)
        self._lip_rest = basis.rest[lips, :2]
        self._lip_columns = np.ascontiguousarray(basis.columns[:, lips, :2])
        crowns = [parts[n] for n in ("teeth.upper", "teeth.lower") if n in parts]
        reach = max(np.abs(np.asarray(p.vertices)[:, 0]).max() for p in crowns)
        count = max(1, int(np.ceil(2 * reach / TEETH_COLUMN)))
        self._width = 2 * reach / count
        self.x = (np.arange(count) + 0.5) * self._width - reach
        self._outlines = {n: self._outline(parts[n], basis) if n in parts else None
                          for n in ("teeth.upper", "teeth.lower")}
        tongue = face.tongue
        self._tongue = None
        if tongue.node_count and "tongue.tip" in tongue.landmarks:
            rest = np.asarray(tongue.vertices, dtype=float)
            near = np.flatnonzero(np.linalg.norm(rest - rest[tongue.landmarks["tongue.tip"]],
                                                 axis=1) < TONGUE_FRONT)
            nodes = skin.node_count + near
            # The (node, column) pairs a node can hide: near the column's x at rest (with
            # room for the tongue's sideways motion), sorted by column.
            node, column = np.nonzero(np.abs(rest[near, 0, None] - self.x) < 2 * TONGUE_REACH)
            order = np.argsort(column, kind="stable")
            self._tongue = (basis.rest[nodes], np.ascontiguousarray(basis.columns[:, nodes]),
                            node[order], column[order])

    def _outline(self, part, basis: PoseBasis):
        """(valid (G,), rest (3G,), moves (J, 3G) or None for a part fixed to the skull):
        per column the y of its lowest and highest vertex and the z of its frontmost, at
        rest and their change per weight column."""
        vertices = np.asarray(part.vertices, dtype=float)
        column = np.clip(np.searchsorted(self.x + self._width / 2, vertices[:, 0]),
                         0, len(self.x) - 1)
        picks = np.zeros((3, len(self.x)), dtype=np.int64)
        valid = np.zeros(len(self.x), dtype=bool)
        for row, (axis, sign) in enumerate(((1, 1.0), (1, -1.0), (2, -1.0))):
            order = np.lexsort((sign * vertices[:, axis], column))  # per column, best first
            first = np.r_[True, column[order][1:] != column[order][:-1]]
            picks[row, column[order][first]] = order[first]
            valid[column[order][first]] = True
        axes = np.repeat([1, 1, 2], len(self.x))
        rest = vertices[picks.ravel(), axes]
        if part.binding is None:
            return valid, rest, None
        rows = part.binding.tocsr()[picks.ravel()]
        moves = np.stack([(rows @ basis.columns[j])[np.arange(len(axes)), axes]
                          for j in range(basis.column_count)])
        return valid, rest, moves

    def _opening(self, weights: np.ndarray) -> tuple:
        """(below, above): (n, G) the lower inner lip edge's highest and the upper edge's
        lowest point at each column's x (NaN where the mouth does not reach)."""
        from ..face.contact import crossings

        lips = _moved(self._lip_rest, self._lip_columns, weights)
        k = self._lip_count
        upper, lower = lips[:, :k], lips[:, k:]
        above = _edge_at(upper[..., 0], upper[..., 1], self.x)
        below = _edge_at(lower[..., 0], lower[..., 1], self.x)
        # A pose whose edge folds back on itself in x: every crossing (rare; the library's
        # poses never do).
        folded = ~((np.diff(upper[..., 0], axis=1) > 0).all(axis=1)
                   & (np.diff(lower[..., 0], axis=1) > 0).all(axis=1))
        for row in np.flatnonzero(folded):
            above[row] = crossings(upper[row], self.x)[0]
            below[row] = crossings(lower[row], self.x)[1]
        return below, above

    def _crowns(self, name: str, weights: np.ndarray):
        """(low, high, front): (n, G) a crown part's outline in the pose (NaN where a
        column has no crown), or None without the part."""
        outline = self._outlines[name]
        if outline is None:
            return None
        valid, rest, moves = outline
        values = np.broadcast_to(rest, (len(weights), len(rest))) if moves is None \
            else _moved(rest, moves, weights)
        values = np.where(np.tile(valid, 3), values, np.nan)
        g = len(self.x)
        return values[:, :g], values[:, g:2 * g], values[:, 2 * g:]

    def visible(self, weights: np.ndarray) -> np.ndarray:
        """(n,) bool: whether any crown shows through the lips' opening in the front view."""
        weights = np.atleast_2d(np.asarray(weights, dtype=float))
        below, above = self._opening(weights)
        below, above = below + self.seal, above - self.seal
        upper = self._crowns("teeth.upper", weights)
        lower = self._crowns("teeth.lower", weights)
        spans = []  # (bottom, top, front z) of each part's visible stretch per column
        if upper is not None:
            spans.append((np.maximum(below, upper[0]), np.minimum(above, upper[1]), upper[2]))
        if lower is not None:
            # The upper crowns stand in front of the lower ones (overjet): a lower crown
            # shows only below the upper edge.
            cover = np.inf if upper is None else np.where(np.isnan(upper[0]), np.inf, upper[0])
            spans.append((np.maximum(below, lower[0]),
                          np.minimum(np.minimum(above, lower[1]), cover), lower[2]))
        shown = np.zeros(len(weights), dtype=bool)
        for bottom, top, front in spans:
            seen = top - bottom > self.gap  # NaN (no lip or no crown there): False
            seen = self._behind_tongue(weights, seen, bottom, top, front)
            shown |= seen.any(axis=1)
        return shown

    def _behind_tongue(self, weights, seen, bottom, top, front):
        """``seen`` (n, G) less the columns the tongue hides: tongue nodes in front of the
        crown's labial face within :data:`TONGUE_REACH` of the column's x, covering its
        visible stretch to within the gap at both ends."""
        if self._tongue is None:
            return seen
        rest, columns, node, column = self._tongue
        rows = np.flatnonzero(seen.any(axis=1))
        # Depth first (in most poses the tongue lies behind every crown it could hide),
        # then x and y of the rows where some node is ahead of a crown.
        z = (rest[:, 2] + weights[rows] @ columns[:, :, 2])[:, node]  # (r, P) per pair
        deep = z > front[rows][:, column]
        keep = deep.any(axis=1)
        rows, z, deep = rows[keep], z[keep], deep[keep]
        if not len(rows):
            return seen
        x = (rest[:, 0] + weights[rows] @ columns[:, :, 0])[:, node]
        y = (rest[:, 1] + weights[rows] @ columns[:, :, 1])[:, node]
        ahead = deep & (np.abs(x - self.x[column]) < TONGUE_REACH)
        starts = np.flatnonzero(np.r_[True, column[1:] != column[:-1]])
        lowest = np.full((len(rows), len(self.x)), np.inf)
        highest = np.full((len(rows), len(self.x)), -np.inf)
        lowest[:, column[starts]] = np.minimum.reduceat(np.where(ahead, y, np.inf), starts, axis=1)
        highest[:, column[starts]] = np.maximum.reduceat(np.where(ahead, y, -np.inf), starts, axis=1)
        seen = seen.copy()
        seen[rows] &= (lowest - bottom[rows] > self.gap) | (top[rows] - highest > self.gap)
        return seen


class ArticulationProbe:
    """The jaw, the tongue's tip and whether teeth show, for poses of ``face`` given as
    weights over ``basis`` (docs/motion.md "Measuring"). Every figure is NaN (or False)
    on a face without the part it reads."""

    def __init__(self, face, basis: PoseBasis):
        skin_count = face.skin.node_count
        jaw = getattr(face, "jaw", None)
        self._jaw = JawReading(face, basis)
        parts = {p.name: p for p in face.parts}
        self._edge = upper_incisal_edge(parts.get("teeth.upper"))
        self._tip = None
        marks = face.tongue.landmarks
        if self._edge is not None and face.tongue.node_count and "tongue.tip" in marks:
            node = skin_count + marks["tongue.tip"]
            self._tip = (basis.rest[node], np.ascontiguousarray(basis.columns[:, node]))
        self._teeth = (_TeethView(face, basis, parts)
                       if {"teeth.upper", "teeth.lower"} & set(parts) else None)

    def jaw(self, weights) -> np.ndarray:
        """(F,) the jaw's angle, degrees (positive open): ``weights @`` each column's
        angle (:meth:`lipscript.face.jaw.Jaw.column_angles`), and with the speech model's
        jaw channel its angle (:func:`lipscript.motion.jaw_channel.jaw_angles`) besides."""
        return self._jaw(weights)

    def tongue_tip(self, weights) -> np.ndarray:
        """(F, 2) the tongue's tip node from the middle of the upper central incisors'
        incisal edge (:func:`upper_incisal_edge`), cm: forward (+z), up (+y)."""
        weights = np.atleast_2d(np.asarray(weights, dtype=float))
        if self._tip is None:
            return np.full((len(weights), 2), np.nan)
        rest, column = self._tip
        return tip_from_edge(rest + weights @ column, self._edge)

    def teeth_visible(self, weights) -> np.ndarray:
        """(F,) bool: whether any crown shows in the front view through the lips' opening
        (:class:`_TeethView`)."""
        weights = np.atleast_2d(np.asarray(weights, dtype=float))
        if self._teeth is None:
            return np.zeros(len(weights), dtype=bool)
        return self._teeth.visible(weights)


class MeasuredFrames:
    """Every output frame of ``motion`` measured (``lipc measure``'s frames), evaluated and
    measured a chunk at a time as it is read, so memory does not grow with the duration.

    Iterating gives one dict per frame: ``index``, ``time`` (s), lip ``opening``, ``width``
    and ``protrusion`` (cm), the head's ``head_pitch``, ``head_yaw``, ``head_roll``,
    ``gaze_yaw``, ``gaze_pitch`` (deg) and ``brow`` (cm above rest) (:data:`HEAD_MEASURES`),
    ``weights`` (column name -> weight), then ``jaw`` (degrees),
    ``tongue_tip`` ([forward, up] cm from the upper incisal edge), ``teeth_visible``
    (bool), and the ``phone``, ``word`` and ``stress`` of the ``timeline`` keyframe whose
    interval holds the frame's time (None without a timeline). :meth:`chunks` gives the
    same figures a chunk at a time as arrays (what the command line writes from).
    """

    def __init__(self, face, motion, timeline=None):
        self.face, self.motion = face, motion
        self.names = motion.names
        keyframes = () if timeline is None else timeline.keyframes
        #: (phone, word, stress) of every keyframe: a frame's ``keyframe`` indexes it.
        self.labels = [(k.phoneme, k.word, getattr(k, "stress", None)) for k in keyframes]
        self._starts = np.array([float(k.time) for k in keyframes])

    def __len__(self) -> int:
        return self.motion.frame_count

    def keyframes_at(self, times) -> np.ndarray:
        """(n,) the index of the keyframe whose interval [its time, the next one's) holds
        each time (s), the last one's holding every later time; -1 before the first or
        without a timeline. Times are compared as floats: an exact time k / rate and a
        keyframe's exact time round alike, so a frame on a keyframe is that keyframe's."""
        return np.searchsorted(self._starts, np.asarray(times, dtype=float), side="right") - 1

    def chunks(self):
        """Yield (first index, (n,) times s, figures, (n, J) weights) over every frame in
        order. figures: ``opening``, ``width``, ``protrusion`` (n,) cm, ``jaw`` (n,)
        degrees, the :data:`HEAD_MEASURES` (n,) deg or cm, ``tongue_tip`` (n, 2) cm, ``teeth_visible`` (n,) bool and ``keyframe``
        (n,) int (into :attr:`labels`, -1 for none)."""
        from threadpoolctl import ThreadpoolController

        probe = LipProbe(self.face, self.motion.basis)
        articulation = ArticulationProbe(self.face, self.motion.basis)
        head = head_measures(self.face, self.motion.basis)
        rate = float(self.motion.frame_rate)
        exact = self.motion.frame_rate
        # The probes' products are small (a chunk's weights times a few hundred columns):
        # BLAS's worker threads only wait on a busy machine (lipscript.fe.threads).
        threads = ThreadpoolController()
        # A motion without rigid rows (a test double) holds the head still.
        chunks = (self.motion.frame_chunks() if hasattr(self.motion, "frame_chunks") else
                  ((start, weights, np.zeros((len(weights), 5)))
                   for start, weights in self.motion.weight_chunks()))
        for start, weights, rigid in chunks:
            # The exact time k / rate, rounded once to a float (as float(Fraction) does).
            times = np.array([float(k / exact) for k in range(start, start + len(weights))]) \
                if rate != int(rate) else np.arange(start, start + len(weights)) / rate
            with threads.limit(limits=1, user_api="blas"):
                figures = probe.shapes(weights)
                figures.update(head(weights, rigid))
                figures.update(jaw=articulation.jaw(weights),
                               tongue_tip=articulation.tongue_tip(weights),
                               teeth_visible=articulation.teeth_visible(weights),
                               keyframe=self.keyframes_at(times))
            yield start, times, figures, weights

    def label(self, keyframe: int) -> tuple:
        """(phone, word, stress) of keyframe index ``keyframe`` ((None,) * 3 for -1)."""
        return self.labels[keyframe] if keyframe >= 0 else (None, None, None)

    def frame_dicts(self, start, times, figures, weights):
        """The frames of one chunk of :meth:`chunks` as the dicts iterating gives."""
        names = self.names
        columns = {k: figures[k].tolist() for k in ("opening", "width", "protrusion", "jaw",
                                                    "tongue_tip", "teeth_visible", "keyframe",
                                                    *HEAD_MEASURES)}
        for i, (time, row) in enumerate(zip(np.asarray(times, dtype=float).tolist(),
                                            np.asarray(weights).tolist())):
            phone, word, stress = self.label(columns["keyframe"][i])
            yield {"index": start + i, "time": time, "opening": columns["opening"][i],
                   "width": columns["width"][i], "protrusion": columns["protrusion"][i],
                   **{k: columns[k][i] for k in HEAD_MEASURES},
                   "weights": dict(zip(names, row)), "jaw": columns["jaw"][i],
                   "tongue_tip": columns["tongue_tip"][i],
                   "teeth_visible": columns["teeth_visible"][i],
                   "phone": phone, "word": word, "stress": stress}

    def __iter__(self):
        for chunk in self.chunks():
            yield from self.frame_dicts(*chunk)


def incisal_edge(face) -> tuple:
    """(edge (3,), thickness): the upper central incisors' incisal edge at the midline
    (:func:`upper_incisal_edge`: its lowest y and its labial (front) z there, cm) and the
    edge's labio-lingual thickness, cm (its back lies that far behind the front). The upper
    teeth are fixed to the skull, so this is one point for every pose. None without upper
    teeth."""
    from ..face.teeth import UPPER_TEETH

    teeth = next((p for p in face.parts if p.name == "teeth.upper"), None)
    edge = upper_incisal_edge(teeth)
    if edge is None:
        return None
    vertices = np.asarray(teeth.vertices)
    central = vertices[np.abs(vertices[:, 0]) < UPPER_TEETH[0].width]
    # The crowns' rounded edge: the band within 0.3 mm of its lowest point.
    band = central[central[:, 1] < edge[1] + 0.03]
    return edge, float(edge[2] - band[:, 2].min())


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
    return tip_from_edge(positions[:, face.skin.node_count + face.tongue.landmarks["tongue.tip"]],
                         edge[0])


def tip_from_edge(tip: np.ndarray, edge: np.ndarray) -> np.ndarray:
    """(n, 2) the tongue tip's positions ``tip`` (n, 3) from the upper incisal edge
    ``edge`` (3,), cm: forward (+z) and up (+y) — what :func:`tongue_tip` (over node
    positions) and :meth:`ArticulationProbe.tongue_tip` (over weights) report."""
    return np.column_stack([tip[:, 2] - edge[2], tip[:, 1] - edge[1]])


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

