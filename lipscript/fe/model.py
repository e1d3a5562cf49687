"""ShellModel: a triangulated thin shell, its stiffness, static solves and deformation control."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..errors import SolverError
from .assembly import DOF_NAMES, DOFS_PER_NODE, assemble, dof_label, id_array
from .element import DEFAULT_DRILLING, element_stiffness_batch, local_frames
from .factorization import Factorization, NotPositiveDefinite, raise_if_singular
from .mechanisms import check_rigid_modes, check_stiffened
from .threads import single_threaded_blas


class ShellModel:
    """A flat-faceted thin shell of CST + DKT + drilling triangles.

    Parameters
    ----------
    vertices : (n, 3) float
        Node positions (length unit L, cm for faces).
    triangles : (m, 3) int
        Node indices per triangle.
    thickness : float or (m,) float
        Shell thickness (L).
    young : float or (m,) float
        Young's modulus per triangle (force / L²).
    poisson : float
        Poisson's ratio, in (−1, ½).
    drilling : float
        Drilling factor μ (element.DEFAULT_DRILLING).
    solver : {"auto", "cholmod", "superlu"}
        Sparse factorisation backend (factorization.py).

    The model is immutable; the stiffness and one factorisation per ``fixed`` mask are cached.
    """

    def __init__(
        self,
        vertices,
        triangles,
        thickness,
        young,
        poisson,
        *,
        drilling: float = DEFAULT_DRILLING,
        solver: str = "auto",
    ):
        self.vertices = _readonly(np.asarray(vertices, dtype=float))
        self.triangles = _readonly(np.asarray(triangles))
        self.poisson = float(poisson)
        self.drilling = float(drilling)
        self.solver = solver
        self._validate_mesh()
        m = self.triangles.shape[0]
        self.young = _per_triangle("young", young, m)
        self.thickness = _per_triangle("thickness", thickness, m)
        self._validate_materials()
        self.triangles = _readonly(self.triangles.astype(np.int64))
        self._stiffness = None
        self._factorizations: dict[bytes, tuple[np.ndarray, Factorization, sp.csr_matrix]] = {}

    # -- construction ------------------------------------------------------------------

    def _validate_mesh(self) -> None:
        v, t = self.vertices, self.triangles
        if v.ndim != 2 or v.shape[1] != 3 or v.shape[0] == 0:
            raise SolverError(f"vertices must be an (n, 3) array, got shape {v.shape}")
        bad = np.flatnonzero(~np.isfinite(v).all(axis=1))
        if bad.size:
            raise SolverError(f"node {bad[0]} has a non-finite position {v[bad[0]].tolist()}")
        if t.ndim != 2 or t.shape[1] != 3 or t.shape[0] == 0:
            raise SolverError(f"triangles must be an (m, 3) array, got shape {t.shape}")
        if not np.issubdtype(t.dtype, np.integer):
            raise SolverError(f"triangles must hold integer node indices, got {t.dtype}")
        out = np.flatnonzero(((t < 0) | (t >= v.shape[0])).any(axis=1))
        if out.size:
            raise SolverError(
                f"triangle {out[0]} refers to node(s) outside 0..{v.shape[0] - 1}: "
                f"{t[out[0]].tolist()}"
            )
        _, _, area = local_frames(v[t])
        length = np.linalg.norm(v[t] - v[t[:, [1, 2, 0]]], axis=2).max(axis=1)
        degenerate = np.flatnonzero(~(area > 1e-12 * length**2))
        if degenerate.size:
            e = degenerate[0]
            raise SolverError(f"triangle {e} (nodes {t[e].tolist()}) is degenerate (zero area)")

    def _validate_materials(self) -> None:
        for name, values in (("young", self.young), ("thickness", self.thickness)):
            bad = np.flatnonzero(~(np.isfinite(values) & (values > 0)))
            if bad.size:
                raise SolverError(
                    f"triangle {bad[0]}: {name} must be positive and finite, got {values[bad[0]]}"
                )
        if not (-1.0 < self.poisson < 0.5):
            raise SolverError(f"poisson must lie in (-1, 0.5), got {self.poisson}")

    @property
    def node_count(self) -> int:
        return int(self.vertices.shape[0])

    @property
    def dof_count(self) -> int:
        return DOFS_PER_NODE * self.node_count

    def element_matrices(self) -> np.ndarray:
        """(m, 18, 18) global-frame element stiffness matrices."""
        return element_stiffness_batch(
            self.vertices[self.triangles], self.young, self.poisson, self.thickness, self.drilling
        )

    @single_threaded_blas
    def stiffness(self) -> sp.csr_matrix:
        """Global stiffness K, (6n, 6n) CSR; DOF ``6 i + d`` is node i's d of (u, v, w, θx, θy, θz)."""
        if self._stiffness is None:
            self._stiffness = assemble(self.element_matrices(), self.triangles, self.node_count)
        return self._stiffness

    # -- supports and factorisation ----------------------------------------------------

    def check_fixed(self, fixed) -> np.ndarray:
        """``fixed`` as a validated (n, 6) bool array."""
        fixed = np.asarray(fixed)
        if fixed.shape != (self.node_count, DOFS_PER_NODE):
            raise SolverError(
                f"fixed must be an ({self.node_count}, 6) bool array, got shape {fixed.shape}"
            )
        return fixed.astype(bool)

    @single_threaded_blas
    def factorization(self, fixed) -> tuple[np.ndarray, Factorization, sp.csr_matrix]:
        """(ID array (n, 6), factorised reduced K, reduced K) for a support mask, cached.

        Raises SolverError naming the DOFs if the supports leave the shell free to move.
        """
        fixed = self.check_fixed(fixed)
        key = np.packbits(fixed).tobytes()
        cached = self._factorizations.get(key)
        if cached is not None:
            return cached
        stiffness = self.stiffness()
        check_stiffened(stiffness.diagonal(), fixed)
        rotation, _, _ = local_frames(self.vertices[self.triangles])
        check_rigid_modes(self.vertices, self.triangles, rotation[:, 2], fixed)
        ids = id_array(fixed)
        free = np.flatnonzero(~fixed.ravel())
        reduced = stiffness[free][:, free].tocsr()
        labels = _LazyLabels(free)
        try:
            factor = Factorization(reduced, self.solver)
        except NotPositiveDefinite:
            # Name the DOFs of the mechanism with a factorisation that tolerates it.
            try:
                tolerant = Factorization(reduced, "superlu")
            except NotPositiveDefinite:
                tolerant = None
            if tolerant is not None:
                raise_if_singular(reduced, tolerant, labels, relative_tolerance=np.inf)
            raise SolverError(
                "the stiffness matrix is singular: some DOFs are unrestrained"
            ) from None
        raise_if_singular(reduced, factor, labels)
        entry = (_readonly(ids), factor, reduced)
        self._factorizations[key] = entry
        return entry

    # -- solves ------------------------------------------------------------------------

    @single_threaded_blas
    def solve(self, loads, fixed) -> np.ndarray:
        """Static displacements (n, 6) under nodal loads (n, 6) with DOFs ``fixed`` held at 0.

        Loads on fixed DOFs are taken by the supports.
        """
        loads = np.asarray(loads, dtype=float)
        if loads.shape != (self.node_count, DOFS_PER_NODE):
            raise SolverError(
                f"loads must be an ({self.node_count}, 6) array, got shape {loads.shape}"
            )
        bad = np.flatnonzero(~np.isfinite(loads.ravel()))
        if bad.size:
            raise SolverError(f"load at {dof_label(bad[0])} is not finite")
        ids, factor, _ = self.factorization(fixed)
        free = ids.ravel() >= 0
        displacement = np.zeros(self.dof_count)
        displacement[free] = factor.solve(loads.ravel()[free])
        return displacement.reshape(self.node_count, DOFS_PER_NODE)

    def control(self, nodes, dofs, values, fixed, method: str = "min-force"):
        """Deformation control (thesis eq. 4): meet target displacements at chosen DOFs.

        Parameters
        ----------
        nodes : (k,) int node indices; dofs : (k,) int 0..5 or names "u", "v", "w", ...;
        values : (k,) target displacements (L); fixed : (n, 6) bool.
        method : "min-force" (R' = Pᵀ(PPᵀ)⁻¹D_g, thesis eq. 4) or "min-energy"
            (minimum strain energy, forces only at the targeted DOFs).

        Returns
        -------
        ControlResult with displacement (n, 6), forces (n, 6), energy ½DᵀKD, residual
        (largest |D − target| over the targets).
        """
        from .control import Targets, solve_control

        return solve_control(self, [Targets(nodes, dofs, values)], fixed, method)[0]

    def control_many(self, target_sets, fixed, method: str = "min-force"):
        """Solve many target sets on one support mask together (a viseme library).

        ``target_sets`` holds ``Targets`` or ``(nodes, dofs, values)`` tuples. The sets share
        one factorisation and one multi-right-hand-side solve for the union of targeted DOFs.
        Returns a list of ControlResult in the same order.
        """
        from .control import Targets, solve_control

        sets = [t if isinstance(t, Targets) else Targets(*t) for t in target_sets]
        return solve_control(self, sets, fixed, method)


class _LazyLabels:
    """labels[i] = 'node N DOF d' of free DOF i, built on demand (only for error messages)."""

    def __init__(self, free_dofs: np.ndarray):
        self._free = free_dofs

    def __getitem__(self, index) -> str:
        return dof_label(self._free[int(index)])


def _per_triangle(name: str, value, count: int) -> np.ndarray:
    """A scalar or (m,) material value as a read-only (m,) float array."""
    array = np.asarray(value, dtype=float)
    if array.ndim == 0:
        return _readonly(np.full(count, float(array)))
    if array.shape != (count,):
        raise SolverError(
            f"{name} must be one number or one per triangle ({count}), got shape {array.shape}"
        )
    return _readonly(array)


def _readonly(array: np.ndarray) -> np.ndarray:
    array = np.array(array, copy=True)
    array.setflags(write=False)
    return array


__all__ = ["ShellModel", "DOF_NAMES"]
