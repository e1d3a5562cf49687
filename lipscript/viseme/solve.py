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
    """

    library: Library
    face: object
    keys: list
    displacements: np.ndarray
    energies: np.ndarray
    residuals: np.ndarray
    target_counts: np.ndarray
    from_cache: bool = False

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


def engine_sources():
    """The source files whose code decides a solved field: the FE engine, and the reading of
    viseme files into prescribed DOFs. Their bytes are the engine's version in the cache key,
    so a changed engine never reuses fields solved by an older one."""
    from pathlib import Path

    package = Path(__file__).resolve().parent.parent
    files = sorted((package / "fe").glob("*.py"))
    files += [package / "viseme" / name for name in ("format.py", "constraints.py", "solve.py")]
    return files


def library_key(face, library: Library) -> str:
    """The cache key of a library solved on a face: a SHA-256 over the face's arrays, the
    library's files, the lipscript version and the engine's source code."""
    from .. import __version__

    hasher = cache.KeyHasher()
    hasher.text(f"lipscript {__version__}")
    for path in engine_sources():
        hasher.text(path.name)
        hasher.bytes(path.read_bytes())
    _face_key(hasher, face)
    hasher.text(library.digest)
    return hasher.hexdigest()


def solve_library(face, library: Library, use_cache: bool = True) -> SolvedLibrary:
    """Solve every pose of ``library`` on ``face`` (or read the cached result).

    Constraints are validated against the face every time, so a bad file is reported the
    same way whether or not a cached solve exists.
    """
    keys = library.pose_keys()
    constraints = [pose_constraints(library.visemes[name], state, face)
                   for name, state in keys]
    counts = np.array([c["skin"].count + c["tongue"].count for c in constraints])
    key = library_key(face, library)
    if use_cache:
        stored = cache.load(key)
        if _usable(stored, keys, face):
            return SolvedLibrary(library, face, keys, stored["displacements"],
                                 stored["energies"], stored["residuals"], counts, True)
    methods = [library.visemes[name].method for name, _ in keys]
    displacements, energies, residuals = _solve(face, constraints, methods, keys)
    if use_cache:
        cache.store(key, {"labels": np.array([_label(k) for k in keys]),
                          "displacements": displacements, "energies": energies,
                          "residuals": residuals})
    return SolvedLibrary(library, face, keys, displacements, energies, residuals, counts)


def solve_pose(face, viseme, state=None, method=None):
    """One pose of ``viseme`` solved alone, uncached, with ``method`` overriding the file's.

    Returns (displacement (N, 6), energy, residual cm, prescribed DOF count); for comparing
    the solve methods on one viseme (``lipc solve NAME --method ...``).
    """
    constraints = pose_constraints(viseme, state, face)
    count = constraints["skin"].count + constraints["tongue"].count
    key = (viseme.name, state)
    fields, energies, residuals = _solve(face, [constraints], [method or viseme.method], [key])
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
                and bool(np.isfinite(stored["displacements"]).all()))
    except (KeyError, AttributeError):
        return False


def _solve(face, constraints, methods, keys):
    from ..fe import ShellModel

    pose_count = len(constraints)
    skin_count = face.skin.node_count
    displacements = np.zeros((pose_count, face.node_count, 6))
    energies = np.zeros(pose_count)
    residuals = np.zeros(pose_count)
    for body_name, offset in (("skin", 0), ("tongue", skin_count)):
        body = getattr(face, body_name)
        rows = [i for i, c in enumerate(constraints) if c[body_name].count]
        if not rows:
            continue
        model = ShellModel(body.vertices, body.triangles, body.thickness, body.young,
                           body.poisson)
        for method in sorted({methods[i] for i in rows}):
            batch = [i for i in rows if methods[i] == method]
            sets = [(constraints[i][body_name].nodes, constraints[i][body_name].dofs,
                     constraints[i][body_name].values) for i in batch]
            results = model.control_many(sets, body.fixed, method=method)
            for i, result in zip(batch, results):
                field = np.asarray(result.displacement)
                if not np.isfinite(field).all():
                    raise VisemeError(f"{_label(keys[i])}: the {body_name} solve gave "
                                      f"non-finite displacements")
                displacements[i, offset:offset + body.node_count] = field
                energies[i] += float(result.energy)
                targets = constraints[i][body_name]
                # Measured here from the field itself, not taken from the engine.
                achieved = field[targets.nodes, targets.dofs]
                residuals[i] = max(residuals[i], float(np.abs(achieved - targets.values).max()))
    return displacements, energies, residuals
