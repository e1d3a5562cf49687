"""Tongue–teeth contact in blended frames: frictionless contact solved on the tongue's FE model.

Every library pose keeps its tongue out of the teeth (the face's contact correction,
docs/face.md), but a blend of two such poses need not: from behind the lower incisors (ih)
to between the teeth (TH) the tip takes the straight path of the blend, which cuts the
incisors' edge. The speech model therefore resolves the tongue's contact with the teeth in
every frame it computes, as a few more pose columns:

- **Candidates.** The tongue nodes that come within :data:`CANDIDATE_MARGIN` of a tooth in
  some blend of two library poses (or in a pose itself) — on the default face 9 nodes at
  and beside the tip. Only they can be pushed.
- **Columns.** For each candidate node and axis, the tongue's response to a load on that
  DOF alone (the tongue's supports fixed: its clamped root, which carries the jaw's
  reference, stays, so the teeth stay), scaled to move its own DOF by 1 cm: ``tongue.x.k``,
  ``tongue.y.k``, ``tongue.z.k`` for tongue node k. Any combination of loads on the
  candidates is a combination of these columns (linear elasticity), so the result is still
  a pose rest + Σ w_j D_j.
- **Per frame**, each candidate gets an escape direction u (out of the tooth it is in or
  nearest to: the normalised soft-max gradient of the tooth's face planes, so that the
  direction turns smoothly round an edge instead of jumping from one face to the next) and
  a clearance deficit e + c (e: the distance along u to the tooth's surface inside it, minus
  the distance to it outside; c = :data:`CLEARANCE`). The contact loads λ ≥ 0 along the u
  solve the linear complementarity problem

      gap = W λ − (e + c) ≥ 0,   λ ≥ 0,   λ · gap = 0,    W_ij = u_iᵀ C_ij u_j

  (C_ij: node i's displacement per unit load on node j): each candidate in contact is
  pushed out just far enough, and the others move only as the tongue's elasticity carries
  them. The problem is re-linearised :data:`ROUNDS` times at the pushed positions. Its
  solution is unique and continuous in the frame's pose (W is positive definite), so the
  correction starts and stops with the contact, without a jump.

The lower teeth ride the jaw: points are taken to their rest frame by the inverse of the
affine motion fitted to the jaw's reference nodes (as :mod:`lipscript.face.contact` does).
"""

from __future__ import annotations

import numpy as np

from .basis import PoseBasis

#: Bump when the meaning of the cached columns changes.
_VERSION = "tongue-contact-1"
#: Clearance every candidate keeps from the teeth, cm (choice: 0.05 mm, a tenth of what a
#: frame may be inside them, 0.2 mm).
CLEARANCE = 0.005
#: Tongue nodes that come this close to a tooth in a two-pose blend are candidates, cm:
#: those the correction may push (4 nodes come inside on the default face, 9 within this).
CANDIDATE_MARGIN = CLEARANCE
#: Blend fractions per pair of library poses for the candidate search.
BLEND_STEPS = 20
#: Candidates within this much more than the clearance of a tooth take part in a frame's
#: contact problem as inequalities, cm: a row that enters it already pushed inward by the
#: others' loads would otherwise change the solution at once.
ROW_REACH = 0.02
#: Softness of the escape direction at a tooth's edges, cm: face planes within a few times
#: this of the nearest one share the direction.
EDGE_SOFTNESS = 0.01
#: Re-linearisations of the contact problem per frame.
ROUNDS = 3


#: Bump when the meaning of the cached tooth solids changes.
_SOLIDS_VERSION = "tooth-solids-1"
#: The teeth parts, and whether each moves with the jaw.
_TEETH = (("teeth.upper", False), ("teeth.lower", True))


