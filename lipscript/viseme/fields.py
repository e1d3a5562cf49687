"""Displacement fields of one FE body on one factorisation: prescribed DOFs and least-energy
fields that meet targets, for many poses at once.

A viseme pose prescribes two kinds of translations. The jaw's carried nodes (hundreds of
DOFs, the same set in every pose with a jaw) are imposed as Dirichlet conditions: they
are held by the factorisation, and one multi-right-hand-side solve lifts every pose's jaw
motion into the rest of the body. The file's landmark targets (tens of DOFs, different per
pose) are then met by the least-energy field with the Dirichlet DOFs held at zero:

    D = lift + X (Eᵀ X)⁻¹ (g − Eᵀ lift),   X = K_f⁻¹ E,

which is the minimum-strain-energy field meeting both sets (the lift's reactions act only
on the held DOFs, where the correction is zero, so the two are K-orthogonal). Columns of X
are kept per DOF, so contact corrections that add a few DOFs to a pose cost a few solves.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from ..errors import VisemeError


class BodyFields:
    """Least-energy fields of ``model`` (a :class:`lipscript.fe.ShellModel`) with the DOFs
    ``held`` (n, 6) bool (supports and Dirichlet DOFs) taken out of the factorisation."""

    def __init__(self, model, held: np.ndarray):
        self.model = model
        self.held = np.asarray(held, dtype=bool)
        self.ids, self.factor, _ = model.factorization(self.held)
        self.free = np.flatnonzero(~self.held.ravel())
        self.stiffness = model.stiffness()
        # Columns K_f⁻¹ e of the free flat DOFs asked for so far, in one growing array.
        self._where = {}
        self._store = np.zeros((self.factor.size, 0))

    def _flat(self, nodes, dofs) -> np.ndarray:
        return np.asarray(nodes, dtype=np.int64) * 6 + np.asarray(dofs, dtype=np.int64)

    def lift(self, flat_dofs: np.ndarray, values: np.ndarray) -> np.ndarray:
        """(P, n, 6) fields with the held DOFs ``flat_dofs`` (k,) at ``values`` (P, k) (the
        other held DOFs at 0) and the free DOFs in equilibrium under no load."""
        values = np.atleast_2d(values)
        n = self.model.node_count
        coupling = self.stiffness[self.free][:, flat_dofs]
        free_part = self.factor.solve(-(coupling @ values.T))
        fields = np.zeros((values.shape[0], n * 6))
        fields[:, flat_dofs] = values
        fields[:, self.free] = free_part.T
        return fields.reshape(values.shape[0], n, 6)

    def columns(self, flat_dofs: np.ndarray) -> np.ndarray:
        """(free, k) K_f⁻¹ e for each free flat DOF (solved once, kept)."""
        missing = sorted({int(d) for d in flat_dofs} - set(self._where))
        if missing:
            selector = np.zeros((self.factor.size, len(missing)))
            selector[self.ids.ravel()[missing], np.arange(len(missing))] = 1.0
            start = self._store.shape[1]
            self._store = np.hstack([self._store, self.factor.solve(selector)])
            self._where.update({dof: start + k for k, dof in enumerate(missing)})
        return self._store[:, [self._where[int(d)] for d in flat_dofs]]

    def least_energy(self, nodes, dofs, values, label: str) -> np.ndarray:
        """(n, 6) the least-energy field, held DOFs at zero, meeting ``values`` at the
        free DOFs (``nodes``, ``dofs``)."""
        field = np.zeros(self.model.node_count * 6)
        if not len(nodes):
            return field.reshape(-1, 6)
        flat = self._flat(nodes, dofs)
        if (self.ids.ravel()[flat] < 0).any():
            bad = flat[self.ids.ravel()[flat] < 0][0]
            raise VisemeError(f"{label}: a target lies on a held DOF (node {bad // 6}, DOF {bad % 6})")
        x = self.columns(flat)
        gram = x[self.ids.ravel()[flat]]
        try:
            weights = sla.cho_solve(sla.cho_factor(gram), np.asarray(values, dtype=float))
        except np.linalg.LinAlgError:
            raise VisemeError(f"{label}: the targets are not independent (two targets on one DOF "
                              f"through different landmarks?)") from None
        field[self.free] = x @ weights
        return field.reshape(-1, 6)

    def energy(self, field: np.ndarray) -> float:
        """½ dᵀ K d of an (n, 6) field."""
        d = np.asarray(field).ravel()
        return float(0.5 * d @ (self.stiffness @ d))
