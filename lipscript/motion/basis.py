"""The pose basis: the solved library as fixed columns, so that a frame is a weight vector.

The skin and tongue are linear FE models, so a blend of solved poses is itself a solved
pose: ``positions = rest + Σ_j w_j · D_j``. :class:`PoseBasis` holds the rest positions and
the J columns D_j (one per pose of the library: each viseme's shape and each plosive
state; the rest class ``sil`` is a zero column, so weights that sum to 1 describe every
blend, the rest pose included). Models may append further columns (e.g. FE responses to
lip-closure constraints). Rendering uploads D once; glTF writes D as morph targets.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def pose_name(viseme: str, state: str | None) -> str:
    """A column's name: the class, or ``class.state`` (``PP.start``)."""
    return viseme if state is None else f"{viseme}.{state}"


@dataclass(frozen=True, eq=False)
class PoseBasis:
    """Rest positions and pose columns of one face.

    rest : (N, 3) float, node positions at rest (skin then tongue), cm.
    columns : (J, N, 3) float, each column's node displacements, cm.
    names : J column names (``oh``, ``PP.start``, ...), unique.
    """

    rest: np.ndarray
    columns: np.ndarray
    names: tuple

    def __post_init__(self):
        count, nodes = len(self.names), self.rest.shape[0]
        if self.columns.shape != (count, nodes, 3):
            raise ValueError(f"columns must be ({count}, {nodes}, 3), got {self.columns.shape}")
        if len(set(self.names)) != count:
            raise ValueError("column names must be unique")

    @property
    def column_count(self) -> int:
        return len(self.names)

    @property
    def node_count(self) -> int:
        return self.rest.shape[0]

    def index(self, name: str) -> int:
        """The column of ``name`` (KeyError if there is none)."""
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(name) from None

    def one_hot(self, name: str) -> np.ndarray:
        """(J,) the weight vector of one column alone."""
        weights = np.zeros(self.column_count)
        weights[self.index(name)] = 1.0
        return weights

    def displacements(self, weights) -> np.ndarray:
        """(F, N, 3) displacements, cm, of (F, J) weights.

        Accumulated column by column over the non-zero weights, in column order, with
        separate multiplies and adds: a one-hot frame is its column bit for bit, and a
        two-column blend is ``w_a D_a + w_b D_b`` exactly as eq. 24 writes it.
        """
        weights = np.atleast_2d(np.asarray(weights, dtype=float))
        out = np.zeros((weights.shape[0], self.node_count, 3))
        for j in np.flatnonzero((weights != 0).any(axis=0)):
            rows = np.flatnonzero(weights[:, j])
            out[rows] += weights[rows, j, None, None] * self.columns[j]
        return out

    def positions(self, weights) -> np.ndarray:
        """(F, N, 3) node positions, cm, of (F, J) weights."""
        return self.rest + self.displacements(weights)

    def extended(self, names, columns) -> "PoseBasis":
        """This basis with further columns ((K, N, 3), named ``names``) appended."""
        columns = np.asarray(columns, dtype=float).reshape(len(names), self.node_count, 3)
        return PoseBasis(self.rest, np.concatenate([self.columns, columns]),
                         self.names + tuple(names))


def library_basis(solved) -> PoseBasis:
    """The basis of a :class:`~lipscript.viseme.SolvedLibrary`: one column per pose key in
    library order (translations only: ``displacement[:, :3]``)."""
    names = tuple(pose_name(name, state) for name, state in solved.keys)
    columns = np.ascontiguousarray(solved.displacements[:, :, :3])
    return PoseBasis(solved.face.rest_positions(), columns, names)