def cached_tooth_solids(face) -> list:
    """The convex solids of ``face``'s upper and lower teeth
    (:func:`lipscript.face.contact.tooth_solids`, upper first), from the cache folder once
    computed: the hulls need SciPy's graph and spatial modules (qhull), whose import costs a
    warm start about 0.15 s of CPU, more than reading every solved column. The key is the
    teeth's vertices and triangles and SciPy's version (the hulls are qhull's); the entry
    holds every solid's face planes, box and jaw flag, the same numbers as computed."""
    import scipy

    from ..face.contact import ToothSolid, tooth_solids
    from ..viseme import cache

    parts = {part.name: part for part in face.parts}
    hasher = cache.KeyHasher()
    hasher.text(f"{_SOLIDS_VERSION} scipy {scipy.__version__}")
    for name, _ in _TEETH:
        if name in parts:
            hasher.text(name)
            hasher.array(np.asarray(parts[name].vertices))
            hasher.array(np.asarray(parts[name].triangles))
    key = hasher.hexdigest()
    stored = cache.load(key)
    if stored is not None and _solids_entry_valid(stored):
        ends = np.cumsum(stored["faces"])[:-1]
        return [ToothSolid(planes, low, high, bool(lower)) for planes, low, high, lower in
                zip(np.split(stored["planes"], ends), stored["low"], stored["high"],
                    stored["lower"])]
    solids = [solid for name, lower in _TEETH if name in parts
              for solid in tooth_solids(parts[name], lower)]
    cache.store(key, {
        "planes": np.concatenate([s.planes for s in solids]) if solids else np.zeros((0, 4)),
        "faces": np.array([len(s.planes) for s in solids], dtype=np.int64),
        "low": np.array([s.low for s in solids]).reshape(-1, 3),
        "high": np.array([s.high for s in solids]).reshape(-1, 3),
        "lower": np.array([s.lower for s in solids], dtype=bool)})
    return solids


def _solids_entry_valid(stored: dict) -> bool:
    """Whether a cache entry read for :func:`cached_tooth_solids` has its arrays, of
    consistent shapes, finite."""
    names = ("planes", "faces", "low", "high", "lower")
    if not all(name in stored for name in names):
        return False
    planes, faces, low, high, lower = (stored[name] for name in names)
    count = len(faces)
    return (planes.ndim == 2 and planes.shape[1] == 4 and faces.ndim == 1
            and faces.dtype.kind == "i" and bool((faces >= 4).all())
            and int(faces.sum()) == len(planes) and low.shape == (count, 3)
            and high.shape == (count, 3) and lower.shape == (count,)
            and bool(np.isfinite(planes).all() and np.isfinite(low).all()
                     and np.isfinite(high).all()))


