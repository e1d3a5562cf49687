"""Contacts inside the mouth: how deep one part of a posed face lies inside another.

Four contact pairs are measured on any pose (node positions, cm):

- ``lip-lip``: the upper inner lip edge below the lower one (front view: at any x, the
  highest point of the lower edge above the lowest point of the upper edge);
- ``lip-teeth``: skin nodes of the mouth inside a tooth;
- ``tongue-teeth``: tongue nodes inside a tooth;
- ``tongue-lip``: tongue nodes in front of the lips' skin (outside the mouth through a lip).

Teeth are convex (:mod:`lipscript.face.teeth`), so a point's depth inside one is the least
distance to its face planes; the lower teeth move with the jaw, so a pose's points are
taken back to the lower teeth's rest frame through the inverse of the jaw's affine motion
(read from the jaw's anchor nodes, exact for a rigid jaw). A depth is positive inside.

:class:`Contacts` also tells whether the tongue's tip shows in the front view
(:meth:`Contacts.tongue_tip_visible`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


PAIRS = ("lip-lip", "lip-teeth", "tongue-teeth", "tongue-lip")
#: Skin nodes that can touch the teeth: within this box about the mouth's centre (half
#: widths x, y, cm; choice: the lips, their rolls and the skin just around them).
MOUTH_BOX = (3.2, 1.6)


def crossings(chain_xy: np.ndarray, x: np.ndarray) -> tuple:
    """For each x (m,), the lowest and highest y where the polyline ``chain_xy`` (k, 2)
    crosses the vertical line at x (NaN where it does not): (low (m,), high (m,))."""
    a, b = chain_xy[:-1], chain_xy[1:]
    x0, x1 = a[:, 0][None, :], b[:, 0][None, :]
    xs = x[:, None]
    inside = (np.minimum(x0, x1) <= xs) & (xs <= np.maximum(x0, x1)) & (x0 != x1)
    t = np.where(inside, (xs - x0) / np.where(x1 != x0, x1 - x0, 1.0), 0.0)
    y = a[:, 1][None, :] + t * (b[:, 1] - a[:, 1])[None, :]
    low = np.where(inside, y, np.inf).min(axis=1)
    high = np.where(inside, y, -np.inf).max(axis=1)
    return np.where(np.isfinite(low), low, np.nan), np.where(np.isfinite(high), high, np.nan)


@dataclass(frozen=True, eq=False)
class ToothSolid:
    """One convex tooth: ``planes`` (f, 4) with n·x + d ≤ 0 inside (unit n), its bounding
    box ``low``/``high`` (3,), and ``lower`` (True: it moves with the jaw)."""

    planes: np.ndarray
    low: np.ndarray
    high: np.ndarray
    lower: bool


def tooth_solids(part, lower: bool) -> list:
    """The convex solids of a teeth part: one per connected piece of its mesh."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import ConvexHull

    vertices, triangles = np.asarray(part.vertices), np.asarray(part.triangles)
    n = len(vertices)
    edges = np.vstack([triangles[:, [0, 1]], triangles[:, [1, 2]]])
    graph = coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n))
    count, label = connected_components(graph, directed=False)
    solids = []
    for k in range(count):
        points = vertices[label == k]
        if len(points) < 4:
            continue
        hull = ConvexHull(points)
        solids.append(ToothSolid(hull.equations, points.min(axis=0), points.max(axis=0), lower))
    return solids


def depth_in_solids(points: np.ndarray, solids) -> tuple:
    """(depth (k,), normal (k, 3)): how deep each point lies in the solid it is deepest in
    (0 outside every solid), and the outward normal of that solid's nearest face."""
    depth = np.zeros(len(points))
    normal = np.zeros((len(points), 3))
    for solid in solids:
        near = np.flatnonzero(((points >= solid.low) & (points <= solid.high)).all(axis=1))
        if not len(near):
            continue
        signed = points[near] @ solid.planes[:, :3].T + solid.planes[:, 3]  # (k, f), < 0 inside
        nearest = np.argmax(signed, axis=1)
        inside = -signed[np.arange(len(near)), nearest]
        deeper = inside > depth[near]
        depth[near[deeper]] = inside[deeper]
        normal[near[deeper]] = solid.planes[nearest[deeper], :3]
    return depth, normal


