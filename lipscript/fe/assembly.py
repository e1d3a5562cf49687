"""Global stiffness assembly and the free-DOF numbering (the thesis's ID array, §3.1.5)."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

#: DOF names per node, in the engine's order (u, v, w, θx, θy, θz).
DOF_NAMES = ("u", "v", "w", "rx", "ry", "rz")
DOFS_PER_NODE = 6


def element_dof_indices(triangles: np.ndarray) -> np.ndarray:
    """(m, 18) global DOF numbers of each triangle's element DOFs (node-major, 6 per node)."""
    nodes = np.asarray(triangles, dtype=np.int64)
    return (DOFS_PER_NODE * nodes[:, :, None] + np.arange(DOFS_PER_NODE)).reshape(-1, 18)


def assemble(element_matrices: np.ndarray, triangles: np.ndarray, node_count: int) -> sp.csr_matrix:
    """Scatter-add element matrices (m, 18, 18) into the global (6n, 6n) CSR stiffness.

    Filled as COO triplets in one shot; the CSR conversion sums the duplicates.
    """
    dofs = element_dof_indices(triangles)
    rows = np.repeat(dofs, 18, axis=1).ravel()
    cols = np.tile(dofs, (1, 18)).ravel()
    size = DOFS_PER_NODE * node_count
    matrix = sp.coo_matrix((element_matrices.ravel(), (rows, cols)), shape=(size, size))
    return matrix.tocsr()


def id_array(fixed: np.ndarray) -> np.ndarray:
    """The ID array: (n, 6) int, −1 where a DOF is fixed, else its free-DOF number.

    Free DOFs are numbered in node-major order (node 0's free DOFs first), as in the thesis.
    """
    fixed = np.asarray(fixed, dtype=bool)
    numbers = np.full(fixed.shape, -1, dtype=np.int64)
    free = ~fixed
    numbers[free] = np.arange(int(free.sum()))
    return numbers


def dof_label(dof: int) -> str:
    """'node 12 DOF w' for a global DOF number."""
    node, local = divmod(int(dof), DOFS_PER_NODE)
    return f"node {node} DOF {DOF_NAMES[local]}"