class Teeth:
    """The convex teeth of a face, and the lower teeth's frame in any pose."""

    def __init__(self, face):
        self.solids = cached_tooth_solids(face)
        self._screens = [_screening_planes(solid.planes) for solid in self.solids]
        jaw = face.jaw
        self.reference = None
        if jaw is not None and any(s.lower for s in self.solids):
            rest = np.asarray(jaw.reference_rest, dtype=float)
            self.reference = np.asarray(jaw.reference, dtype=np.int64)
            self._centre = rest.mean(axis=0)
            self._fit = np.linalg.pinv(np.column_stack([rest - self._centre, np.ones(len(rest))]))

    def lower_frames(self, reference_positions: np.ndarray) -> tuple:
        """(L (F, 3, 3), t (F, 3)): the lower teeth's affine motion x' = L x + t in each of F
        poses, from the jaw's reference nodes' positions (F, r, 3) (as the jaw reads it)."""
        fit = np.einsum("ar,frc->fac", self._fit, reference_positions)  # (F, 4, 3)
        linear = np.transpose(fit[:, :3], (0, 2, 1))
        return linear, fit[:, 3] - linear @ self._centre

    def contacts(self, points: np.ndarray, frames=None, reach: float = CANDIDATE_MARGIN,
                 directions: bool = True) -> tuple:
        """Every point of ``points`` (F, k, 3) within ``reach`` of a tooth, per tooth.

        Returns (frame (m,), point (m,), solid (m,), e (m,), u (m, 3) or None): one entry
        per point and tooth it lies inside or within ``reach`` of; e is the distance along u
        to the tooth's surface for a point inside it, the negated distance to its nearest
        face plane outside it, and u the unit escape direction out of the tooth (in the
        pose's frame). Without ``directions``, e is the depth below the nearest face plane
        (a quick test of contact) and u is not computed.
        """
        local_lower = None
        if frames is not None:
            linear, shift = frames
            inverse = np.linalg.inv(linear)
            # x_local = L⁻¹ (x − t) for every point of each pose, as one batched product.
            local_lower = np.matmul(points - shift[:, None, :], np.transpose(inverse, (0, 2, 1)))
        # The points near any tooth of an arch first (one pass over all of them per arch,
        # in the arch's frame), then each tooth's box over those alone: the same entries,
        # in the same order, as testing every point against every tooth.
        nearby = {}
        for in_jaw in (False, True):
            solids = [s for s in self.solids if (s.lower and local_lower is not None) == in_jaw]
            if not solids:
                continue
            local = local_lower if in_jaw else points
            low = np.min([s.low for s in solids], axis=0) - reach
            high = np.max([s.high for s in solids], axis=0) + reach
            flat = local.reshape(-1, 3)
            inside = _in_box(flat, low, high)
            f_all, k_all = np.divmod(inside, local.shape[1])
            x_all = flat[inside]
            nearby[in_jaw] = (f_all, k_all, x_all)
        found = []
        for index, solid in enumerate(self.solids):
            f_all, k_all, x_all = nearby[solid.lower and local_lower is not None]
            near = _in_box(x_all, solid.low - reach, solid.high + reach)
            if not len(near):
                continue
            # A point beyond a screening face plane by the reach is beyond the solid's:
            # those few planes drop most of the box's points before all are evaluated.
            screen = self._screens[index]
            near = near[(x_all[near] @ screen[:, :3].T + screen[:, 3]).max(axis=1) < reach]
            if not len(near):
                continue
            f_index, k_index, x = f_all[near], k_all[near], x_all[near]
            normals, offsets = solid.planes[:, :3], solid.planes[:, 3]
            values = x @ normals.T + offsets  # (m, faces), < 0 inside
            top = values.max(axis=1)
            close = top < reach
            if not close.any():
                continue
            f_index, k_index, values, top = f_index[close], k_index[close], values[close], top[close]
            if not directions:
                found.append((f_index, k_index, np.full(len(top), index), -top, None))
                continue
            soft = np.exp((values - top[:, None]) / EDGE_SOFTNESS)
            u = soft @ normals
            u /= np.linalg.norm(u, axis=1, keepdims=True)
            along = u @ normals.T
            with np.errstate(divide="ignore", invalid="ignore"):
                exit_ = np.where(along > 1e-9, -values / along, np.inf).min(axis=1)
            e = np.where(top < 0, exit_, -top)
            if solid.lower and frames is not None:
                u = np.einsum("mij,mj->mi", linear[f_index], u)
                u /= np.linalg.norm(u, axis=1, keepdims=True)
            found.append((f_index, k_index, np.full(len(top), index), e, u))
        if not found:
            empty = np.zeros(0, dtype=np.int64)
            return empty, empty, empty, np.zeros(0), np.zeros((0, 3)) if directions else None
        parts = list(zip(*found))
        return (np.concatenate(parts[0]), np.concatenate(parts[1]), np.concatenate(parts[2]),
                np.concatenate(parts[3]), np.concatenate(parts[4]) if directions else None)


#: The directions whose outermost face plane screens a tooth's points (:func:`_screening_planes`):
#: the axes and the cube's diagonals, both ways.
_SCREEN_DIRECTIONS = np.array([[x, y, z] for x in (-1, 0, 1) for y in (-1, 0, 1)
                               for z in (-1, 0, 1) if (x, y, z) != (0, 0, 0)
                               and (abs(x) + abs(y) + abs(z)) in (1, 3)], dtype=float)


def _screening_planes(planes: np.ndarray) -> np.ndarray:
    """(s, 4) the face planes of a convex solid (``planes`` (faces, 4): unit normal, offset)
    facing most nearly each of :data:`_SCREEN_DIRECTIONS` (no repeats): a point's largest
    value over them is at most its largest over all, so one beyond the reach there is
    beyond it everywhere (the lower teeth's boxes hold some 170,000 points of the candidate
    search, a few hundred of them near a tooth)."""
    return planes[np.unique(np.argmax(_SCREEN_DIRECTIONS @ planes[:, :3].T, axis=1))]


