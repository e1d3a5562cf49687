"""Global stiffness assembly and the free-DOF numbering (the thesis's ID array, §3.1.5)."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..options import DOF_NAMES  # per node, in the engine's order (u, v, w, θx, θy, θz)

DOFS_PER_NODE = 6


def element_dof_indices(triangles: np.ndarray) -> np.ndarray:
    """(m, 18) global DOF numbers of each triangle's element DOFs (node-major, 6 per node)."""
    nodes = np.asarray(triangles, dtype=np.int64)
    return (DOFS_PER_NODE * nodes[:, :, None] + np.arange(DOFS_PER_NODE)).reshape(-1, 18)


def assemble(element_matrices: np.ndarray, triangles: np.ndarray, node_count: int) -> sp.csr_matrix:
    """Scatter-add element matrices (m, 18, 18) into the global (6n, 6n) CSR stiffness.

    Summed as 6 x 6 node blocks: the 9m node pairs are sorted once and their blocks added
    with one ``reduceat``, then the block-sparse matrix is expanded to CSR. This is the COO
    sum with a 36-fold smaller sort.
    """
    nodes = np.asarray(triangles, dtype=np.int64)
    m = nodes.shape[0]
    block_rows = np.repeat(nodes, 3, axis=1).ravel()
    block_cols = np.tile(nodes, (1, 3)).ravel()
    keys = block_rows * node_count + block_cols
    order = np.argsort(keys, kind="stable")
    sorted_keys = keys[order]
    starts = np.flatnonzero(np.r_[True, sorted_keys[1:] != sorted_keys[:-1]])
    blocks = element_matrices.reshape(m, 3, 6, 3, 6).transpose(0, 1, 3, 2, 4).reshape(9 * m, 6, 6)
    summed = np.add.reduceat(blocks[order], starts, axis=0)
    unique_keys = sorted_keys[starts]
    row_of_block, col_of_block = np.divmod(unique_keys, node_count)
    indptr = np.searchsorted(row_of_block, np.arange(node_count + 1))
    size = DOFS_PER_NODE * node_count
    return sp.bsr_matrix((summed, col_of_block, indptr), shape=(size, size)).tocsr()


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
