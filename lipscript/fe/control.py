"""Deformation control: displacements that meet prescribed targets at chosen DOFs (§2.4, 3.4).

With E the (N, k) selector of the targeted free DOFs and X = K⁻¹E (k solves with the
factorisation, never an explicit K⁻¹), P = Xᵀ are the rows of K⁻¹ at the targets (eq. 3).

- ``"min-force"``, thesis eq. 4 (after Basu & Pentland): R' = Pᵀ(PPᵀ)⁻¹D_g = X(XᵀX)⁻¹D_g,
  the smallest-norm load vector that produces the targets; D = K⁻¹R'.
- ``"min-energy"``: the least strain energy ½DᵀKD among all fields meeting the targets,
  D = X(EᵀX)⁻¹D_g; the forces act at the targeted DOFs only.

Many target sets (a viseme library) share one solve for the union of their targeted DOFs;
the min-force method needs one more multi-right-hand-side solve for all sets together.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from ..errors import SolverError
from ..options import SOLVE_METHODS
from .assembly import DOF_NAMES, DOFS_PER_NODE
from .threads import single_threaded_blas

METHODS = SOLVE_METHODS

_DOF_ALIASES = {name: index for index, name in enumerate(DOF_NAMES)}
_DOF_ALIASES.update({"θx": 3, "θy": 4, "θz": 5})


@dataclass(frozen=True, eq=False)
class Targets:
    """One constraint set: ``values[i]`` is the displacement of node ``nodes[i]``'s DOF
    ``dofs[i]`` (an index 0..5 or a name "u", "v", "w", "rx", "ry", "rz")."""

    nodes: object
    dofs: object
    values: object


@dataclass(frozen=True, eq=False)
class ControlResult:
    """A controlled deformation.

    displacement : (n, 6) float, DOFs (u, v, w, θx, θy, θz) per node (L, rad).
    forces : (n, 6) float, the applied loads R' that produce it (zero at fixed DOFs).
    energy : float, strain energy ½DᵀKD.
    residual : float, largest |D − target| over the targeted DOFs (L).
    """

    displacement: np.ndarray
    forces: np.ndarray
    energy: float
    residual: float


def _dof_index(dof, node) -> int:
    if isinstance(dof, str):
        if dof in _DOF_ALIASES:
            return _DOF_ALIASES[dof]
    elif isinstance(dof, (int, np.integer)) and 0 <= int(dof) < DOFS_PER_NODE:
        return int(dof)
    raise SolverError(
        f"target on node {node}: unknown DOF {dof!r} (use 0..5 or {', '.join(DOF_NAMES)})"
    )


def normalize_targets(targets: Targets, ids: np.ndarray, prefix: str = ""):
    """Validate one target set against the ID array (n, 6).

    Returns free DOF numbers (k,), target values (k,) and the (node, DOF index) of each,
    duplicates of equal value merged; raises SolverError naming the first bad target.
    """
    node_count = ids.shape[0]
    nodes = np.atleast_1d(np.asarray(targets.nodes, dtype=object)).ravel()
    dofs = np.atleast_1d(np.asarray(targets.dofs, dtype=object)).ravel()
    values = np.atleast_1d(np.asarray(targets.values, dtype=object)).ravel()
    if not (nodes.size == dofs.size == values.size):
        raise SolverError(
            f"{prefix}nodes, dofs and values differ in length "
            f"({nodes.size}, {dofs.size}, {values.size})"
        )
    chosen: dict[tuple[int, int], float] = {}
    for node, dof, value in zip(nodes, dofs, values):
        if not isinstance(node, (int, np.integer)) or isinstance(node, bool):
            raise SolverError(f"{prefix}target node {node!r} is not an integer node index")
        node = int(node)
        if not 0 <= node < node_count:
            raise SolverError(
                f"{prefix}target node {node} is out of range "
                f"(the model has {node_count} nodes, 0..{node_count - 1})"
            )
        index = _dof_index(dof, node)
        label = f"node {node} DOF {DOF_NAMES[index]}"
        try:
            value = float(value)
        except (TypeError, ValueError):
            raise SolverError(f"{prefix}target for {label} is not a number: {value!r}") from None
        if not np.isfinite(value):
            raise SolverError(f"{prefix}target for {label} is not finite ({value})")
        if ids[node, index] < 0:
            raise SolverError(f"{prefix}{label} is fixed and cannot also be a target")
        previous = chosen.setdefault((node, index), value)
        if previous != value:
            raise SolverError(
                f"{prefix}{label} has two different targets ({previous:g} and {value:g})"
            )
    free = np.array([ids[node, index] for node, index in chosen], dtype=np.int64)
    return free, np.array(list(chosen.values()), dtype=float), list(chosen)


def _independent(gram: np.ndarray, keys, prefix: str) -> None:
    """SolverError naming a target whose row of P depends on the others.

    The numerical rank is LAPACK's pivoted Cholesky (dpstrf) with its default tolerance on
    the unit-diagonal scaled Gram matrix.
    """
    k = gram.shape[0]
    if k == 0:
        return
    scale = np.sqrt(np.diag(gram))
    if not np.all(scale > 0):
        bad = int(np.argmin(scale))
        node, dof = keys[bad]
        raise SolverError(f"{prefix}target node {node} DOF {DOF_NAMES[dof]} cannot move")
    scaled = gram / np.outer(scale, scale)
    _, pivots, rank, _ = sla.lapack.dpstrf(scaled, lower=0, tol=-1.0)
    if rank < k:
        node, dof = keys[int(pivots[rank]) - 1]
        raise SolverError(
            f"{prefix}targets are not independent: node {node} DOF {DOF_NAMES[dof]} is "
            f"determined by the other targets (rank-deficient PPᵀ)"
        )


@single_threaded_blas
def solve_control(model, target_sets, fixed, method: str = "min-force") -> list[ControlResult]:
    """Controlled deformations of ``model`` for several target sets on one support mask."""
    if method not in METHODS:
        raise SolverError(f"unknown control method {method!r}; use 'min-force' or 'min-energy'")
    ids, factor, _ = model.factorization(fixed)
    free_count = factor.size
    sets = []
    for number, targets in enumerate(target_sets):
        prefix = f"target set {number}: " if len(target_sets) > 1 else ""
        sets.append((prefix, *normalize_targets(targets, ids, prefix)))

    union = np.unique(np.concatenate([s[1] for s in sets] + [np.zeros(0, np.int64)]))
    selector = np.zeros((free_count, union.size))
    selector[union, np.arange(union.size)] = 1.0
    compliance = factor.solve(selector)  # X = K⁻¹E for the union: (N, |U|)
    flexibility = compliance[union]  # EᵀK⁻¹E for the union: (|U|, |U|)
    cross = compliance.T @ compliance if method == "min-force" else flexibility  # PPᵀ or EᵀK⁻¹E

    weights = np.zeros((union.size, len(sets)))  # y per set in terms of the union's columns
    blocks = []
    for column, (prefix, free, values, keys) in enumerate(sets):
        local = np.searchsorted(union, free)
        block = cross[np.ix_(local, local)]
        _independent(block, keys, prefix)
        if local.size:
            weights[local, column] = sla.cho_solve(sla.cho_factor(block), values)
        blocks.append(local)

    if method == "min-force":
        loads = compliance @ weights  # R' per set: (N, sets)
        fields = factor.solve(loads)
    else:
        fields = compliance @ weights
        loads = np.zeros((free_count, len(sets)))
        loads[union] = weights

    # One step of refinement: what the targets still miss (round-off, amplified when the
    # targets are nearly dependent) is added as the minimum-energy field that makes it up,
    # with its forces at the targeted DOFs, so K D = R' still holds.
    correction = np.zeros_like(weights)
    for column, ((prefix, free, values, keys), local) in enumerate(zip(sets, blocks)):
        if local.size:
            missed = values - fields[free, column]
            block = flexibility[np.ix_(local, local)]
            correction[local, column] = sla.cho_solve(sla.cho_factor(block), missed)
    fields += compliance @ correction
    loads[union] += correction

    free_mask = ids.ravel() >= 0
    # ½DᵀKD = ½DᵀR' since K D = R' holds to solver precision; no sparse product needed.
    energies = 0.5 * np.einsum("ij,ij->j", fields, loads)
    results = []
    for column, (prefix, free, values, keys) in enumerate(sets):
        displacement = np.zeros(model.dof_count)
        forces = np.zeros(model.dof_count)
        displacement[free_mask] = fields[:, column]
        forces[free_mask] = loads[:, column]
        energy = float(energies[column])
        residual = float(np.max(np.abs(fields[free, column] - values))) if free.size else 0.0
        shape = (model.node_count, DOFS_PER_NODE)
        results.append(
            ControlResult(displacement.reshape(shape), forces.reshape(shape), energy, residual)
        )
    return results
