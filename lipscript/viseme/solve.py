"""Solve the whole viseme library on a face: one batched deformation-control solve per FE
body (and per solve method), sharing the factorisation, cached on disk.

Each pose's targets become prescribed translations of the skin and of the tongue
(:mod:`.constraints`); the FE engine's ``ShellModel.control_many`` meets them exactly with the
thesis's minimum-force solution (eq. 4) or the minimum-strain-energy one. Only translations
are used to pose the face: ``pose = rest + displacement[:, :3]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import VisemeError
from . import cache
from .constraints import pose_constraints
from .library import Library


@dataclass(frozen=True)
class SolvedLibrary:
    """The solved displacement field of every pose of a library on one face.

    keys : list of (class, state or None), the poses in library order.
    displacements : (P, N, 6) float, all deformable nodes (skin then tongue), cm and rad.
    energies : (P,) float, strain energy ½DᵀKD summed over the bodies.
    residuals : (P,) float, max |achieved − target| over the pose's targets, cm.
    target_counts : (P,) int, prescribed DOFs per pose (both bodies, mirror included).
    corrections : P dicts ``{"skin": {(node, dof): cm}, "tongue": {...}}``, the targets
        the contact corrections added to each pose (:func:`resolve_contacts`).
    """

    library: Library
    face: object
    keys: list
    displacements: np.ndarray
    energies: np.ndarray
    residuals: np.ndarray
    target_counts: np.ndarray
    from_cache: bool = False
    corrections: tuple = ()

    def index(self, name: str, state=None) -> int:
        """Row of a pose, by class name or phoneme symbol and state (VisemeError if none)."""
        viseme, state = self.library.resolve(name, state)
        return self.keys.index((viseme.name, state))

    def displacement(self, name: str, state=None) -> np.ndarray:
        """(N, 3) node translations of one pose, cm."""
        return self.displacements[self.index(name, state), :, :3]

    def positions(self, name: str, state=None) -> np.ndarray:
        """(N, 3) node positions of one pose, cm."""
        return self.face.rest_positions() + self.displacement(name, state)


def _face_key(hasher: cache.KeyHasher, face):
    for body_name in ("skin", "tongue"):
        body = getattr(face, body_name)
        hasher.text(body_name)
        for array in (body.vertices, body.triangles, body.young, body.fixed, body.mirror):
            hasher.array(np.asarray(array))
        hasher.text(repr((float(body.poisson), float(body.thickness))))
        hasher.text(repr(sorted((k, int(v)) for k, v in body.landmarks.items())))
    jaw = face.jaw
    hasher.text("jaw" if jaw is not None else "no jaw")
    if jaw is not None:
        for array in (jaw.pivot, jaw.axis, jaw.nodes, jaw.shares, jaw.released, jaw.incisor,
                      jaw.reference):
            hasher.array(np.asarray(array))


def engine_sources():
    """The source files whose code decides a solved field: the FE engine, and the reading of
    viseme files into prescribed DOFs. Their bytes are the engine's version in the cache key,
    so a changed engine never reuses fields solved by an older one."""
    from pathlib import Path

    package = Path(__file__).resolve().parent.parent
    files = sorted((package / "fe").glob("*.py"))
    files += [package / "viseme" / name for name in ("format.py", "constraints.py", "solve.py")]
    files += [package / "face" / name for name in ("jaw.py", "teeth.py", "contact.py")]
    return files


def library_key(face, library: Library, method: str | None = None) -> str:
    """The cache key of a library solved on a face: a SHA-256 over the face's arrays, the
    library's files, the lipscript version, the engine's source code and the method that
    overrides the files' (if any)."""
    from .. import __version__

    hasher = cache.KeyHasher()
    hasher.text(f"lipscript {__version__}")
    if method is not None:
        hasher.text(f"method {method}")
    for path in engine_sources():
        hasher.text(path.name)
        hasher.bytes(path.read_bytes())
    _face_key(hasher, face)
    hasher.text(library.digest)
    return hasher.hexdigest()