class Contacts:
    """The contact measures of one face; build once, then measure any number of poses."""

    def __init__(self, face):
        self.face = face
        skin = face.skin
        parts = {part.name: part for part in face.parts}
        self.solids = []
        for name, lower in (("teeth.upper", False), ("teeth.lower", True)):
            if name in parts:
                self.solids += tooth_solids(parts[name], lower)
        self.upper_solids = [s for s in self.solids if not s.lower]
        self.lower_solids = [s for s in self.solids if s.lower]
        marks = skin.landmarks
        rest = np.asarray(skin.vertices)
        centre = 0.5 * (rest[marks["inner.0"]] + rest[marks["inner.11"]])
        box = (np.abs(rest[:, 0] - centre[0]) < MOUTH_BOX[0]) & (np.abs(rest[:, 1] - centre[1]) < MOUTH_BOX[1])
        self.mouth_nodes = np.flatnonzero(box)
        self.upper_chain = np.asarray(skin.chains["lip.upper_inner"])
        self.lower_chain = np.asarray(skin.chains["lip.lower_inner"])
        lips = [tris for name, tris in skin.regions.items() if name.startswith("lip")]
        self.lip_triangles = (np.asarray(skin.triangles)[np.concatenate(lips)] if lips
                              else np.zeros((0, 3), dtype=np.int64))
        self.jaw = face.jaw

    # -- the jaw's frame ----------------------------------------------------------------
    def _to_lower_rest(self, points: np.ndarray, positions: np.ndarray) -> np.ndarray:
        """``points`` (k, 3) of a pose (all deformable ``positions``) taken back to the
        lower teeth's rest frame (the inverse of the jaw's motion, as the teeth follow it)."""
        jaw = self.jaw
        if jaw is None:
            return points
        linear, shift = jaw.lower_frame(positions)
        return (points - shift) @ np.linalg.inv(linear).T

    def _teeth_depths(self, points: np.ndarray, positions: np.ndarray) -> tuple:
        """(depth (k,), normal (k, 3)) of points in any tooth (normals in the pose's frame)."""
        depth, normal = depth_in_solids(points, self.upper_solids)
        if self.lower_solids:
            local = self._to_lower_rest(points, positions)
            lower_depth, lower_normal = depth_in_solids(local, self.lower_solids)
            deeper = lower_depth > depth
            depth[deeper] = lower_depth[deeper]
            normal[deeper] = lower_normal[deeper]  # a rotation of a few degrees: near enough
        return depth, normal

    def escape(self, points: np.ndarray, positions: np.ndarray, clearance: float,
               steps: int = 8) -> np.ndarray:
        """(k, 3) the moves that take ``points`` (k, 3) out of every tooth, ``clearance``
        cm clear of its face: out through the nearest face, again if that lands in a
        neighbour, until outside."""
        moved = np.array(points, dtype=float)
        for _ in range(steps):
            depth, normal = self._teeth_depths(moved, positions)
            inside = depth > 0
            if not inside.any():
                break
            moved[inside] += (depth[inside] + clearance)[:, None] * normal[inside]
        return moved - points

    # -- the measures ---------------------------------------------------------------------
    def lip_crossing(self, positions: np.ndarray) -> float:
        """The worst depth of the lower inner lip edge above the upper one, cm (0: none)."""
        upper = positions[self.upper_chain][:, :2]
        lower = positions[self.lower_chain][:, :2]
        left = max(upper[:, 0].min(), lower[:, 0].min())
        right = min(upper[:, 0].max(), lower[:, 0].max())
        x = np.linspace(left, right, 801)[1:-1]
        upper_low, _ = crossings(upper, x)
        _, lower_high = crossings(lower, x)
        overlap = np.nan_to_num(lower_high - upper_low, nan=0.0)
        return float(max(overlap.max(initial=0.0), 0.0))

    def node_depths(self, positions) -> dict:
        """Per pair, (nodes, depths) of the nodes that lie inside (``lip-teeth``: skin
        nodes; ``tongue-teeth``, ``tongue-lip``: tongue nodes, numbered in the tongue)."""
        positions = np.asarray(positions, dtype=float)
        skin_count = self.face.skin.node_count
        skin = positions[:skin_count]
        result = {}
        depth, normal = self._teeth_depths(skin[self.mouth_nodes], positions)
        inside = depth > 0
        result["lip-teeth"] = (self.mouth_nodes[inside], depth[inside], normal[inside])
        tongue = positions[skin_count:]
        if len(tongue):
            depth, normal = self._teeth_depths(tongue, positions)
            inside = np.flatnonzero(depth > 0)
            result["tongue-teeth"] = (inside, depth[inside], normal[inside])
            nodes, depth, normal = self._tongue_through_lips(tongue, skin)
            result["tongue-lip"] = (nodes, depth, normal)
        return result

    def _tongue_through_lips(self, tongue: np.ndarray, skin: np.ndarray) -> tuple:
        """Tongue nodes outside the skin of the lips: in front of a lip triangle's outer
        side, over that triangle (the opening between the lips is no lip)."""
        empty = (np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros((0, 3)))
        if not len(self.lip_triangles):
            return empty
        corners = skin[self.lip_triangles]  # (t, 3, 3)
        behind = corners[:, :, 2].min()
        near = np.flatnonzero(tongue[:, 2] > behind - 0.05)
        if not len(near):
            return empty
        # Front-view barycentric coordinates of each near tongue node in each triangle.
        a, b, c = corners[:, 0, :2], corners[:, 1, :2], corners[:, 2, :2]
        p = tongue[near, None, :2]
        v0, v1, v2 = b - a, c - a, p - a
        det = v0[:, 0] * v1[:, 1] - v0[:, 1] * v1[:, 0]
        safe = np.where(np.abs(det) > 1e-12, det, np.inf)
        u = (v2[..., 0] * v1[:, 1] - v2[..., 1] * v1[:, 0]) / safe
        w = (v0[:, 0] * v2[..., 1] - v0[:, 1] * v2[..., 0]) / safe
        over = (u >= 0) & (w >= 0) & (u + w <= 1)
        z = corners[:, 0, 2] + u * (corners[:, 1, 2] - corners[:, 0, 2]) + w * (corners[:, 2, 2] - corners[:, 0, 2])
        ahead = np.where(over, tongue[near, None, 2] - z, -np.inf)
        # The frontmost lip layer over the node decides: ahead of it is outside the mouth.
        front = np.where(over, z, -np.inf).argmax(axis=1)
        depth = ahead[np.arange(len(near)), front]
        out = np.flatnonzero(depth > 0)
        normal = np.tile([0.0, 0.0, 1.0], (len(out), 1))
        return near[out], depth[out], normal

    def penetration(self, positions) -> dict:
        """Pair name -> the worst depth, cm (0 when nothing is inside), for one pose."""
        positions = np.asarray(positions, dtype=float)
        skin = positions[: self.face.skin.node_count]
        result = {"lip-lip": self.lip_crossing(skin)}
        for name, (_, depth, _) in self.node_depths(positions).items():
            result[name] = float(depth.max(initial=0.0))
        for name in PAIRS:
            result.setdefault(name, 0.0)
        return {name: result[name] for name in PAIRS}

    def tongue_tip_visible(self, positions, tip_region: float = 0.25) -> bool:
        """Whether the tongue's tip shows in the front view: some tongue node within
        ``tip_region`` cm of the tip lies inside the mouth's opening (between the inner lip
        edges, which must be parted there) and in front of every tooth on its line of sight.
        """
        face = self.face
        if face.tongue.node_count == 0:
            return False
        positions = np.asarray(positions, dtype=float)
        skin = positions[: face.skin.node_count]
        tongue = positions[face.skin.node_count:]
        tip = tongue[face.tongue.landmarks["tongue.tip"]]
        candidates = tongue[np.linalg.norm(tongue - tip, axis=1) < tip_region]
        upper = skin[self.upper_chain][:, :2]
        lower = skin[self.lower_chain][:, :2]
        upper_low, _ = crossings(upper, candidates[:, 0])
        _, lower_high = crossings(lower, candidates[:, 0])
        opening = (candidates[:, 1] < upper_low - 0.01) & (candidates[:, 1] > lower_high + 0.01)
        if not opening.any():
            return False
        seen = candidates[opening]
        return bool((~self._hidden_by_teeth(seen, positions)).any())

    def _hidden_by_teeth(self, points: np.ndarray, positions: np.ndarray) -> np.ndarray:
        """(k,) whether a tooth lies in front of each point on its front-view line of sight
        (the jaw turns the lower teeth by a few degrees: their rest frame is near enough)."""
        hidden = np.zeros(len(points), dtype=bool)
        for solids, lower in ((self.upper_solids, False), (self.lower_solids, True)):
            local = self._to_lower_rest(points, positions) if lower else points
            for solid in solids:
                planes = solid.planes
                # The ray x + t e_z (t >= 0) meets the convex solid iff its entry parameter
                # (the largest over front-facing planes) is below its exit (the smallest
                # over back-facing ones).
                nz = planes[:, 2]
                offset = local @ planes[:, :3].T + planes[:, 3]  # (k, f)
                with np.errstate(divide="ignore", invalid="ignore"):
                    t = -offset / nz
                entry = np.where(nz < 0, t, -np.inf).max(axis=1)
                exit_ = np.where(nz > 0, t, np.inf).min(axis=1)
                parallel_out = ((np.abs(nz) < 1e-12) & (offset > 0)).any(axis=1)
                hidden |= (np.maximum(entry, 0.0) <= exit_) & ~parallel_out
        return hidden
