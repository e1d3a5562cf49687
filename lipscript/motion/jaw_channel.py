"""The jaw as a channel of its own: two FE columns for the mandible's rotation, and every
library pose split into its jaw and its lips (JALI, Edwards et al. 2016, on the FE face).

A pose of a viseme file turns the mandible by its angle θ_j (docs/face.md "The jaw"): the
skin the jaw carries takes its share of the rigid motion, the lip targets are relative to
where the jaw takes them, and the tongue's root rides along. The rigid motion's chord is

    (R(θ) − I) v = sin θ · (a × v) + (1 − cos θ) · (a × (a × v)),   v = x − p,

so the FE response of the face to the jaw alone (every carried node at its share, every
lip landmark a viseme file targets at the share of the jaw it is relative to, the tongue
rigid, nothing else prescribed) is, the FE model being linear in what it prescribes,

    J(θ) = sin θ · S + (1 − cos θ) · C

for two fixed columns ``jaw.sin`` (S: the response to a × v) and ``jaw.cos`` (C: to
a × (a × v)). Weights sin θ and 1 − cos θ are the exact rigid rotation of the carried skin,
the lower teeth and the tongue's root at *any* angle, plus the skin's FE response to it.

The lips-only column of a pose is its library column minus its own jaw's response,
L_j = D_j − J(θ_j): what the lips do beyond riding the jaw. A frame is then

    rest + Σ_j w_j L_j + sin θ(t) S + (1 − cos θ(t)) C

with the lips' weights w and the jaw's angle θ(t) blended apart (:mod:`.speech`); a
one-hot w with θ = θ_j is D_j itself, so every library pose is still reached exactly, and
the result is still rest + Σ w D over fixed columns (render, glTF and curves export it).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..face.jaw import JAW_NAMES, jaw_angles, jaw_weights  # noqa: F401 (re-exported)
from .basis import PoseBasis

#: Bump when the meaning of the cached columns changes.
_VERSION = "jaw-channel-1"
#: The lip contours whose landmarks the viseme files target (relative to the jaw).
_LIP_CONTOURS = ("outer.", "inner.")


def _generators(jaw, points: np.ndarray) -> tuple:
    """(a × v, a × (a × v)) for ``points`` (k, 3), v = point − pivot: the chord's two
    fields per unit sin θ and per unit 1 − cos θ, cm."""
    axis = np.asarray(jaw.axis, dtype=float)
    first = np.cross(axis[None, :], np.asarray(points, dtype=float) - jaw.pivot)
    return first, np.cross(axis[None, :], first)


def _skin_targets(face, generator: int):
    """The skin's prescribed DOFs of the jaw alone (generator 0: a × v, 1: a × (a × v)):
    the carried nodes at their shares, the lip landmarks at theirs (x free on the
    midline, as a mirrored file leaves it), as a viseme file's pose prescribes them with
    every lip offset 0."""
    from ..viseme.constraints import _as_targets, landmark_share

    skin, jaw = face.skin, face.jaw
    vertices = np.asarray(skin.vertices, dtype=float)
    field = _generators(jaw, vertices)[generator]
    carried = dict(zip((int(n) for n in jaw.nodes), jaw.shares))
    released = set(int(n) for n in jaw.released)
    table = {}
    for landmark, node in sorted(skin.landmarks.items()):
        if not landmark.startswith(_LIP_CONTOURS):
            continue
        node = int(node)
        share = carried.get(node, landmark_share(landmark, skin))
        for index in {node, int(skin.mirror[node])}:
            for dof in range(3):
                if dof == 0 and int(skin.mirror[index]) == index:
                    continue
                if not skin.fixed[index, dof]:
                    table[(index, dof)] = (share * float(field[index, dof]), landmark)
    for node, share in carried.items():
        for dof in range(3):
            if (node, dof) not in table and (not skin.fixed[node, dof] or node in released):
                table[(node, dof)] = (share * float(field[node, dof]), "jaw")
    return _as_targets(table)


def _key(face) -> str:
    from ..viseme import cache
    from ..viseme.solve import _face_key, engine_sources

    hasher = cache.KeyHasher()
    hasher.text(_VERSION)
    for path in engine_sources() + [Path(__file__)]:
        hasher.text(path.name)
        hasher.bytes(path.read_bytes())
    _face_key(hasher, face)
    return hasher.hexdigest()


def jaw_columns(face) -> np.ndarray:
    """(2, N, 3) the columns ``jaw.sin`` and ``jaw.cos`` over all deformable nodes, cm
    per unit weight: solved once per face (min-energy, as the viseme files are) and
    cached like the library."""
    from ..viseme import cache

    key = _key(face)
    stored = cache.load(key)
    if (stored is not None and "columns" in stored
            and stored["columns"].shape == (2, face.node_count, 3)
            and np.isfinite(stored["columns"]).all()):
        return stored["columns"]
    columns = _solve_columns(face)
    cache.store(key, {"columns": columns})
    return columns


def _solve_columns(face) -> np.ndarray:
    from ..viseme.constraints import JawPose, _as_targets
    from ..viseme.solve import _PoseSolver

    solver = _PoseSolver(face)
    skin_count = face.skin.node_count
    columns = np.zeros((2, face.node_count, 3))
    empty = _as_targets({})
    for generator in range(2):
        # The pose's jaw only selects the jaw's support set (carried DOFs held).
        c = {"skin": _skin_targets(face, generator), "tongue": empty, "jaw": JawPose(1.0, 0.0)}
        field = solver.solve_body("skin", c, "min-energy", JAW_NAMES[generator])
        columns[generator, :skin_count] = field[:, :3]
        if face.tongue.node_count:
            # The tongue rides the jaw rigidly (a jaw-only pose asks nothing more of it).
            columns[generator, skin_count:] = _generators(face.jaw, face.tongue.vertices)[generator]
    return columns


class JawSplit:
    """A library basis split into lips-only columns and the jaw channel.

    ``angles`` (J0,) each library column's own jaw angle, degrees (read from its carried
    skin, :meth:`lipscript.face.jaw.Jaw.angle_of`); ``basis`` the J0 lips-only columns
    (named as the library's) followed by :data:`JAW_NAMES`.
    """

    def __init__(self, face, library_basis: PoseBasis):
        self.angles = face.jaw.column_angles(library_basis.columns[:, :face.skin.node_count])
        # A pose with no jaw motion (the rest) reads as 0 exactly.
        self.angles[np.abs(self.angles) < 1e-9] = 0.0
        jaw = jaw_columns(face)
        own = jaw_weights(self.angles)  # (J0, 2)
        lips = library_basis.columns - np.einsum("jk,kna->jna", own, jaw)
        # The rest column (all zeros) stays exactly zero.
        lips[~library_basis.columns.any(axis=(1, 2))] = 0.0
        self.basis = PoseBasis(library_basis.rest, np.concatenate([lips, jaw]),
                               library_basis.names + JAW_NAMES)
        self.library_columns = library_basis.column_count

    def own_weights(self, library_weights: np.ndarray) -> np.ndarray:
        """(K, J0 + 2) the weights over :attr:`basis` of poses given as library weights,
        each with its columns' own jaws blended as the library blends them: the same pose,
        up to rounding."""
        library_weights = np.atleast_2d(np.asarray(library_weights, dtype=float))
        return np.hstack([library_weights, library_weights @ jaw_weights(self.angles)])
