"""Lip constraints as extra pose columns, solved by the FE model itself.

The inner lip edges (``lip.upper_inner`` and ``lip.lower_inner``) pair up node by node,
upper k above lower k; a pair's *gap* is y(upper k) − y(lower k). The lip basis has a
column per inner-lip node and direction it controls — the y of every paired node (upper 0,
lower 0, upper 1, ...) and the z of every lower node: the skin's minimum-strain-energy
response (the viseme solver's ``min-energy``, supports fixed) to moving that one DOF by
1 cm while every other inner-lip DOF (x, y and z of every paired node) stays put. So the
columns act on the controlled DOFs as the identity: adding λ of a column moves its DOF by
exactly λ and no other controlled DOF, and the rest of the face follows as the FE model
says (design note: shared/MOTION.md, "Constraints as extra columns"). Solved once per face
and cached like the viseme library.

The skin the jaw carries (:attr:`lipscript.face.jaw.Jaw.nodes`: the chin block over the
front of the mandible and the lower rim of the mask) is held still in these solves, as the
mandible holds it: a lip correction moves the lips and the soft band between the lower lip
and the chin, never the chin itself, and a blended frame's chin stays where the blend's jaw
put it. The lower lip is no part of that skin (the jaw carries it only through the lip
targets of the viseme files, with a share falling toward the corners).
"""

from __future__ import annotations

import numpy as np

from .basis import PoseBasis

UPPER_CHAIN, LOWER_CHAIN = "lip.upper_inner", "lip.lower_inner"
#: Bump when the meaning of the cached closure columns changes.
_BASIS_VERSION = "lip-basis-2"


def inner_lip_pairs(skin) -> np.ndarray:
    """(P, 2) skin node indices (upper, lower) of the inner-lip pairs, corner to corner;
    the corners, shared by both chains, are not pairs."""
    upper = np.asarray(skin.chains[UPPER_CHAIN], dtype=np.int64)
    lower = np.asarray(skin.chains[LOWER_CHAIN], dtype=np.int64)
    if len(upper) != len(lower):
        from ..errors import FaceError

        raise FaceError(f"the inner lip chains differ in length ({len(upper)} upper, "
                        f"{len(lower)} lower nodes): the lips cannot be paired for closure")
    pairs = np.column_stack([upper, lower])
    return pairs[pairs[:, 0] != pairs[:, 1]]


def jaw_held_nodes(face, pairs: np.ndarray) -> np.ndarray:
    """(h,) skin nodes the lip columns hold still: every node the jaw carries, but for the
    inner-lip nodes the columns control (none on the default face); empty without a jaw."""
    jaw = getattr(face, "jaw", None)
    if jaw is None:
        return np.zeros(0, dtype=np.int64)
    nodes = np.asarray(jaw.nodes, dtype=np.int64)
    return nodes[~np.isin(nodes, pairs)]


def _basis_key(face) -> str:
    from ..viseme import cache
    from ..viseme.solve import engine_sources

    hasher = cache.KeyHasher()
    hasher.text(_BASIS_VERSION)
    for path in engine_sources():
        hasher.text(path.name)
        hasher.bytes(path.read_bytes())
    skin = face.skin
    pairs = inner_lip_pairs(skin)
    for array in (skin.vertices, skin.triangles, skin.young, skin.fixed, pairs,
                  jaw_held_nodes(face, pairs)):
        hasher.array(np.asarray(array))
    hasher.text(repr((float(skin.poisson), float(skin.thickness), face.node_count)))
    return hasher.hexdigest()


def lip_basis(face) -> tuple:
    """``(pairs, names, columns)``: (P, 2) inner-lip pairs, the 3P column names
    (``lip.y.upper.k``, ``lip.y.lower.k``, then ``lip.z.lower.k``) and (3P, N, 3) columns,
    cm per cm, over all deformable nodes (zero on the tongue)."""
    from ..viseme import cache

    pairs = inner_lip_pairs(face.skin)
    count = len(pairs)
    names = tuple(f"lip.y.{side}.{k}" for k in range(count) for side in ("upper", "lower"))
    names += tuple(f"lip.z.lower.{k}" for k in range(count))
    key = _basis_key(face)
    stored = cache.load(key)
    if (stored is not None and "columns" in stored
            and stored["columns"].shape == (3 * count, face.node_count, 3)
            and np.isfinite(stored["columns"]).all()):
        return pairs, names, stored["columns"]
    columns = _solve_lip_columns(face, pairs)
    cache.store(key, {"columns": columns})
    return pairs, names, columns


def _solve_lip_columns(face, pairs: np.ndarray) -> np.ndarray:
    from ..fe import ShellModel

    skin = face.skin
    model = ShellModel(skin.vertices, skin.triangles, skin.thickness, skin.young, skin.poisson)
    inner = pairs.reshape(-1)  # upper 0, lower 0, upper 1, ...
    nodes = np.repeat(inner, 3)
    dofs = np.tile(np.arange(3), len(inner))
    # The controlled DOF of each column, as an index into (nodes, dofs): y of every paired
    # node in order, then z of every lower node.
    controlled = [3 * i + 1 for i in range(len(inner))]
    controlled += [3 * (2 * k + 1) + 2 for k in range(len(pairs))]
    sets = []
    for index in controlled:
        values = np.zeros(len(nodes))
        values[index] = 1.0
        sets.append((nodes, dofs, values))
    # The jaw's skin is held (translations) like a support: the chin stays where the jaw is.
    fixed = np.array(skin.fixed, dtype=bool)
    fixed[jaw_held_nodes(face, pairs), :3] = True
    results = model.control_many(sets, fixed, method="min-energy")
    columns = np.zeros((len(controlled), face.node_count, 3))
    for k, result in enumerate(results):
        columns[k, :skin.node_count] = np.asarray(result.displacement)[:, :3]
    return columns


class LipCoordinates:
    """The controlled inner-lip coordinates of poses given as library weights, as linear
    functionals: y of the upper nodes (P,), y of the lower nodes (P,), z of the lower nodes
    (P,), cm.

    ``rest`` maps each of ``upper_y``, ``lower_y``, ``lower_z`` to its (P,) rest values;
    ``per_column`` to its (P, J) change per unit weight of each library column.
    """

    def __init__(self, pairs: np.ndarray, basis: PoseBasis):
        upper, lower = pairs[:, 0], pairs[:, 1]
        picks = {"upper_y": (upper, 1), "lower_y": (lower, 1), "lower_z": (lower, 2)}
        self.pairs = pairs
        self.rest = {name: basis.rest[nodes, axis] for name, (nodes, axis) in picks.items()}
        self.per_column = {name: basis.columns[:, nodes, axis].T
                           for name, (nodes, axis) in picks.items()}

    def of(self, weights: np.ndarray) -> dict:
        """(F, P) ``upper_y``, ``lower_y``, ``lower_z`` of (F, J) library weights."""
        weights = np.asarray(weights)
        return {name: self.rest[name][None, :] + weights @ self.per_column[name].T
                for name in self.rest}

    @property
    def rest_gap(self) -> np.ndarray:
        """(P,) the rest pose's gaps, cm."""
        return self.rest["upper_y"] - self.rest["lower_y"]
