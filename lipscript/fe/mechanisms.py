"""Checks that supports restrain a shell before it is factorised.

A singular system is reported as the DOFs that are free to move without strain, not as a
solver failure: DOFs that no element stiffens, and rigid-body motions of a connected piece
of the mesh (plus, for a flat piece, the drilling rotation about its normal, which the
Cook–Malkus–Plesha term leaves force-free) that the fixed DOFs do not stop.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from ..errors import SolverError
from .assembly import DOF_NAMES, DOFS_PER_NODE, dof_label

_AXES = ("x", "y", "z")


def check_stiffened(diagonal: np.ndarray, fixed: np.ndarray) -> None:
    """SolverError for the first free DOF whose stiffness diagonal is zero.

    diagonal : (6n,) diagonal of the global stiffness; fixed : (n, 6) bool.
    """
    free = ~np.asarray(fixed, dtype=bool).ravel()
    # Every DOF of a node in a valid triangle gets a strictly positive diagonal (membrane,
    # bending or drilling), so only exactly zero means "in no element".
    loose = np.flatnonzero(free & ~(diagonal > 0))
    if loose.size:
        raise SolverError(
            f"{dof_label(loose[0])} is unrestrained (no element gives it stiffness)"
            + (f"; {loose.size - 1} more DOFs likewise" if loose.size > 1 else "")
        )


def mesh_pieces(triangles: np.ndarray, node_count: int) -> np.ndarray:
    """(n,) connected-piece label of every node (nodes joined by triangle edges)."""
    tri = np.asarray(triangles, dtype=np.int64)
    rows = tri[:, [0, 1, 2]].ravel()
    cols = tri[:, [1, 2, 0]].ravel()
    graph = sp.coo_matrix((np.ones(rows.size), (rows, cols)), shape=(node_count, node_count))
    return connected_components(graph, directed=False)[1]


def _rigid_modes(points: np.ndarray, normal: np.ndarray | None) -> tuple[np.ndarray, list[str]]:
    """(6k, r) zero-strain motions of k nodes at ``points`` and their descriptions."""
    k = points.shape[0]
    arm = points - points.mean(axis=0)
    modes, names = [], []
    for axis in range(3):
        field = np.zeros((k, 6))
        field[:, axis] = 1.0
        modes.append(field.ravel())
        names.append(f"translation along {_AXES[axis]}")
    for axis in range(3):
        omega = np.zeros(3)
        omega[axis] = 1.0
        field = np.zeros((k, 6))
        field[:, :3] = np.cross(omega, arm)
        field[:, 3:] = omega
        modes.append(field.ravel())
        names.append(f"rotation about {_AXES[axis]}")
    if normal is not None:
        field = np.zeros((k, 6))
        field[:, 3:] = normal
        modes.append(field.ravel())
        names.append("drilling rotation about the normal of the flat piece")
    return np.stack(modes, axis=1), names


def _direction(vector: np.ndarray) -> str:
    unit = vector / np.linalg.norm(vector)
    axis = int(np.argmax(np.abs(unit)))
    if abs(abs(unit[axis]) - 1.0) < 1e-9:
        return _AXES[axis]
    return "(" + ", ".join(f"{c:.3g}" for c in unit) + ")"


def _describe(combination: np.ndarray, names: list[str]) -> str:
    """Words for a combination of the modes of :func:`_rigid_modes`."""
    significant = np.flatnonzero(np.abs(combination) > 1e-9 * np.abs(combination).max())
    if significant.size == 1:
        return names[significant[0]]
    if len(names) > 6 and abs(combination[6]) > 1e-9:
        return "a drilling rotation combined with a rigid-body motion"
    rotation = combination[3:6]
    if np.linalg.norm(rotation) > 1e-9 * np.abs(combination).max():
        return f"rotation about an axis parallel to {_direction(rotation)}"
    return f"translation along {_direction(combination[:3])}"


def check_rigid_modes(vertices, triangles, normals, fixed) -> None:
    """SolverError if some connected piece has a rigid-body motion the fixed DOFs allow.

    vertices : (n, 3); triangles : (m, 3); normals : (m, 3) unit triangle normals;
    fixed : (n, 6) bool.
    """
    fixed = np.asarray(fixed, dtype=bool)
    node_count = vertices.shape[0]
    piece = mesh_pieces(triangles, node_count)
    used = np.zeros(node_count, dtype=bool)
    used[np.asarray(triangles).ravel()] = True
    triangle_piece = piece[np.asarray(triangles)[:, 0]]
    for label in np.unique(piece[used]):
        nodes = np.flatnonzero(piece == label)
        piece_normals = normals[triangle_piece == label]
        flat = np.all(np.abs(piece_normals @ piece_normals[0]) > 1.0 - 1e-12)
        modes, names = _rigid_modes(vertices[nodes], piece_normals[0] if flat else None)
        size = np.linalg.norm(vertices[nodes] - vertices[nodes].mean(axis=0), axis=1).max()
        # Rotations move points by |arm|; scale their columns to be comparable with translations.
        if size > 0:
            modes[:, 3:6] /= size
        held = modes[fixed[nodes].ravel()]
        if held.shape[0] == 0:
            free_combinations = np.eye(modes.shape[1])
        else:
            # Pad to at least as many rows as modes so vt spans the whole mode space.
            padding = np.zeros((max(0, modes.shape[1] - held.shape[0]), modes.shape[1]))
            _, sigma, vt = np.linalg.svd(np.vstack([held, padding]), full_matrices=False)
            rank = int(np.sum(sigma > 1e-9 * max(sigma.max(), 1e-300)))
            free_combinations = vt[rank:].T
        if free_combinations.shape[1] == 0:
            continue
        # Prefer naming a pure mode (e.g. "translation along z") when one is free on its own.
        pure = np.flatnonzero(np.all(np.abs(held) <= 1e-9, axis=0)) if held.size else [0]
        if len(pure):
            combination = np.eye(modes.shape[1])[:, pure[0]]
        else:
            combination = free_combinations[:, 0]
        motion = modes @ combination
        dof_in_piece = int(np.argmax(np.abs(motion) > 1e-6 * np.abs(motion).max()))
        node = int(nodes[dof_in_piece // DOFS_PER_NODE])
        dof = DOF_NAMES[dof_in_piece % DOFS_PER_NODE]
        description = _describe(combination, names)
        raise SolverError(
            f"node {node} DOF {dof} is unrestrained (free rigid-body mode: {description} of "
            f"the {nodes.size}-node connected piece containing node {node}); fix more DOFs"
        )
