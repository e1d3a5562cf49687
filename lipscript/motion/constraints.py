"""Lip constraints as extra pose columns, solved by the FE model itself.

The inner lip edges (``lip.upper_inner`` and ``lip.lower_inner``) pair up node by node,
upper k above lower k; the pair's *gap* is y(upper k) − y(lower k), a linear functional of
the pose. The closure basis has one column per pair: the skin's minimum-strain-energy
response (the viseme solver's ``min-energy``, supports fixed) to opening that pair's gap by
1 cm about its midpoint — upper node +0.5 cm, lower node −0.5 cm in y — while every other
inner-lip node, and the pair's x and z, stay put. So the columns' gaps are the identity:
adding λ_k of column k changes pair k's gap by exactly λ_k and no other pair's, and the rest
of the face follows as the FE model says (design note: shared/MOTION.md, "Constraints as
extra columns"). Solved once per face and cached like the viseme library.
"""

from __future__ import annotations

import numpy as np

from .basis import PoseBasis

UPPER_CHAIN, LOWER_CHAIN = "lip.upper_inner", "lip.lower_inner"
#: Bump when the meaning of the cached closure columns changes.
_BASIS_VERSION = "closure-basis-1"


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


def _basis_key(face) -> str:
    from ..viseme import cache
    from ..viseme.solve import engine_sources

    hasher = cache.KeyHasher()
    hasher.text(_BASIS_VERSION)
    for path in engine_sources():
        hasher.text(path.name)
        hasher.bytes(path.read_bytes())
    skin = face.skin
    for array in (skin.vertices, skin.triangles, skin.young, skin.fixed,
                  inner_lip_pairs(skin)):
        hasher.array(np.asarray(array))
    hasher.text(repr((float(skin.poisson), float(skin.thickness), face.node_count)))
    return hasher.hexdigest()


def closure_basis(face) -> tuple:
    """``(pairs, columns)``: (P, 2) inner-lip pairs and (P, N, 3) closure columns, cm per
    cm of gap, over all deformable nodes (zero on the tongue)."""
    from ..viseme import cache

    pairs = inner_lip_pairs(face.skin)
    key = _basis_key(face)
    stored = cache.load(key)
    if (stored is not None and "columns" in stored
            and stored["columns"].shape == (len(pairs), face.node_count, 3)
            and np.isfinite(stored["columns"]).all()):
        return pairs, stored["columns"]
    columns = _solve_closure_columns(face, pairs)
    cache.store(key, {"columns": columns})
    return pairs, columns


def _solve_closure_columns(face, pairs: np.ndarray) -> np.ndarray:
    from ..fe import ShellModel

    skin = face.skin
    model = ShellModel(skin.vertices, skin.triangles, skin.thickness, skin.young, skin.poisson)
    inner = pairs.reshape(-1)  # upper 0, lower 0, upper 1, ...
    nodes = np.repeat(inner, 3)
    dofs = np.tile(np.arange(3), len(inner))
    sets = []
    for k in range(len(pairs)):
        values = np.zeros(len(nodes))
        values[6 * k + 1] = 0.5     # upper k, y
        values[6 * k + 4] = -0.5    # lower k, y
        sets.append((nodes, dofs, values))
    results = model.control_many(sets, skin.fixed, method="min-energy")
    columns = np.zeros((len(pairs), face.node_count, 3))
    for k, result in enumerate(results):
        columns[k, :skin.node_count] = np.asarray(result.displacement)[:, :3]
    return columns


class LipGaps:
    """The inner-lip gaps of poses given as library weights, as linear functionals.

    ``pairs`` (P, 2) skin nodes; ``rest`` (P,) the rest pose's gaps, cm; ``per_column``
    (P, J) each library column's change of every gap, cm per unit weight.
    """

    def __init__(self, pairs: np.ndarray, basis: PoseBasis):
        upper, lower = pairs[:, 0], pairs[:, 1]
        self.pairs = pairs
        self.rest = basis.rest[upper, 1] - basis.rest[lower, 1]
        self.per_column = (basis.columns[:, upper, 1] - basis.columns[:, lower, 1]).T

    def gaps(self, weights: np.ndarray) -> np.ndarray:
        """(F, P) gaps, cm, of (F, J) library weights."""
        return self.rest[None, :] + np.asarray(weights) @ self.per_column.T