def solve_library(face, library: Library, use_cache: bool = True, method: str | None = None) -> SolvedLibrary:
    """Solve every pose of ``library`` on ``face`` (or read the cached result).

    ``method`` (``min-force`` or ``min-energy``) solves every pose with that method instead
    of its file's (``lipc compile --method``), to see the thesis's eq. 4 at work.
    Constraints are validated against the face every time, so a bad file is reported the
    same way whether or not a cached solve exists.
    """
    from ..options import SOLVE_METHODS

    if method is not None and method not in SOLVE_METHODS:
        raise VisemeError(f"unknown solve method {method!r}; expected one of {', '.join(SOLVE_METHODS)}")
    keys = library.pose_keys()
    constraints = [pose_constraints(library.visemes[name], state, face)
                   for name, state in keys]
    counts = np.array([c["skin"].count + c["tongue"].count for c in constraints])
    key = library_key(face, library, method)
    if use_cache:
        stored = cache.load(key)
        if _usable(stored, keys, face):
            return SolvedLibrary(library, face, keys, stored["displacements"],
                                 stored["energies"], stored["residuals"], counts, True,
                                 _unpack_corrections(stored["corrections"], len(keys)))
    from ..progress import stage

    methods = [method or library.visemes[name].method for name, _ in keys]
    # Seconds on a first run: a step per pose solved, then per pose whose contacts are resolved.
    with stage(f"solving {_whose(face)} visemes ({_when(face)})", 2 * len(keys)) as running:
        displacements, energies, residuals, solver = _solve(face, constraints, methods, keys,
                                                            running.advance)
        corrections = resolve_contacts(face, constraints, keys, displacements, energies, residuals,
                                       solver, running.advance)
    if use_cache:
        cache.store(key, {"labels": np.array([_label(k) for k in keys]),
                          "displacements": displacements, "energies": energies,
                          "residuals": residuals, "corrections": _pack_corrections(corrections)})
    return SolvedLibrary(library, face, keys, displacements, energies, residuals, counts,
                         corrections=tuple(corrections))


def _whose(face) -> str:
    """'the default face's' or 'the face's', as the progress of a first solve names it."""
    return "the default face's" if str(getattr(face, "source", "")).startswith("default") else "the face's"


def _when(face) -> str:
    """When a solve of ``face`` happens: once, then the cache folder holds it."""
    return "first run only" if str(getattr(face, "source", "")).startswith("default") else "first run with this face"


def _pack_corrections(corrections) -> np.ndarray:
    """(k, 5) rows (pose, body 0 skin / 1 tongue, node, dof, value) of the corrections."""
    rows = [(i, b, node, dof, value) for i, pose in enumerate(corrections)
            for b, body in enumerate(("skin", "tongue")) for (node, dof), value in pose[body].items()]
    return np.array(rows, dtype=float).reshape(-1, 5)


def _unpack_corrections(rows: np.ndarray, count: int) -> tuple:
    corrections = [{"skin": {}, "tongue": {}} for _ in range(count)]
    for pose, body, node, dof, value in np.asarray(rows).reshape(-1, 5):
        corrections[int(pose)][("skin", "tongue")[int(body)]][(int(node), int(dof))] = float(value)
    return tuple(corrections)


def solve_pose(face, viseme, state=None, method=None):
    """One pose of ``viseme`` solved alone, uncached, with ``method`` overriding the file's.

    Returns (displacement (N, 6), energy, residual cm, prescribed DOF count); for comparing
    the solve methods on one viseme (``lipc solve NAME --method ...``).
    """
    constraints = pose_constraints(viseme, state, face)
    count = constraints["skin"].count + constraints["tongue"].count
    key = (viseme.name, state)
    methods = [method or viseme.method]
    fields, energies, residuals, solver = _solve(face, [constraints], methods, [key])
    resolve_contacts(face, [constraints], [key], fields, energies, residuals, solver)
    return fields[0], float(energies[0]), float(residuals[0]), count


def _label(key) -> str:
    name, state = key
    return name if state is None else f"{name}.{state}"


def _usable(stored, keys, face) -> bool:
    if stored is None:
        return False
    try:
        labels = [str(label) for label in stored["labels"]]
        shape = stored["displacements"].shape
        return (labels == [_label(k) for k in keys]
                and shape == (len(keys), face.node_count, 6)
                and stored["energies"].shape == (len(keys),)
                and stored["residuals"].shape == (len(keys),)
                and stored["corrections"].ndim == 2 and stored["corrections"].shape[1] == 5
                and bool(np.isfinite(stored["displacements"]).all()))
    except (KeyError, AttributeError):
        return False