def _in_box(points: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """(m,) the indices, increasing, of the ``points`` (n, 3) inside the box from ``low``
    to ``high`` (3,) (bounds included). A box holds few of the points: testing x over all
    of them, then y and z over those left, makes the same comparisons on a small share."""
    index = np.flatnonzero((points[:, 0] >= low[0]) & (points[:, 0] <= high[0]))
    for axis in (1, 2):
        values = points[index, axis]
        index = index[(values >= low[axis]) & (values <= high[axis])]
    return index


def contact_loads(compliance: np.ndarray, deficit: np.ndarray) -> np.ndarray:
    """λ ≥ 0 (k,) with W λ − deficit ≥ 0 and λ · (W λ − deficit) = 0, for a symmetric
    positive definite ``compliance`` W (k, k): the loads that push every point with a
    positive ``deficit`` out just far enough (principal pivoting on the active set)."""
    k = len(deficit)
    active = deficit > 0
    loads = np.zeros(k)
    for _ in range(4 * k + 4):
        loads[:] = 0.0
        if active.any():
            index = np.flatnonzero(active)
            loads[index] = np.linalg.solve(compliance[np.ix_(index, index)], deficit[index])
        negative = active & (loads < 0)
        if negative.any():
            worst = np.flatnonzero(negative)[np.argmin(loads[negative])]
            active[worst] = False
            continue
        gap = compliance @ loads - deficit
        violated = ~active & (gap < -1e-12)
        if violated.any():
            worst = np.flatnonzero(violated)[np.argmin(gap[violated])]
            active[worst] = True
            continue
        break
    return np.maximum(loads, 0.0)


def tongue_columns(face, candidates: np.ndarray) -> tuple:
    """(columns (3c, N, 3), compliance (c, 3)): the tongue's responses to a load on each
    candidate's x, y and z (tongue node numbering), each scaled to move its own DOF by 1 cm
    (zero on the skin), and each DOF's own displacement per unit load before that scaling,
    relative to the largest (a load of λ on DOF (i, a) is the weight λ·compliance[i, a] on
    its column)."""
    from ..fe import ShellModel

    tongue = face.tongue
    model = ShellModel(tongue.vertices, tongue.triangles, tongue.thickness, tongue.young,
                       tongue.poisson)
    skin_count = face.skin.node_count
    columns = np.zeros((3 * len(candidates), face.node_count, 3))
    compliance = np.zeros((len(candidates), 3))
    for i, node in enumerate(candidates):
        for axis in range(3):
            loads = np.zeros((tongue.node_count, 6))
            loads[node, axis] = 1.0
            response = model.solve(loads, tongue.fixed)[:, :3]
            compliance[i, axis] = response[node, axis]
            columns[3 * i + axis, skin_count:] = response / response[node, axis]
    return columns, compliance / max(compliance.max(initial=0.0), 1e-300)


def find_candidates(face, library_basis: PoseBasis, teeth: Teeth, targets=None) -> np.ndarray:
    """(c,) tongue nodes (tongue numbering) within :data:`CANDIDATE_MARGIN` of a tooth in
    some blend of two library poses, :data:`BLEND_STEPS` fractions apart, and in those
    blends with the tongue targets' full correction toward each of their classes
    (``targets``: a :class:`lipscript.motion.tongue_targets.TongueTargets`)."""
    skin_count = face.skin.node_count
    if face.tongue.node_count == 0 or not teeth.solids:
        return np.zeros(0, dtype=np.int64)
    columns = library_basis.columns
    count = columns.shape[0]
    first, second = np.triu_indices(count, 1)
    fractions = np.linspace(0.0, 1.0, BLEND_STEPS + 1)
    weights = np.zeros((len(first) * len(fractions), count))
    rows = np.arange(len(weights))
    weights[rows, np.repeat(first, len(fractions))] = np.tile(1.0 - fractions, len(first))
    weights[rows, np.repeat(second, len(fractions))] += np.tile(fractions, len(first))
    tongue = library_basis.rest[skin_count:] + np.einsum(
        "fj,jnc->fnc", weights, columns[:, skin_count:])
    frames = None
    if teeth.reference is not None:
        reference = library_basis.rest[teeth.reference] + np.einsum(
            "fj,jnc->fnc", weights, columns[:, teeth.reference])
        frames = teeth.lower_frames(reference)
    found = [teeth.contacts(tongue, frames, CANDIDATE_MARGIN, directions=False)[1]]
    for move in (targets.probe_moves(weights) if targets is not None else ()):
        found.append(teeth.contacts(tongue + move, frames, CANDIDATE_MARGIN, directions=False)[1])
    return np.unique(np.concatenate(found)).astype(np.int64)


def _key(face, library_basis: PoseBasis, version: str = _VERSION, extra=()) -> str:
    """The cache key of tongue columns over ``library_basis`` on ``face``: the FE engine's
    sources, the tongue, the teeth, the jaw's reference and the library; ``version`` and
    ``extra`` arrays tell one set of columns from another (the contact's, the targets')."""
    from ..viseme import cache
    from ..viseme.solve import engine_sources

    hasher = cache.KeyHasher()
    hasher.text(version)
    if version == _VERSION:
        hasher.text(repr((CANDIDATE_MARGIN, BLEND_STEPS)))
    for array in extra:
        hasher.array(np.asarray(array))
    for path in engine_sources():
        hasher.text(path.name)
        hasher.bytes(path.read_bytes())
    tongue = face.tongue
    for array in (tongue.vertices, tongue.triangles, tongue.young, tongue.fixed,
                  library_basis.rest, library_basis.columns):
        hasher.array(np.asarray(array))
    for part in face.parts:
        if part.name.startswith("teeth."):
            hasher.text(part.name)
            hasher.array(np.asarray(part.vertices))
            hasher.array(np.asarray(part.triangles))
    if face.jaw is not None:
        hasher.array(np.asarray(face.jaw.reference))
    hasher.text(repr((float(tongue.poisson), float(tongue.thickness))))
    return hasher.hexdigest()


class TongueContact:
    """The tongue–teeth contact correction of one face over a library basis.

    ``names`` and ``columns`` (3c, N, 3) are the correction's pose columns;
    :meth:`weights` gives their weights for frames given as weights over ``frames_basis``
    (default: the library's; the speech model's jaw channel gives its lips-only and jaw
    columns). The candidates are found on the library's poses either way.
    """

    def __init__(self, face, library_basis: PoseBasis, frames_basis: PoseBasis | None = None,
                 targets=None):
        from ..viseme import cache

        self.teeth = Teeth(face)
        self.skin_count = face.skin.node_count
        # With tongue targets, the nodes they bring to the teeth are candidates too.
        extra = () if targets is None else (
            targets.columns, targets.probe_key(),
            *(a for pair in targets.class_targets.values() for a in pair))
        key = _key(face, library_basis, extra=extra)
        stored = cache.load(key)
        if (stored is not None and {"candidates", "columns", "compliance"} <= set(stored)
                and stored["columns"].shape == (3 * len(stored["candidates"]), face.node_count, 3)
                and np.isfinite(stored["columns"]).all()):
            candidates, columns = stored["candidates"].astype(np.int64), stored["columns"]
            compliance = stored["compliance"]
        else:
            candidates = find_candidates(face, library_basis, self.teeth, targets)
            columns, compliance = tongue_columns(face, candidates)
            cache.store(key, {"candidates": candidates, "columns": columns,
                              "compliance": compliance})
        self.candidates = candidates
        self._compliance = compliance
        self.columns = columns
        self.names = tuple(f"tongue.{axis}.{node}" for node in candidates for axis in "xyz")
        nodes = self.skin_count + candidates
        # Each candidate's position per unit weight of each library column, and of each
        # correction column: (J0, c, 3) and (3c, c, 3).
        frames_basis = frames_basis if frames_basis is not None else library_basis
        self._rest = frames_basis.rest[nodes]
        self._library = frames_basis.columns[:, nodes]
        self._response = columns[:, nodes].reshape(len(candidates), 3, len(candidates), 3)
        if self.teeth.reference is not None:
            self._reference_rest = frames_basis.rest[self.teeth.reference]
            self._reference = frames_basis.columns[:, self.teeth.reference]

    def weights(self, library: np.ndarray, moves=None) -> np.ndarray:
        """(F, 3c) the correction columns' weights for frames of (F, J0) weights over the
        frames' basis, the candidates moved further by ``moves`` (F, c, 3) cm (other tongue
        columns: the targets of :mod:`.tongue_targets`) if given."""
        count, c = len(library), len(self.candidates)
        if c and count > 1:
            # A held pose repeats its library weights frame after frame (a pause, a long
            # vowel): each run of equal rows is resolved once.
            library = np.asarray(library, dtype=float)
            changed = np.r_[True, (library[1:] != library[:-1]).any(axis=1)]
            if moves is not None:
                changed |= np.r_[True, (moves[1:] != moves[:-1]).any(axis=(1, 2))]
            if not changed.all():
                return self._weights(library[changed], None if moves is None
                                     else moves[changed])[np.cumsum(changed) - 1]
        return self._weights(library, moves)

    def _weights(self, library: np.ndarray, moves=None) -> np.ndarray:
        count, c = len(library), len(self.candidates)
        out = np.zeros((count, c, 3))
        if c == 0 or count == 0:
            return out.reshape(count, 3 * c)
        # Matrix products over the flattened columns (einsum's loop is several times slower
        # over a long run of frames).
        points = self._rest + (library @ self._library.reshape(len(self._library), -1)).reshape(
            count, *self._rest.shape)
        if moves is not None:
            points = points + moves
        frames = None
        if self.teeth.reference is not None:
            reference = self._reference_rest + (
                library @ self._reference.reshape(len(self._reference), -1)).reshape(
                count, *self._reference_rest.shape)
            frames = self.teeth.lower_frames(reference)
        near = np.unique(self.teeth.contacts(points, frames, CLEARANCE, directions=False)[0])
        if len(near):
            subset = None if frames is None else (frames[0][near], frames[1][near])
            out[near] = self._resolve(points[near], subset)
        return out.reshape(count, 3 * c)

    def _resolve(self, blend: np.ndarray, frames) -> np.ndarray:
        """(F, c, 3) the correction weights of F frames whose candidates lie at ``blend``
        (F, c, 3), ``frames`` the lower teeth's motion in each."""
        weights = np.zeros_like(blend)
        # response[j, a, i] (3,): candidate i's move per unit weight of column (j, a).
        response = self._response
        solid_count = len(self.teeth.solids)
        for _ in range(ROUNDS):
            moved = blend + np.einsum("fja,jaic->fic", weights, response)
            frame, node, solid, depth, direction = self.teeth.contacts(
                moved, frames, CLEARANCE + ROW_REACH)
            deficit = depth + CLEARANCE
            busy = np.zeros(len(blend), dtype=bool)
            busy[frame[deficit > 0]] = True
            keep = busy[frame]
            if not keep.any():
                break
            frame, node, solid, deficit, direction = (frame[keep], node[keep], solid[keep],
                                                      deficit[keep], direction[keep])
            # One row per candidate and tooth near contact; frames with the same rows
            # solve together.
            order = np.lexsort((solid, node, frame))
            frame, node, solid, deficit, direction = (frame[order], node[order], solid[order],
                                                      deficit[order], direction[order])
            starts = np.flatnonzero(np.r_[True, frame[1:] != frame[:-1]])
            groups = {}
            for a, b in zip(starts, np.r_[starts[1:], len(frame)]):
                rows = (node[a:b] * solid_count + solid[a:b]).tobytes()
                groups.setdefault(rows, []).append(a)
            for firsts in groups.values():
                firsts = np.asarray(firsts)
                size = np.count_nonzero(frame == frame[firsts[0]])
                entries = firsts[:, None] + np.arange(size)[None, :]  # (g, t)
                rows_node = node[entries[0]]
                u = direction[entries]  # (g, t, 3)
                # A load λ along u_l on candidate l is the weights λ u_l·compliance_l on
                # l's columns; W_il = u_i · (row i's candidate's move under a unit load
                # along u_l).
                per_load = u * self._compliance[rows_node]
                moves = np.einsum("gla,laic->glic", per_load,
                                  response[rows_node][:, :, rows_node])
                compliance = np.einsum("gic,glic->gil", u, moves)
                compliance += (1e-9 * np.eye(size)
                               * np.trace(compliance, axis1=1, axis2=2)[:, None, None])
                wanted = deficit[entries]
                # First guess: the rows in contact push, the others do not.
                active = wanted > 0
                both = active[:, :, None] & active[:, None, :]
                system = np.where(both, compliance, np.eye(size)[None])
                loads = np.linalg.solve(system, np.where(active, wanted, 0.0)[..., None])[..., 0]
                gaps = np.einsum("gil,gl->gi", compliance, loads) - wanted
                wrong = (loads < 0).any(axis=1) | (~active & (gaps < -1e-12)).any(axis=1)
                # Otherwise the complementarity problem decides which of them push.
                for g in np.flatnonzero(wrong):
                    loads[g] = contact_loads(compliance[g], wanted[g])
                np.add.at(weights, (frame[firsts][:, None], rows_node[None, :]),
                          loads[..., None] * per_load)
        return weights