def _solve(face, constraints, methods, keys, advance=None):
    """Solve every pose: (displacements (P, N, 6), energies (P,), residuals (P,)); the
    :class:`_PoseSolver` that did it is returned too, for the contact corrections.
    ``advance()`` is called after each pose (progress)."""
    solver = _PoseSolver(face)
    pose_count = len(constraints)
    displacements = np.zeros((pose_count, face.node_count, 6))
    energies = np.zeros(pose_count)
    residuals = np.zeros(pose_count)
    solver.batch_min_force(constraints, methods)
    for i, (c, method) in enumerate(zip(constraints, methods)):
        displacements[i], energies[i] = solver.solve(c, method, _label(keys[i]))
        residuals[i] = _residual(face, c, displacements[i])
        if advance is not None:
            advance()
    return displacements, energies, residuals, solver


def _residual(face, c, field) -> float:
    """The largest |achieved − target| over a pose's prescribed DOFs, cm, from the field."""
    worst = 0.0
    for body_name, offset in (("skin", 0), ("tongue", face.skin.node_count)):
        targets = c[body_name]
        if targets.count:
            achieved = field[offset + targets.nodes, targets.dofs]
            worst = max(worst, float(np.abs(achieved - targets.values).max()))
    return worst


class _PoseSolver:
    """Solves poses of one face, one body at a time, sharing factorisations and columns.

    The skin of a pose with a jaw: the jaw's carried DOFs are Dirichlet conditions (the z
    support of the rim they carry released), the file's other targets are met on top by
    the file's method (:mod:`.fields`). The tongue rides the jaw: its field is the jaw's
    rigid motion plus the FE response, root clamped, to what its targets ask beyond it;
    its energy is that of the response alone (a rigid motion strains nothing).
    """

    def __init__(self, face):
        self.face = face
        self._models = {}
        self._fields = {}
        self._min_force = {}  # (id of a pose's constraints, body) -> its min-force field

    def batch_min_force(self, constraints, methods) -> None:
        """Solve the min-force part of every min-force pose in one batch per body and
        support set (the thesis's eq. 4 needs a solve over all targets together)."""
        for body_name in ("skin", "tongue"):
            groups = {}
            for c, method in zip(constraints, methods):
                if method == "min-force" and c[body_name].count:
                    groups.setdefault(c["jaw"] is not None and body_name == "skin", []).append(c)
            for jaw, group in groups.items():
                fields = self.fields(body_name, jaw)
                sets, lifts = [], []
                for c in group:
                    held_dofs, held_values, nodes, dofs, values = self.split(body_name, c)
                    lift = (fields.lift(held_dofs, held_values[None])[0] if len(held_dofs)
                            else np.zeros((getattr(self.face, body_name).node_count, 6)))
                    lifts.append(lift)
                    sets.append((nodes, dofs, values - lift[nodes, dofs]))
                usable = [k for k, entry in enumerate(sets) if len(entry[0])]
                results = self.model(body_name).control_many([sets[k] for k in usable], fields.held,
                                                             method="min-force") if usable else []
                solved = dict(zip(usable, results))
                for k, c in enumerate(group):
                    extra = np.asarray(solved[k].displacement) if k in solved else 0.0
                    self._min_force[(id(c), body_name)] = lifts[k] + extra

    def model(self, body_name: str):
        from ..fe import ShellModel

        if body_name not in self._models:
            body = getattr(self.face, body_name)
            self._models[body_name] = ShellModel(body.vertices, body.triangles, body.thickness,
                                                 body.young, body.poisson)
        return self._models[body_name]

    def held(self, body_name: str, jaw: bool) -> np.ndarray:
        """(n, 6) the DOFs a pose's factorisation holds: supports, and for the skin of a
        jaw pose the jaw's carried translations instead of the rim's z support."""
        body = getattr(self.face, body_name)
        held = np.array(body.fixed, dtype=bool)
        if jaw and body_name == "skin":
            held[self.face.jaw.released, 2] = False
            held[self.face.jaw.nodes, :3] = True
        return held

    def fields(self, body_name: str, jaw: bool):
        from .fields import BodyFields

        key = (body_name, jaw and body_name == "skin")
        if key not in self._fields:
            self._fields[key] = BodyFields(self.model(body_name), self.held(body_name, key[1]))
        return self._fields[key]

    def split(self, body_name: str, c):
        """A pose's targets on one body as (held flat DOFs, their values, free nodes, free
        DOFs, free values), relative to the tongue's rigid ride."""
        targets = c[body_name]
        jaw = c["jaw"] is not None
        values = np.array(targets.values, dtype=float)
        if body_name == "tongue" and jaw:
            values = values - _rigid_tongue(self.face, c["jaw"])[targets.nodes, targets.dofs]
        flat = targets.nodes * 6 + targets.dofs
        # Only the jaw's carried DOFs are held and prescribed (supports never are).
        on_held = (self.held(body_name, jaw).ravel()[flat] if body_name == "skin" and jaw
                   else np.zeros(len(flat), dtype=bool))
        return (flat[on_held], values[on_held], targets.nodes[~on_held], targets.dofs[~on_held],
                values[~on_held])

    def solve_body(self, body_name: str, c, method: str, label: str) -> np.ndarray:
        """(n, 6) one body's field of a pose (relative to the tongue's rigid ride)."""
        body = getattr(self.face, body_name)
        field = np.zeros((body.node_count, 6))
        if not c[body_name].count:
            return field
        if method == "min-force" and (id(c), body_name) in self._min_force:
            return self._min_force[(id(c), body_name)]
        fields = self.fields(body_name, c["jaw"] is not None)
        held_dofs, held_values, nodes, dofs, values = self.split(body_name, c)
        if len(held_dofs):
            field = fields.lift(held_dofs, held_values[None])[0]
        remaining = values - field[nodes, dofs]
        if method == "min-energy":
            field = field + fields.least_energy(nodes, dofs, remaining, label)
        elif len(nodes):
            result = self.model(body_name).control(nodes, dofs, remaining, fields.held, method=method)
            field = field + np.asarray(result.displacement)
        return field

    def solve(self, c, method: str, label: str):
        """((N, 6) field, energy) of one pose."""
        face = self.face
        out = np.zeros((face.node_count, 6))
        energy = 0.0
        for body_name, offset in (("skin", 0), ("tongue", face.skin.node_count)):
            body = getattr(face, body_name)
            if body.node_count == 0:
                continue
            field = self.solve_body(body_name, c, method, label)
            if not np.isfinite(field).all():
                raise VisemeError(f"{label}: the {body_name} solve gave non-finite displacements")
            if c[body_name].count:
                energy += self.fields(body_name, c["jaw"] is not None).energy(field)
            rigid = _rigid_tongue(face, c["jaw"]) if body_name == "tongue" else None
            out[offset:offset + body.node_count] = field if rigid is None else field + rigid
        return out, energy

    def correct(self, body_name: str, c, extra: dict, field: np.ndarray, label: str) -> np.ndarray:
        """(n, 6) the least-energy change of one body's (relative) ``field`` that meets the
        ``extra`` targets {(node, dof): relative value} with the pose's own targets kept."""
        fields = self.fields(body_name, c["jaw"] is not None)
        _, _, nodes, dofs, _ = self.split(body_name, c)
        keys = sorted(extra)
        extra_nodes = np.array([k[0] for k in keys], dtype=np.int64)
        extra_dofs = np.array([k[1] for k in keys], dtype=np.int64)
        wanted = np.array([extra[k] for k in keys]) - field[extra_nodes, extra_dofs]
        all_nodes = np.concatenate([nodes, extra_nodes])
        all_dofs = np.concatenate([dofs, extra_dofs])
        values = np.concatenate([np.zeros(len(nodes)), wanted])
        return fields.least_energy(all_nodes, all_dofs, values, label)


def _rigid_tongue(face, jaw):
    """(n, 6) the tongue's share of a pose's jaw: the rigid motion's translations and the
    rotation about the jaw's axis (radians), or ``None`` without a jaw motion."""
    if jaw is None or face.tongue.node_count == 0:
        return None
    field = np.zeros((face.tongue.node_count, 6))
    field[:, :3] = face.jaw.motion(face.tongue.vertices, jaw.angle, jaw.glide)
    field[:, 3:] = np.radians(jaw.angle) * np.asarray(face.jaw.axis)
    return field


#: Contacts: a pose may leave one part at most this deep inside another, cm (the issue's
#: bound is 0.02); a correction moves an offending node this far clear of the surface.
CONTACT_TOLERANCE = 0.002
CONTACT_CLEARANCE = 0.01
#: Inner lip edges nearer each other than this (front view, cm) are sealed: set touching.
LIP_SEAL = 0.04
#: Correction rounds per pose (each pushes the nodes still inside out, and re-solves).
CONTACT_ROUNDS = 10


def resolve_contacts(face, constraints, keys, displacements, energies, residuals, solver,
                     advance=None) -> list:
    """Resolve interpenetration in every solved pose, in place: lip-lip, lip-teeth,
    tongue-teeth and tongue-lip (:class:`lipscript.face.contact.Contacts`). Returns, per
    pose, the correction targets it took ({body: {(node, dof): displacement}}).

    A node found inside gets a target :data:`CONTACT_CLEARANCE` outside the surface it
    pierced (all three translations), a crossing pair of inner-lip nodes is set apart at
    its rest gap about its midpoint, and the pose gets the least-energy change that meets
    these with its own targets kept; rounds repeat until nothing is deeper than
    :data:`CONTACT_TOLERANCE`. The field stays one displacement column per pose (a blend of
    poses is still a pose). Nodes a file or the jaw prescribe are never moved: a target
    inside a tooth is the file's to fix (the tests measure every pose). ``advance()`` is
    called after each pose (progress).
    """
    from ..face.contact import Contacts

    contacts = Contacts(face)
    rest = face.rest_positions()
    skin_count = face.skin.node_count
    offsets = {"skin": 0, "tongue": skin_count}
    pairs = _lip_pairs(face.skin)
    edges = _lip_edges(face.skin)
    rest_gap = face.skin.vertices[pairs[:, 0], 1] - face.skin.vertices[pairs[:, 1], 1]
    taken_all = []
    for i, c in enumerate(constraints):
        if advance is not None and i:
            advance()  # the pose before this one is done
        extra = {"skin": {}, "tongue": {}}
        taken_all.append(extra)
        if not (c["skin"].count or c["tongue"].count):
            continue
        taken = {name: set(zip(c[name].nodes.tolist(), c[name].dofs.tolist())) for name in ("skin", "tongue")}
        rigid = _rigid_tongue(face, c["jaw"])
        for _ in range(CONTACT_ROUNDS):
            positions = rest + displacements[i, :, :3]
            changed = set()
            for pair, (nodes, depths, normals) in contacts.node_depths(positions).items():
                body = "skin" if pair == "lip-teeth" else "tongue"
                offset = offsets[body]
                keep = [k for k, node in enumerate(nodes) if depths[k] > CONTACT_TOLERANCE
                        and not any((int(node), dof) in taken[body] for dof in range(3))]
                if not keep:
                    continue
                nodes, depths, normals = nodes[keep], depths[keep], normals[keep]
                if pair == "tongue-lip":
                    moves = -(depths + CONTACT_CLEARANCE)[:, None] * normals
                else:
                    moves = contacts.escape(positions[offset + nodes], positions, CONTACT_CLEARANCE)
                fixed = getattr(face, body).fixed
                for node, move in zip(nodes.tolist(), moves):
                    push = displacements[i, offset + node, :3] + move
                    for dof in range(3):
                        if not fixed[node, dof]:
                            extra[body][(node, dof)] = float(push[dof])
                changed.add(body)
            skin_y = positions[:skin_count, 1]
            gaps = skin_y[pairs[:, 0]] - skin_y[pairs[:, 1]]
            for (upper, lower), gap, wanted in zip(pairs.tolist(), gaps, rest_gap):
                if gap >= wanted - CONTACT_TOLERANCE:
                    continue
                if (upper, 1) in taken["skin"] or (lower, 1) in taken["skin"]:
                    continue
                middle = 0.5 * (positions[upper, 1] + positions[lower, 1])
                extra["skin"][(upper, 1)] = middle + 0.5 * wanted - rest[upper, 1]
                extra["skin"][(lower, 1)] = middle - 0.5 * wanted - rest[lower, 1]
                changed.add("skin")
            for node, target in _edge_crossings(edges, positions[:skin_count]):
                if (node, 1) in taken["skin"]:
                    continue
                extra["skin"][(node, 1)] = target - rest[node, 1]
                changed.add("skin")
            if not changed:
                break
            for body in sorted(changed):
                offset = offsets[body]
                count = getattr(face, body).node_count
                field = displacements[i, offset:offset + count]
                ride = rigid if body == "tongue" and rigid is not None else 0.0
                relative = {key: value - (ride[key] if body == "tongue" and rigid is not None else 0.0)
                            for key, value in extra[body].items()}
                change = solver.correct(body, c, relative, field - ride, _label(keys[i]))
                displacements[i, offset:offset + count] = field + change
        energies[i] = sum(solver.fields(body, c["jaw"] is not None).energy(
            displacements[i, offsets[body]:offsets[body] + getattr(face, body).node_count]
            - (rigid if body == "tongue" and rigid is not None else 0.0))
            for body in ("skin", "tongue") if c[body].count or extra[body])
        residuals[i] = _residual(face, c, displacements[i])
    if advance is not None and len(constraints):
        advance()
    return taken_all


def _inner_chains(skin) -> tuple:
    """(upper, lower): the inner lip edges' node chains, (k,) int64 each (empty without)."""
    return tuple(np.asarray(skin.chains.get(name, ()), dtype=np.int64)
                 for name in ("lip.upper_inner", "lip.lower_inner"))


def _lip_edges(skin):
    """(upper, lower) the inner lip edges' node chains, or ``None`` without them."""
    upper, lower = _inner_chains(skin)
    return (upper, lower) if len(upper) > 2 and len(lower) > 2 else None


def _edge_crossings(edges, skin_positions) -> list:
    """[(node, y)]: inner-lip nodes that lie beyond the other lip's edge, or short of it
    by less than :data:`LIP_SEAL` (front view), each with the height half-way to the other
    edge.

    The node pairs of :func:`_lip_pairs` are matched by index, but a pose moves the two
    edges' nodes sideways by different amounts, so an edge can cross the other between
    its pairs; here every node is tested against the other edge's polyline at its own x
    (where the other edge is lowest, for an upper node; highest, for a lower one), and set
    half-way to it, :data:`CONTACT_TOLERANCE` on its own side (so the edges, polylines
    between the nodes, end apart by about twice that). Lips that nearly touch are sealed:
    soft lips a fraction of a millimetre apart touch, and a hairline slit would show the
    teeth behind it as a bright line beside a rounded opening.
    """
    if edges is None:
        return []
    from ..face.contact import crossings

    upper, lower = edges
    xy = skin_positions[:, :2]
    result = []
    for nodes, other, side in ((upper[1:-1], lower, 1.0), (lower[1:-1], upper, -1.0)):
        low, high = crossings(xy[other], xy[nodes, 0])
        edge = high if side > 0 else low
        gap = side * (xy[nodes, 1] - edge)
        close = np.isfinite(gap) & (gap < LIP_SEAL) & (np.abs(gap - 2.0 * CONTACT_TOLERANCE) > CONTACT_TOLERANCE)
        targets = edge[close] + side * (0.5 * gap[close] + CONTACT_TOLERANCE)
        result += [(int(n), float(y)) for n, y in zip(nodes[close], targets)]
    return result


def _lip_pairs(skin) -> np.ndarray:
    """(P, 2) the inner-lip node pairs (upper k above lower k), corners excluded."""
    upper, lower = _inner_chains(skin)
    if len(upper) != len(lower) or not len(upper):
        return np.zeros((0, 2), dtype=np.int64)
    pairs = np.column_stack([upper, lower])
    return pairs[pairs[:, 0] != pairs[:, 1]]
